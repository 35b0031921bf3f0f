#pragma once
// Base fixture for every test that touches Vulkan: lavapipe (from the test environment),
// validation and synchronisation validation forced on, and a failure on any VALIDATION
// message at WARNING or above, including those the layers give while the device and the
// instance are destroyed (leaked objects).
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

namespace ag::test {

// Synchronisation validation, submit-time checks included, set here in code, so a test
// binary run by hand (not through ctest's environment) checks the same things. An
// environment that already chooses the layer's features keeps its choice.
inline void enable_sync_validation() {
    ::setenv("VK_LAYER_ENABLES",
             "VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT:"
             "VALIDATION_CHECK_ENABLE_SYNCHRONIZATION_VALIDATION_QUEUE_SUBMIT",
             /*overwrite=*/0);
}

class VulkanTest : public ::testing::Test {
  protected:
    void SetUp() override {
        enable_sync_validation();
        vk::ContextOptions o = vk::ContextOptions::from_environment();
        o.validation = true;
        ctx = std::make_unique<vk::Context>(o);
        shaders = std::make_unique<vk::ShaderCompiler>();
    }
    void TearDown() override {
        const auto messages = ctx->validation_messages();
        // Messages at destruction arrive after the context's own list is gone; the context
        // also prints each as "[validation] ..." on stderr, which is read here.
        ::testing::internal::CaptureStderr();
        shaders.reset();
        ctx.reset();
        const std::string at_teardown = ::testing::internal::GetCapturedStderr();
        std::cerr << at_teardown;
        if (!expect_validation_messages) {
            EXPECT_EQ(messages.size(), 0u)
                << "validation reported: " << (messages.empty() ? "" : messages.front());
            EXPECT_EQ(at_teardown.find("[validation]"), std::string::npos)
                << "validation reported at teardown: " << at_teardown;
        }
    }
    std::unique_ptr<vk::Context> ctx;
    std::unique_ptr<vk::ShaderCompiler> shaders;
    bool expect_validation_messages = false; // a test that provokes them checks them itself
};

} // namespace ag::test
