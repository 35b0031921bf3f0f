#pragma once
// Which Vulkan physical device a headless context takes (--device, AFTERGLOW_DEVICE), as pure
// functions of the request, the environment and the device list, so the rules are tested
// on stubbed environments and devices (tests/unit/test_device_pick.cpp). docs/farm.md, "GPUs
// on a multi-GPU node", states them for users:
//
//   empty            the first discrete GPU, else the first integrated GPU, else the first
//                    CPU device (lavapipe), else the first device
//   N (digits)       device N in Vulkan's enumeration order (past the last: a name, below)
//   GPU-<uuid>       the device whose VkPhysicalDeviceIDProperties::deviceUUID it is (the
//                    form nvidia-smi -L and CUDA_VISIBLE_DEVICES use, which CUDA-Vulkan
//                    interop takes to be NVIDIA's deviceUUID; untested on NVIDIA here)
//   slurm            the GPU the scheduler bound to this task: entry SLURM_LOCALID (0 when
//                    unset) of the first list that is set of CUDA_VISIBLE_DEVICES,
//                    ROCR_VISIBLE_DEVICES, GPU_DEVICE_ORDINAL, SLURM_STEP_GPUS,
//                    SLURM_JOB_GPUS (a list of one entry is the task's own, whatever its
//                    rank); an entry is a GPU ordinal (the N-th GPU-type device in
//                    enumeration order, CPU devices after them) or GPU-<uuid>
//   anything else    the first device whose name contains it
// A request that matches no device is an ag::Error (Runtime) naming the request, where it
// came from and the devices there are.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ag::vk {

using Getenv = std::function<const char*(const char*)>;

struct DeviceRequest {
    enum class Kind { Preferred, Index, GpuOrdinal, Uuid, Name };
    Kind kind = Kind::Preferred;
    uint64_t index = 0;             // Index, GpuOrdinal
    std::array<uint8_t, 16> uuid{}; // Uuid
    std::string name;               // Name, and Index's text
    std::string source;             // for messages: "AFTERGLOW_DEVICE=slurm: SLURM_LOCALID=1 ..."
};

// `wanted` is the --device or AFTERGLOW_DEVICE text (empty: none given). Throws ag::Error
// (Runtime) for `slurm` without a GPU list, a rank past the list, or an entry that is no
// ordinal or UUID (a MIG instance: Vulkan cannot select one).
DeviceRequest device_request(const std::string& wanted, const Getenv& getenv);

// What the pick needs to know of a physical device.
struct DeviceInfo {
    std::string name;
    int type = 0;                   // VkPhysicalDeviceType
    std::array<uint8_t, 16> uuid{}; // VkPhysicalDeviceIDProperties::deviceUUID
};

// The index into `devices` (Vulkan's enumeration order) of the requested device. Throws
// ag::Error (Runtime) naming the request, its source and the devices when none matches.
size_t pick_device(const DeviceRequest& request, const std::vector<DeviceInfo>& devices);

} // namespace ag::vk
