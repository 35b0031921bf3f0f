// The device a headless context takes (engine/vk/device_pick.h): the rules on stubbed
// environments and device lists (a node with four NVIDIA GPUs and lavapipe, as Vulkan lists
// them there), and one CLI run that picks this machine's lavapipe by AFTERGLOW_DEVICE=slurm.
#include "engine/base/error.h"
#include "engine/vk/device_pick.h"
#include "support/cli_checks.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>
#include <vulkan/vulkan.h>

#include <filesystem>
#include <map>
#include <string>

namespace {

using ag::vk::DeviceInfo;
using ag::vk::DeviceRequest;

std::array<uint8_t, 16> uuid_of(uint8_t last) {
    std::array<uint8_t, 16> u{};
    u[0] = 0xab;
    u[15] = last;
    return u;
}

// lavapipe first, as a loader may list it, then four GPUs: ordinals must skip it.
const std::vector<DeviceInfo> kNode = {
    {"llvmpipe (LLVM 15.0.6, 256 bits)", VK_PHYSICAL_DEVICE_TYPE_CPU, uuid_of(9)},
    {"NVIDIA A100-SXM4-40GB", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, uuid_of(0)},
    {"NVIDIA A100-SXM4-40GB", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, uuid_of(1)},
    {"NVIDIA A100-SXM4-40GB", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, uuid_of(2)},
    {"NVIDIA A100-SXM4-40GB", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, uuid_of(3)},
};
const char* kUuid2 = "GPU-ab000000-0000-0000-0000-000000000002";

// The device index `wanted` picks on kNode in environment `env`.
size_t pick(const std::string& wanted, const std::map<std::string, std::string>& env,
            const std::vector<DeviceInfo>& devices = kNode) {
    const auto getenv = [&](const char* name) -> const char* {
        const auto it = env.find(name);
        return it == env.end() ? nullptr : it->second.c_str();
    };
    return ag::vk::pick_device(ag::vk::device_request(wanted, getenv), devices);
}

// The message of the Runtime error the pick throws ("" if none).
std::string refusal(const std::string& wanted, const std::map<std::string, std::string>& env) {
    try {
        pick(wanted, env);
    } catch (const ag::Error& e) {
        EXPECT_EQ(e.kind(), ag::ErrorKind::Runtime) << e.what();
        return e.what();
    }
    return "";
}

class DevicePickCli : public ag::test::ScratchDir {};

} // namespace

// Without slurm, the rules as before: preference, index, name; plus a UUID.
TEST(DevicePick, IndexNameUuidAndThePreferenceAsBefore) {
    EXPECT_EQ(pick("", {}), 1u); // the first discrete GPU
    EXPECT_EQ(pick("", {}, {kNode[0]}), 0u);
    EXPECT_EQ(pick("0", {}), 0u);
    EXPECT_EQ(pick("3", {}), 3u);
    EXPECT_EQ(pick("llvmpipe", {}), 0u);
    EXPECT_EQ(pick("A100", {}), 1u);
    EXPECT_EQ(pick("40", {}), 1u); // past the last index: part of a name, as before
    EXPECT_EQ(pick(kUuid2, {}), 3u);
    EXPECT_EQ(pick("GPU-AB000000000000000000000000000003", {}), 4u); // case and dashes free
    // The scheduler's variables are read only when asked for.
    EXPECT_EQ(pick("", {{"SLURM_LOCALID", "2"}, {"CUDA_VISIBLE_DEVICES", "0,1,2,3"}}), 1u);
    EXPECT_HAS(refusal("99", {}), "no Vulkan device matches device '99'; devices: 0: llvmpipe");
    EXPECT_HAS(refusal("GPU-ab000000-0000-0000-0000-00000000000f", {}), "no Vulkan device matches");
}

