// ag::vk::Context adopting a host's device (embedding): it runs graphs on it, never destroys
// it, and names the first missing requirement in one error. The host here is the fixture's
// own device, described the way a host describes it.
#include "engine/base/error.h"
#include "engine/pipeline.h"
#include "engine/shipped/shipped.h"
#include "support/host_device.h"
#include "support/vulkan_test.h"

using namespace ag;

namespace {
class HostDeviceTest : public test::VulkanTest {};
} // namespace

// The host's device, adopted: afterglow runs on it and leaves it alive; a feature the host
// did not enable is one error naming it.
TEST_F(HostDeviceTest, AdoptsAHostDeviceAndNamesAMissingFeature) {
    test::FixtureHost fixture(*ctx);
    VkPhysicalDeviceVulkan13Features& f13 = fixture.f13;
    const vk::HostDevice& host = fixture.host;
    {
        vk::Context adopted(host);
        EXPECT_FALSE(adopted.owns_device());
        EXPECT_EQ(adopted.device(), ctx->device());
        config::SceneInfo scene;
        scene.width = 16;
        scene.height = 16;
        Pipeline p(adopted, *shaders, shipped::load_config("minimal.json"), scene);
        p.run({.color = Image(16, 16, 4, 0.5f)});
        EXPECT_EQ(p.output("final").width, 16u);
    }
    // The adopted context is gone; the host's device still works.
    ctx->submit_and_wait([](VkCommandBuffer) {});

    auto message = [&](vk::HostDevice hd) -> std::string {
        try {
            vk::Context c(hd);
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Runtime);
            return e.what();
        }
        return "";
    };
    f13.synchronization2 = VK_FALSE;
    EXPECT_NE(message(host).find("synchronization2"), std::string::npos) << message(host);
    f13.synchronization2 = VK_TRUE;
    f13.dynamicRendering = VK_FALSE;
    EXPECT_NE(message(host).find("dynamicRendering"), std::string::npos) << message(host);
    f13.dynamicRendering = VK_TRUE;
    vk::HostDevice old = host;
    old.api_version = VK_API_VERSION_1_1;
    EXPECT_NE(message(old).find("Vulkan 1.1"), std::string::npos) << message(old);
    vk::HostDevice no_chain = host;
    no_chain.enabled_features = nullptr;
    EXPECT_NE(message(no_chain).find("enabled_features"), std::string::npos);
    vk::HostDevice bad_queue = host;
    bad_queue.queue_family = 99;
    EXPECT_NE(message(bad_queue).find("queue family 99"), std::string::npos);
}
