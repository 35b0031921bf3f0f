#pragma once
// afterglow-view's command line and the input it names (the demo scene, a glTF scene or
// an EXR frame), with the CLI's meanings and exit codes (ag::Error kinds).
#include "samples/cli/frame_range.h"
#include "samples/viewer/error_view.h"
#include "samples/viewer/graph_session.h"
#include "samples/viewer/presenter.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace viewer {

extern const char* const kViewerUsage;

struct ViewerArgs {
    std::string graph, scene, input, camera, device, screenshot, save_path;
    std::string compare;        // --compare NODE: the A/B view's left side is NODE's input
    std::string compare_preset; // --compare-preset P.json: the left side is that graph file
    std::string reference;      // --reference ref.png|exr: the error view's reference
    ErrorView error_view = ErrorView::Flip; // --error-view image|difference|flip
    std::string save_camera; // --save-camera: where C (and the end of a run) write the camera
    float orbit_deg = 0;     // --orbit DEG: orbit this far before every frame after the first
    uint32_t width = 960, height = 540;
    PresentMode present_mode = PresentMode::Fifo;
    uint64_t frames = 0;     // --frames N: presented frames, 0: until the window closes
    std::string frame_range; // --frames A-B[xSTEP]: a sequence input's frames (the CLI's)
    double fps = 24;         // --fps: a sequence's playback rate
    uint64_t pause_at = 0;   // --pause-at N: pause before frame N (as the space key; tests)
    std::optional<std::array<uint32_t, 2>> probe; // --probe X,Y: the pixel probe on, at X,Y
    std::vector<std::string> edits; // --edit "...": graph edits before the first frame (tests)
    uint32_t scopes = 0;            // --scopes histogram,waveform,vectorscope (ScopeBits)
    uint64_t hide_ui_at = 0; // --hide-ui-at N: hide the UI before frame N (as the H key; tests)
    uint64_t resize_at = 0;
    uint32_t resize_width = 0, resize_height = 0;
    bool overlay = true, validation = false, split = false, verbose = false, help = false;
    bool screenshot_ui = false; // --screenshot-ui: screenshots with the UI drawn over the frame
};

// Throws ag::Error (Config) naming the bad argument.
ViewerArgs parse_viewer_args(int argc, char** argv);
// The frames of --input, as the CLI resolves them (a #### / %04d pattern with or without
// --frames A-B, a directory of .exr files, or a single file). Throws ag::Error.
ag::cli::SequenceInput input_frames(const ViewerArgs& args);
// The scene: the demo scene, the glTF, or the EXR input's first frame (`frames` from
// input_frames). Throws ag::Error (InputData / Config) naming the file.
SceneSource load_source(const ViewerArgs& args, const ag::cli::SequenceInput* frames);

} // namespace viewer
