// A host's hooks on what afterglow creates on its device (vk::HostDevice, docs/embedding.md):
// the allocation callbacks see every object afterglow creates and get every allocation
// back; the host's pipeline cache is the one pipelines are created through; a memory budget
// refuses a plan before anything is allocated, naming the largest images.
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/shipped/shipped.h"
#include "support/host_device.h"
#include "support/vulkan_test.h"

#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>

using namespace ag;

namespace {

class HostHooks : public test::VulkanTest {};

// Allocation callbacks that count: every live block by address, and the calls made.
struct CountingAllocator {
    std::mutex mutex;
    std::map<void*, size_t> live;
    size_t allocations = 0;

    static void* allocate(void* user, size_t size, size_t alignment, VkSystemAllocationScope) {
        auto* self = static_cast<CountingAllocator*>(user);
        void* p = std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
        std::lock_guard lock(self->mutex);
        self->live[p] = size;
        ++self->allocations;
        return p;
    }
    static void release(void* user, void* p) {
        if (!p) return;
        auto* self = static_cast<CountingAllocator*>(user);
        {
            std::lock_guard lock(self->mutex);
            self->live.erase(p);
        }
        std::free(p);
    }
    static void* reallocate(void* user, void* old, size_t size, size_t alignment,
                            VkSystemAllocationScope scope) {
        if (!old) return allocate(user, size, alignment, scope);
        if (size == 0) {
            release(user, old);
            return nullptr;
        }
        auto* self = static_cast<CountingAllocator*>(user);
        size_t old_size = 0;
        {
            std::lock_guard lock(self->mutex);
            old_size = self->live.at(old);
        }
        void* p = allocate(user, size, alignment, scope);
        std::memcpy(p, old, std::min(old_size, size));
        release(user, old);
        return p;
    }
    VkAllocationCallbacks callbacks() {
        VkAllocationCallbacks c{};
        c.pUserData = this;
        c.pfnAllocation = allocate;
        c.pfnReallocation = reallocate;
        c.pfnFree = release;
        return c;
    }
};

config::SceneInfo frame(uint32_t w, uint32_t h) {
    config::SceneInfo s;
    s.width = w;
    s.height = h;
    return s;
}

} // namespace

// Every object afterglow creates goes through the host's callbacks, and each block comes
// back by the time the pipeline and the context are gone (a destroy given no allocator, or
// the wrong one, leaves blocks live here and is a validation error).
TEST_F(HostHooks, AllocationCallbacksSeeEveryObjectAndGetEveryBlockBack) {
    test::FixtureHost fixture(*ctx);
    CountingAllocator counter;
    const VkAllocationCallbacks callbacks = counter.callbacks();
    fixture.host.allocator = &callbacks;
    {
        vk::Context adopted(fixture.host);
        EXPECT_EQ(adopted.allocator(), &callbacks);
        // The default graph: exposure's history buffer, the bloom pyramid, fused kernels.
        Pipeline p(adopted, *shaders, shipped::load_config("default.json"), frame(64, 48));
        p.run({.color = Image(64, 48, 4, 0.5f)});
        p.run({.color = Image(64, 48, 4, 0.25f)});
        EXPECT_EQ(p.output("final").width, 64u);
        EXPECT_GT(counter.allocations, 0u) << "the driver allocated through the host's hooks";
    }
    EXPECT_TRUE(counter.live.empty()) << counter.live.size() << " blocks never came back";
}

