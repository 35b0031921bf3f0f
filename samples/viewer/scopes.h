#pragma once
// Scopes of the shown image, computed on the GPU by the viewer's own compute passes
// (shaders/viewer_histogram.comp, viewer_waveform.comp, viewer_vectorscope.comp) inside
// the frame's command buffer, after the graph: a luminance histogram (linear and log2 EV),
// an RGB parade and a vectorscope, each only when toggled on. They count into a small
// host-visible buffer per frame slot (460 KB), read once that slot's fence has been waited
// on: the frame itself is never read back.
#include "samples/viewer/presenter.h"

#include <cstdint>
#include <memory>
#include <vector>
#include <vulkan/vulkan.h>

namespace ag::vk {
class ShaderCompiler;
}

namespace viewer {

enum ScopeBits : uint32_t { kHistogram = 1, kWaveform = 2, kVectorscope = 4 };

// The counts as the shaders lay them out (uints).
struct ScopeCounts {
    static constexpr size_t kHistLinear = 0; // 256 bins of linear Y over [0, 1]
    static constexpr size_t kHistEv = 256;   // 256 bins of log2(Y / 0.18) over [-12, +4]
    static constexpr double kEvMin = -12, kBinsPerEv = 16;
    static constexpr size_t kWave = 512; // [channel][256 columns][128 levels]
    static constexpr size_t kWaveColumns = 256, kWaveLevels = 128;
    static constexpr size_t kVector = kWave + 3 * kWaveColumns * kWaveLevels; // [128][128]
    static constexpr size_t kVectorSize = 128;
    static constexpr size_t kTotal = kVector + kVectorSize * kVectorSize;
    std::vector<uint32_t> counts; // kTotal, or empty before the first frame arrives
    uint32_t which = 0;           // ScopeBits computed
    uint32_t width = 0, height = 0;
};

class Scopes {
  public:
    explicit Scopes(Presenter& presenter);
    ~Scopes();
    Scopes(const Scopes&) = delete;
    Scopes& operator=(const Scopes&) = delete;

    // `image` (w x h, sampled; the graph left it in TRANSFER_SRC_OPTIMAL for the transfer
    // stages, and so it is left again) into the slot's counts, for the scopes in `which`.
    void record(VkCommandBuffer cmd, uint32_t slot, VkImage image, VkImageView view, uint32_t w,
                uint32_t h, uint32_t which);
    // The slot's frame has finished: its counts become latest().
    void collect(uint32_t slot);
    const ScopeCounts& latest() const { return latest_; }

  private:
    struct Slot {
        VkBuffer buffer = VK_NULL_HANDLE;
        VkDeviceMemory memory = VK_NULL_HANDLE;
        void* map = nullptr;
        VkDeviceSize size = 0;
        VkDescriptorSet set = VK_NULL_HANDLE;
        uint32_t which = 0, width = 0, height = 0; // recorded, not yet collected
    };
    Presenter& presenter_;
    VkSampler sampler_ = VK_NULL_HANDLE;
    VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkPipeline pipelines_[3] = {}; // histogram, waveform, vectorscope
    Slot slots_[Presenter::kFramesInFlight];
    ScopeCounts latest_;
};

} // namespace viewer