// slurm: entry SLURM_LOCALID of the first GPU list that is set, an ordinal counting GPUs
// (lavapipe after them) or a UUID; a one-entry list is the task's own.
TEST(DevicePick, SlurmFollowsTheSchedulersBinding) {
    const std::string all = "0,1,2,3";
    EXPECT_EQ(pick("slurm", {{"SLURM_LOCALID", "0"}, {"CUDA_VISIBLE_DEVICES", all}}), 1u);
    EXPECT_EQ(pick("slurm", {{"SLURM_LOCALID", "2"}, {"CUDA_VISIBLE_DEVICES", all}}), 3u);
    EXPECT_EQ(pick("slurm", {{"SLURM_LOCALID", "2"}, {"CUDA_VISIBLE_DEVICES", "3,2,1,0"}}), 2u);
    // --gpus-per-task=1: each task sees its own GPU alone, whatever its rank.
    EXPECT_EQ(pick("slurm", {{"SLURM_LOCALID", "3"}, {"CUDA_VISIBLE_DEVICES", "1"}}), 2u);
    EXPECT_EQ(pick("slurm", {{"CUDA_VISIBLE_DEVICES", all}}), 1u); // no rank: 0
    // Precedence: CUDA_VISIBLE_DEVICES, ROCR_VISIBLE_DEVICES, GPU_DEVICE_ORDINAL,
    // SLURM_STEP_GPUS, SLURM_JOB_GPUS; an empty one does not count.
    EXPECT_EQ(pick("slurm", {{"SLURM_LOCALID", "1"},
                             {"CUDA_VISIBLE_DEVICES", ""},
                             {"ROCR_VISIBLE_DEVICES", "2,3"},
                             {"SLURM_STEP_GPUS", "0,1"}}),
              4u);
    EXPECT_EQ(pick("slurm", {{"SLURM_LOCALID", "1"},
                             {"GPU_DEVICE_ORDINAL", "0,3"},
                             {"SLURM_STEP_GPUS", "0,1"},
                             {"SLURM_JOB_GPUS", "2,3"}}),
              4u);
    EXPECT_EQ(pick("slurm", {{"SLURM_LOCALID", "1"}, {"SLURM_JOB_GPUS", "2,3"}}), 4u);
    EXPECT_EQ(pick("slurm", {{"SLURM_LOCALID", "1"},
                             {"CUDA_VISIBLE_DEVICES", std::string("GPU-x,") + kUuid2}}),
              3u);
    // A CPU-only machine: ordinal 0 is lavapipe (the devices after the GPUs).
    EXPECT_EQ(pick("slurm", {{"CUDA_VISIBLE_DEVICES", "0"}}, {kNode[0]}), 0u);
}

// Each way the binding can be wrong is one Runtime error naming the variables and values.
TEST(DevicePick, BadBindingsAreNamed) {
    EXPECT_HAS(refusal("slurm", {{"SLURM_LOCALID", "0"}}),
               "AFTERGLOW_DEVICE=slurm: none of CUDA_VISIBLE_DEVICES, ROCR_VISIBLE_DEVICES, "
               "GPU_DEVICE_ORDINAL, SLURM_STEP_GPUS, SLURM_JOB_GPUS is set");
    EXPECT_HAS(
        refusal("slurm", {{"SLURM_LOCALID", "4"}, {"CUDA_VISIBLE_DEVICES", "0,1,2,3"}}),
        "SLURM_LOCALID=4 of CUDA_VISIBLE_DEVICES=0,1,2,3: the rank is past the list's 4 GPUs");
    EXPECT_HAS(refusal("slurm", {{"SLURM_LOCALID", "-1"}, {"CUDA_VISIBLE_DEVICES", "0"}}),
               "SLURM_LOCALID=-1 is not a task rank");
    EXPECT_HAS(refusal("slurm", {{"SLURM_LOCALID", "x\x1b[2J"}, {"CUDA_VISIBLE_DEVICES", "0"}}),
               "SLURM_LOCALID=x\\x1b[2J is not a task rank");
    EXPECT_HAS(
        refusal("slurm", {{"CUDA_VISIBLE_DEVICES", "MIG-4f1c2a3b-0000-0000-0000-000000000000"}}),
        "is neither a GPU ordinal nor GPU-<uuid> (Vulkan cannot select a MIG instance)");
    EXPECT_HAS(refusal("slurm", {{"CUDA_VISIBLE_DEVICES", "7"}}),
               "no Vulkan device matches AFTERGLOW_DEVICE=slurm: SLURM_LOCALID unset, rank 0 of "
               "CUDA_VISIBLE_DEVICES=7: 7; devices: 0: llvmpipe");
}

// The CLI on this machine (lavapipe only): the rule picks it (ordinal 0: the devices after
// the GPUs), and a binding to a GPU it lacks is exit 4 naming the binding, nothing written.
TEST_F(DevicePickCli, TheCliFollowsTheBinding) {
    const std::string run =
        ag::test::shell_quote(AG_CLI_PATH) + " run --test-frame --size 16x16 --timings --output ";
    ag::test::CommandResult r =
        ag::test::run_command("AFTERGLOW_DEVICE=slurm SLURM_LOCALID=1 CUDA_VISIBLE_DEVICES=3,0 " +
                              run + ag::test::shell_quote(file("o.png")));
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "device: llvmpipe");
    r = ag::test::run_command("AFTERGLOW_DEVICE=slurm SLURM_LOCALID=0 CUDA_VISIBLE_DEVICES=3,0 " +
                              run + ag::test::shell_quote(file("p.png")));
    EXPECT_EQ(r.status, 4) << r.out;
    EXPECT_HAS(r.out, "no Vulkan device matches AFTERGLOW_DEVICE=slurm: SLURM_LOCALID=0 of "
                      "CUDA_VISIBLE_DEVICES=3,0: 3");
    EXPECT_FALSE(std::filesystem::exists(file("p.png")));
}