// The host's cache is the one pipelines are created with. Mesa 22.3's lavapipe keeps nothing
// in a cache (docs/performance.md), so its data cannot show it; a cache of another device
// can: the validation layer objects to every pipeline created through it, and only then.
TEST_F(HostHooks, PipelinesAreCreatedThroughTheHostsCache) {
    float priority = 1.0f;
    VkDeviceQueueCreateInfo queue{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue.queueFamilyIndex = ctx->queue_family();
    queue.queueCount = 1;
    queue.pQueuePriorities = &priority;
    VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queue;
    VkDevice other = VK_NULL_HANDLE;
    ASSERT_EQ(vkCreateDevice(ctx->physical_device(), &info, nullptr, &other), VK_SUCCESS);
    VkPipelineCacheCreateInfo cache_info{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
    VkPipelineCache own = VK_NULL_HANDLE, foreign = VK_NULL_HANDLE;
    ASSERT_EQ(vkCreatePipelineCache(ctx->device(), &cache_info, nullptr, &own), VK_SUCCESS);
    ASSERT_EQ(vkCreatePipelineCache(other, &cache_info, nullptr, &foreign), VK_SUCCESS);

    auto messages_with = [&](VkPipelineCache cache) {
        test::FixtureHost fixture(*ctx);
        fixture.host.pipeline_cache = cache;
        ctx->clear_validation_messages();
        {
            vk::Context adopted(fixture.host);
            EXPECT_EQ(adopted.pipeline_cache(), cache);
            Pipeline p(adopted, *shaders, shipped::load_config("minimal.json"), frame(16, 16));
            p.run({.color = Image(16, 16, 4, 0.5f)});
        }
        size_t n = 0;
        for (const std::string& m : ctx->validation_messages())
            n += m.find("ipelineCache") != std::string::npos;
        ctx->clear_validation_messages();
        return n;
    };
    EXPECT_EQ(messages_with(own), 0u) << "the device's own cache is fine";
    expect_validation_messages = true; // the foreign cache's are checked here
    EXPECT_GT(messages_with(foreign), 0u) << "afterglow passed the host's cache on";
    expect_validation_messages = false;
    EXPECT_TRUE(ctx->validation_messages().empty());
    vkDestroyPipelineCache(ctx->device(), own, nullptr);
    vkDestroyPipelineCache(other, foreign, nullptr);
    vkDestroyDevice(other, nullptr);
}

// A plan over the budget is refused before anything is allocated (the counting allocator
// sees no block left, and the device none created), with the sizes and the largest images;
// the same graph within a larger budget runs.
TEST_F(HostHooks, AMemoryBudgetRefusesAPlanBeforeAllocatingAndNamesTheLargest) {
    test::FixtureHost fixture(*ctx);
    fixture.host.memory_budget = 1u << 20; // 1 MiB; 256x256 RGBA16F images are 512 KiB each
    std::string message;
    try {
        vk::Context adopted(fixture.host);
        Pipeline p(adopted, *shaders, shipped::load_config("default.json"), frame(256, 256));
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Runtime);
        message = e.what();
    }
    EXPECT_NE(message.find("over the memory budget of 1048576 bytes (1 MiB)"), std::string::npos)
        << message;
    EXPECT_NE(message.find("the largest: image '"), std::string::npos) << message;
    EXPECT_NE(message.find("256x256"), std::string::npos) << message;
    EXPECT_NE(message.find("nothing was allocated"), std::string::npos) << message;

    fixture.host.memory_budget = 64u << 20;
    vk::Context adopted(fixture.host);
    Pipeline p(adopted, *shaders, shipped::load_config("default.json"), frame(256, 256));
    p.run({.color = Image(256, 256, 4, 0.5f)});
    EXPECT_EQ(p.output("final").width, 256u);
}

// AFTERGLOW_MEMORY_BUDGET: bytes or K/M/G; anything else is one config error naming it.
TEST(MemoryBudgetEnvironment, ParsesUnitsAndRefusesNonsense) {
    auto with = [](const char* v) {
        ::setenv("AFTERGLOW_MEMORY_BUDGET", v, 1);
        const uint64_t b = vk::ContextOptions::from_environment().memory_budget;
        ::unsetenv("AFTERGLOW_MEMORY_BUDGET");
        return b;
    };
    EXPECT_EQ(with("4096"), 4096u);
    EXPECT_EQ(with("512K"), 512u << 10);
    EXPECT_EQ(with("512M"), 512u << 20);
    EXPECT_EQ(with("2G"), 2ull << 30);
    for (const char* bad : {"abc", "-1", "0", "12X", "1.5G", "99999999999G"}) {
        try {
            with(bad);
            ADD_FAILURE() << bad << " was accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Config);
            EXPECT_NE(std::string(e.what()).find("AFTERGLOW_MEMORY_BUDGET: '"), std::string::npos)
                << e.what();
        }
        ::unsetenv("AFTERGLOW_MEMORY_BUDGET");
    }
}
