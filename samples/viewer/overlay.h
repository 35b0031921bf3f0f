#pragma once
// The Dear ImGui overlay (Debian's libimgui 1.86: GLFW + Vulkan backends; drawn inside the
// presenter's render pass, over the frame). Everything in it is generated from the graph
// config and the node registry's parameter tables: an enable toggle per node, a widget per
// parameter (finite ranges: sliders with the unit; enums: combo boxes; booleans:
// checkboxes), the per-pass GPU times, the plan and the last error.
#include "samples/viewer/error_view.h"
#include "samples/viewer/graph_session.h"
#include "samples/viewer/presenter.h"
#include "samples/viewer/scopes.h"

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace viewer {

// What the overlay shows and lets the user change besides the graph itself.
struct ViewState {
    bool ui_visible = true;     // H or the View menu: the menu bar and the panel, or nothing
    float panel_width = 400;    // the docked panel's width (dragging its edge resizes it)
    bool panel_right = false;   // docked to the window's right edge instead of its left
    bool graph_on = true;       // off: the raw scene colour (every node bypassed but gamma)
    bool split = false;         // A/B: B left of the divider, the graph's output right
    std::string compare_node;   // B: this node's input; empty: the raw scene colour
    std::string compare_preset; // B: this preset file instead (tuning against tuning)
    std::string save_as;        // the "Save as" path field
    float divider = 0.5f;       // of the window's width
    bool dragging_divider = false;
    double present_ms = 0; // present-to-present, smoothed
    double source_ms = 0;  // recording the graph(s) on the CPU, last frame
    std::string status;    // the last save / screenshot message
    std::string playback;  // a sequence: the frame shown, the rate, paused or not
    std::string swapchain; // what the window presents, and why (Presenter::swapchain_note)
    // The pixel probe: on (the graph is built with its taps), the pixel a click picked, and
    // the last values read back (RecordedFrames::probe_samples) with the pixel they are of.
    bool probe = false;
    std::array<uint32_t, 2> probe_pixel = {0, 0};
    std::vector<ProbeSample> probe_samples;
    std::array<uint32_t, 2> probe_samples_pixel = {0, 0};
    // The error view (--reference): what replaces the frame, and the numbers.
    bool has_reference = false;
    ErrorView error_view = ErrorView::Flip;
    std::string error_text;
    // Scopes (ScopeBits on) and their newest counts (RecordedFrames::scope_counts).
    uint32_t scopes = 0;
    const ScopeCounts* scope_counts = nullptr;
};

class Overlay {
  public:
    Overlay(Presenter& presenter);
    ~Overlay();
    Overlay(const Overlay&) = delete;
    Overlay& operator=(const Overlay&) = delete;

    // Builds this frame's UI; returns true when the user changed the graph (rebuild it).
    bool build(GraphSession& session, ViewState& view);
    // Records the UI built last into the presenter's render pass.
    void record(VkCommandBuffer cmd);
    bool wants_mouse() const;
    bool wants_keyboard() const;
    void set_image_count(uint32_t n);

  private:
    // `action`: a reset asked for, run once the widgets no longer hold the config.
    bool node_widgets(GraphSession& session, std::function<void()>& action);
    void presets(GraphSession& session, ViewState& view, std::function<void()>& action);
    void timings(const GraphSession& session, const ViewState& view);
    void plan(const GraphSession& session);
    void probe(const ViewState& view);
    void scopes(const GraphSession& session, const ViewState& view);
    Presenter& presenter_;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    uint32_t image_count_ = 0;
};

} // namespace viewer
