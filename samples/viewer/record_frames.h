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
#include "samples/viewer/scopes.h"

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace viewer {

// What changes from frame to frame besides the images (the camera's pose is the session's).
struct FrameValues {
    float dt_s = 1.0f / 60.0f; // temporal nodes
    // film_grain's noise frame (FrameInputs::shot_frame): the presented frame's number, so
    // the grain moves as in a played shot.
    uint32_t shot_frame = 0;
    // The pixel probe's pixel (window coordinates), when the session's probe is on.
    std::optional<std::array<uint32_t, 2>> probe;
    // The error view: copy the graph's whole output for take_output(); show the image given
    // to show_image() in place of the graph's frame.
    bool copy_output = false;
    bool show_image = false;
    uint32_t scopes = 0; // ScopeBits to compute on the graph's output (scopes.h)
};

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
    // (finished: the presenter waited on that frame's fence) into the session. Both record
    // with the session's camera pose: a camera move needs no rebuild.
    std::vector<Blit> record(VkCommandBuffer cmd, ag::Pipeline* main, ag::Pipeline* b,
                             float divider, const FrameValues& values);
    uint64_t frames_recorded() const { return recorded_; }
    // An EXR sequence's next frame (the size and slots of the first): its pixels go into the
    // input images at the start of the next recorded frame, copied from that frame slot's
    // staging buffer behind a barrier after the earlier frames' reads: no wait.
    void set_input(const ag::FrameInputs& frame);
    // The probe's values after each node, from the last recorded frame whose fence has been
    // waited on (two frames back; after wait_idle(), call collect_all_probes() first to get
    // the very last one), and the pixel they are of.
    const std::vector<ProbeSample>& probe_samples() const { return probe_samples_; }
    std::array<uint32_t, 2> probe_pixel() const { return probe_pixel_; }
    void collect_all_probes(); // the device is idle: take the last frame's copies
    // The error view. take_output: the newest finished copy of the graph's output (display
    // values as RGBA floats), once; false if none arrived since the last call. show_image:
    // 8-bit RGBA of the graph's size, uploaded inside the next recorded frame.
    bool take_output(ag::Image& out);
    // The scopes' newest counts (empty before the first frame with a scope on finishes).
    const ScopeCounts& scope_counts() const;
    void show_image(std::vector<uint8_t> rgba, uint32_t width, uint32_t height);

  private:
    struct Target {
        VkImage image = VK_NULL_HANDLE;
        VkImageView view = VK_NULL_HANDLE;
        VkDeviceMemory memory = VK_NULL_HANDLE;
        uint32_t width = 0, height = 0;
        VkFormat format = VK_FORMAT_UNDEFINED;
        VkImageUsageFlags usage = 0; // as created
    };
    // The image as record() is told of it: every field (record checks them).
    static ag::graph::HostImage described(const Target& t) {
        return {t.image, t.view, t.format, {t.width, t.height}, t.usage};
    }
    void make(Target& t, uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage);
    void destroy(Target& t);
    // `t` as a w x h image of `format` (recreated after a rebuild, which waited for the device).
    void ensure(Target& t, uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage);
    Blit record_one(VkCommandBuffer cmd, ag::Pipeline& p, Target& out, const FrameValues& values);
    void record_probe_copies(VkCommandBuffer cmd, uint32_t slot, std::array<uint32_t, 2> pixel);
    void collect_probe(uint32_t slot);
    void record_output_copy(VkCommandBuffer cmd, uint32_t slot);
    void record_image_upload(VkCommandBuffer cmd);
    void upload_inputs();
    // The slot's pixels as the texels of the host image bound to `name` (r32f or rgba32f).
    static std::vector<float> texels(const ag::FrameInputs& f, const std::string& slot,
                                     VkFormat format);
    void record_input_copies(VkCommandBuffer cmd);
    struct Staging {
        VkBuffer buffer = VK_NULL_HANDLE;
        VkDeviceMemory memory = VK_NULL_HANDLE;
        void* map = nullptr;
        VkDeviceSize size = 0;
    };

    Presenter& presenter_;
    GraphSession& session_;
    Target out_main_, out_b_;          // one each: the graph's leading barrier orders frames
    std::map<std::string, Target> in_; // "scene.color" ... of an EXR source
    const ag::FrameInputs* pending_ = nullptr; // set_input's frame, not yet copied
    Staging staging_[Presenter::kFramesInFlight];
    uint64_t recorded_ = 0;
    // The probe: an image per tap (but the graph's output, which has one), and per frame
    // slot the 1x1 copies' buffer (16 bytes a tap) and what was copied into it.
    std::map<std::string, Target> probe_images_;
    struct ProbeSlot {
        Staging buffer;
        std::vector<ProbeSample> copied;
        std::array<uint32_t, 2> pixel = {0, 0};
    };
    ProbeSlot probe_slots_[Presenter::kFramesInFlight];
    std::vector<ProbeSample> probe_samples_;
    std::array<uint32_t, 2> probe_pixel_ = {0, 0};
    uint32_t last_slot_ = 0;
    // The error view: per slot the output's copy (its format and size), the newest one
    // collected, and the image shown instead of the frame with its pending upload.
    struct OutputSlot {
        Staging buffer;
        bool copied = false;
        VkFormat format = VK_FORMAT_UNDEFINED;
        uint32_t width = 0, height = 0;
    };
    OutputSlot output_slots_[Presenter::kFramesInFlight];
    std::optional<ag::Image> output_;
    Target shown_;
    std::vector<uint8_t> shown_pending_;
    uint32_t shown_width_ = 0, shown_height_ = 0;
    Staging shown_staging_[Presenter::kFramesInFlight];
    std::unique_ptr<Scopes> scopes_; // made when a scope is first turned on
};

} // namespace viewer
