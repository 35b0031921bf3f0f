#pragma once
// Base fixture for every test that touches Vulkan: lavapipe (from the test environment),
// validation and synchronisation validation forced on, and a failure on any VALIDATION
// message at WARNING or above.
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"

#include <gtest/gtest.h>
#include <memory>

namespace ag::test {

class VulkanTest : public ::testing::Test {
  protected:
    void SetUp() override {
        vk::ContextOptions o = vk::ContextOptions::from_environment();
        o.validation = true;
        ctx = std::make_unique<vk::Context>(o);
        shaders = std::make_unique<vk::ShaderCompiler>();
    }
    void TearDown() override {
        if (!expect_validation_messages) {
            const auto messages = ctx->validation_messages();
            EXPECT_EQ(messages.size(), 0u)
                << "validation reported: " << (messages.empty() ? "" : messages.front());
        }
        shaders.reset();
        ctx.reset();
    }
    std::unique_ptr<vk::Context> ctx;
    std::unique_ptr<vk::ShaderCompiler> shaders;
    bool expect_validation_messages = false; // a test that provokes them checks them itself
};

} // namespace ag::test
