#include "engine/vk/device_pick.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"

#include <cctype>
#include <vulkan/vulkan.h>

namespace ag::vk {

namespace {

// Up to 12 digits, no sign: a device index or a rank, never anything that overflows.
bool parse_count(const std::string& s, uint64_t& v) {
    if (s.empty() || s.size() > 12) return false;
    v = 0;
    for (char c : s) {
        if (!std::isdigit(static_cast<unsigned char>(c))) return false;
        v = v * 10 + uint64_t(c - '0');
    }
    return true;
}

// "GPU-" then 32 hex digits, dashes anywhere between them (nvidia-smi's 8-4-4-4-12).
bool parse_uuid(const std::string& s, std::array<uint8_t, 16>& uuid) {
    if (s.rfind("GPU-", 0) != 0) return false;
    size_t digits = 0;
    for (size_t i = 4; i < s.size(); ++i) {
        const char c = char(std::tolower(static_cast<unsigned char>(s[i])));
        if (c == '-') continue;
        const int v = std::isdigit(static_cast<unsigned char>(c)) ? c - '0'
                      : c >= 'a' && c <= 'f'                      ? c - 'a' + 10
                                                                  : -1;
        if (v < 0 || digits >= 32) return false;
        uuid[digits / 2] = uint8_t(digits % 2 ? uuid[digits / 2] | v : v << 4);
        ++digits;
    }
    return digits == 32;
}

std::vector<std::string> split_commas(const std::string& s) {
    std::vector<std::string> parts;
    size_t start = 0;
    for (size_t comma; (comma = s.find(',', start)) != std::string::npos; start = comma + 1)
        parts.push_back(s.substr(start, comma - start));
    parts.push_back(s.substr(start));
    return parts;
}

// The lists a scheduler binds GPUs with, most specific first: the runtimes' own variables
// (renumbered from 0 where cgroups hide the other GPUs, as the driver then does), then
// Slurm's global indices.
constexpr const char* kGpuLists[] = {"CUDA_VISIBLE_DEVICES", "ROCR_VISIBLE_DEVICES",
                                     "GPU_DEVICE_ORDINAL", "SLURM_STEP_GPUS", "SLURM_JOB_GPUS"};

DeviceRequest scheduler_request(const Getenv& getenv) {
    const std::string head = "AFTERGLOW_DEVICE=slurm: ";
    uint64_t rank = 0;
    std::string rank_text = "SLURM_LOCALID unset, rank 0";
    if (const char* id = getenv("SLURM_LOCALID")) {
        if (!parse_count(id, rank))
            fail_runtime(head + "SLURM_LOCALID=" + config::echo(id) +
                         " is not a task rank (0, 1, ...)");
        rank_text = std::string("SLURM_LOCALID=") + id;
    }
    for (const char* list : kGpuLists) {
        const char* value = getenv(list);
        if (!value || !*value) continue;
        const std::vector<std::string> entries = split_commas(value);
        const std::string where = head + rank_text + " of " + list + "=" + config::echo(value);
        if (entries.size() > 1 && rank >= entries.size())
            fail_runtime(where + ": the rank is past the list's " + std::to_string(entries.size()) +
                         " GPUs");
        const std::string& entry = entries.size() == 1 ? entries[0] : entries[size_t(rank)];
        DeviceRequest r;
        r.source = where + ": " + config::echo(entry);
        if (parse_count(entry, r.index)) {
            r.kind = DeviceRequest::Kind::GpuOrdinal;
        } else if (parse_uuid(entry, r.uuid)) {
            r.kind = DeviceRequest::Kind::Uuid;
        } else {
            fail_runtime(r.source + " is neither a GPU ordinal nor GPU-<uuid> (Vulkan cannot "
                                    "select a MIG instance)");
        }
        return r;
    }
    std::string names;
    for (const char* list : kGpuLists)
        names += std::string(names.empty() ? "" : ", ") + list;
    fail_runtime(head + "none of " + names +
                 " is set (did the job ask for a GPU, e.g. --gres=gpu:1?)");
}

std::string describe(const std::vector<DeviceInfo>& devices) {
    std::string names;
    for (size_t i = 0; i < devices.size(); ++i)
        names += (i ? ", " : "") + std::to_string(i) + ": " + config::echo(devices[i].name);
    return names;
}

bool is_gpu(int type) {
    return type == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ||
           type == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ||
           type == VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU;
}

} // namespace

DeviceRequest device_request(const std::string& wanted, const Getenv& getenv) {
    DeviceRequest r;
    r.source = "device '" + config::echo(wanted) + "'";
    if (wanted.empty()) return r;
    if (wanted == "slurm") return scheduler_request(getenv);
    r.name = wanted;
    if (parse_count(wanted, r.index)) {
        r.kind = DeviceRequest::Kind::Index;
    } else if (parse_uuid(wanted, r.uuid)) {
        r.kind = DeviceRequest::Kind::Uuid;
    } else {
        r.kind = DeviceRequest::Kind::Name;
    }
    return r;
}

size_t pick_device(const DeviceRequest& request, const std::vector<DeviceInfo>& devices) {
    using Kind = DeviceRequest::Kind;
    if (devices.empty())
        fail_runtime("no Vulkan device found (install mesa-vulkan-drivers for lavapipe, or "
                     "set VK_ICD_FILENAMES)");
    switch (request.kind) {
    case Kind::Preferred:
        for (int preferred : {VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU,
                              VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU, VK_PHYSICAL_DEVICE_TYPE_CPU})
            for (size_t i = 0; i < devices.size(); ++i)
                if (devices[i].type == preferred) return i;
        return 0;
    case Kind::Index:
        if (request.index < devices.size()) return size_t(request.index);
        // Not an index here: a number in a name, as before ("3090" for an RTX 3090).
        for (size_t i = 0; i < devices.size(); ++i)
            if (devices[i].name.find(request.name) != std::string::npos) return i;
        break;
    case Kind::GpuOrdinal: {
        // The GPUs in enumeration order, then the other devices: on a node whose Vulkan
        // also lists lavapipe, ordinal k is still the k-th GPU.
        std::vector<size_t> order;
        for (bool gpus : {true, false})
            for (size_t i = 0; i < devices.size(); ++i)
                if (is_gpu(devices[i].type) == gpus) order.push_back(i);
        if (request.index < order.size()) return order[size_t(request.index)];
        break;
    }
    case Kind::Uuid:
        for (size_t i = 0; i < devices.size(); ++i)
            if (devices[i].uuid == request.uuid) return i;
        break;
    case Kind::Name:
        for (size_t i = 0; i < devices.size(); ++i)
            if (devices[i].name.find(request.name) != std::string::npos) return i;
        break;
    }
    fail_runtime("no Vulkan device matches " + request.source + "; devices: " + describe(devices));
}

} // namespace ag::vk
