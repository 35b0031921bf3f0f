#pragma once
// The window's frame source: the recorded GPU path of the embedding API (docs/embedding.md).
// The presenter's device is afterglow's (ag::vk::HostDevice); each frame the graph, and the
// A/B view's second graph, are recorded with Pipeline::record into the presenter's
// per-frame command buffer, writing output images owned here, which the presenter blits
// into the swapchain image. No submit, no wait and no host-visible memory on the way: the
// only CPU waits are the presenter's per-frame fences. (frame_source.h is the CPU-image
// path, kept for the in-process tests that have no window.)
#include "samples/viewer/graph_session.h"
#include "samples/viewer/presenter.h"

#include <map>
#include <string>

namespace viewer {

class RecordedFrames {
  public:
    // Uploads an EXR source's slots into host images once (a rendered scene needs none).
    RecordedFrames(Presenter& presenter, GraphSession& session);
    ~RecordedFrames();
    RecordedFrames(const RecordedFrames&) = delete;
    RecordedFrames& operator=(const RecordedFrames&) = delete;

    // Records `main` (may be null: only `b`) and, for the A/B view, `b` left of
    // `divider` (a fraction of the window's width); returns the presenter's blits.
    // Before recording a pipeline's frame n, takes the per-pass times of its frame n - 2
    // (finished: the presenter waited on that frame's fence) into the session.
    std::vector<Blit> record(VkCommandBuffer cmd, ag::Pipeline* main, ag::Pipeline* b,
                             float divider, float dt_s);
    uint64_t frames_recorded() const { return recorded_; }

  private:
    struct Target {
        VkImage image = VK_NULL_HANDLE;
        VkImageView view = VK_NULL_HANDLE;
        VkDeviceMemory memory = VK_NULL_HANDLE;
        uint32_t width = 0, height = 0;
        VkFormat format = VK_FORMAT_UNDEFINED;
    };
    void make(Target& t, uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage);
    void destroy(Target& t);
    Blit record_one(VkCommandBuffer cmd, ag::Pipeline& p, Target& out, float dt_s);
    void upload_inputs();

    Presenter& presenter_;
    GraphSession& session_;
    Target out_main_, out_b_;          // one each: the graph's leading barrier orders frames
    std::map<std::string, Target> in_; // "scene.color" ... of an EXR source
    uint64_t recorded_ = 0;
};

} // namespace viewer
