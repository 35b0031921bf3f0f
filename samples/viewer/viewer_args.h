#pragma once
// afterglow-view's command line and the input it names (the demo scene, a glTF scene or
// an EXR frame), with the CLI's meanings and exit codes (ag::Error kinds).
#include "samples/viewer/graph_session.h"
#include "samples/viewer/presenter.h"

#include <string>

namespace viewer {

extern const char* const kViewerUsage;

struct ViewerArgs {
    std::string graph, scene, input, camera, device, screenshot, save_path;
    std::string compare; // --compare NODE: the A/B view's left side is NODE's input
    uint32_t width = 960, height = 540;
    PresentMode present_mode = PresentMode::Fifo;
    uint64_t frames = 0; // 0: until the window closes
    uint64_t resize_at = 0;
    uint32_t resize_width = 0, resize_height = 0;
    bool overlay = true, validation = false, split = false, verbose = false, help = false;
};

// Throws ag::Error (Config) naming the bad argument.
ViewerArgs parse_viewer_args(int argc, char** argv);
// Throws ag::Error (InputData / Config) naming the file.
SceneSource load_source(const ViewerArgs& args);

} // namespace viewer
