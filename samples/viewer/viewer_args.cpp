#include "samples/viewer/viewer_args.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/config/config.h"
#include "engine/scene/camera_file.h"
#include "engine/scene/demo_scene.h"
#include "engine/scene/gltf.h"
#include "samples/viewer/scopes.h"
#include "samples/viewer/sequence_player.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace viewer {

const char* const kViewerUsage = R"(usage:
  afterglow-view [--graph G.json] [--scene scene.glb | --input frame.exr [--camera cam.json]]
                 [--input 'shot/beauty.####.exr' [--frames A-B[xSTEP]] [--fps 24] [--pause-at N]]
                 [--size WxH] [--present fifo|mailbox|immediate] [--frames N]
                 [--screenshot out.png [--screenshot-ui]] [--save tuned.json] [--no-overlay]
                 [--split [--compare NODE | --compare-preset P.json]]
                 [--device NAME|INDEX] [--validation] [--verbose]
                 [--resize-at N:WxH] [--orbit DEG] [--save-camera cam.json] [--hide-ui-at N]
                 [--probe X,Y] [--reference ref.png|ref.exr [--error-view image|difference|flip]]
                 [--scopes histogram,waveform,vectorscope] [--edit EDIT ...]

With no --graph: graph-configs/default.json; with neither --scene nor --input: the
built-in demo scene. --size: the window (default 960x540; an EXR input takes its own size).
A sequence input (a #### or %04d pattern, or a directory of .exr files; --frames A-B[xSTEP]
picks frames as `afterglow run` does) plays in a loop at --fps (default 24); space pauses,
--pause-at N pauses before frame N. A scripted run's clock moves 1/60 s per frame.
--frames N: run N frames and exit; --screenshot: write the last presented frame (with
--frames) or where F12/P write, without the UI unless --screenshot-ui. --resize-at N:WxH:
resize the window before frame N (tests).
--orbit DEG: orbit the camera DEG degrees to the right before every frame after the first
(a scripted camera move). --save-camera: where C writes the camera as a camera file for
`afterglow run --camera` (default afterglow-view-camera.json); given, the run's last camera
is written there at exit too. --probe X,Y: the pixel probe on at pixel X,Y (the View
menu turns it on, a click picks the pixel); at exit, one line per node with its value.
--compare-preset P.json: the A/B view's left side is that saved tuning (listed as a preset).
Ctrl+Z / Ctrl+Y undo and redo every edit. --reference: the error view against that image
(the frame's size; `afterglow compare`'s FLIP and RMSE in the overlay and, at exit, on
stdout); --error-view: what replaces the frame: the FLIP heat map (default), the
difference x4, or the image itself. --scopes: those scopes on (the View menu toggles each;
computed on the GPU); at exit, their counts on stdout. --edit (repeatable): a graph edit
made before the first frame as the overlay's node menu makes it ("insert TYPE after|before
ID", "insert TYPE first", "remove ID", "up ID", "down ID", "rewire ID.SLOT REF"); the
edited graph is written to --save at exit.
Keys: H hide/show the UI (--hide-ui-at N: before frame N), G graph on/off, B A/B split,
S save parameters (to --save, default <graph>.saved.json), C save the camera, space pause
a sequence, F12/P screenshot, Esc quit. Mouse: left drag orbit, right drag look (+WASDQE
fly), wheel dolly.
Exit codes: 0 done, 2 bad config or arguments, 3 bad input data, 4 no display, no device,
a Vulkan failure or validation messages.
)";

namespace {

void parse_size(const std::string& flag, const std::string& s, uint32_t& w, uint32_t& h) {
    unsigned long a = 0, b = 0;
    char x = 0, extra = 0;
    if (std::sscanf(s.c_str(), "%lu%c%lu%c", &a, &x, &b, &extra) != 3 || x != 'x' || a == 0 ||
        b == 0 || a > 16384 || b > 16384)
        ag::fail_config(flag + " " + s + ": expected WxH with each side 1..16384");
    w = uint32_t(a);
    h = uint32_t(b);
}

uint64_t parse_count(const std::string& flag, const std::string& s) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
    if (s.empty() || *end || s[0] == '-') ag::fail_config(flag + " " + s + ": expected a count");
    return v;
}

std::string default_graph() {
    if (const char* d = std::getenv("AFTERGLOW_CONFIG_DIR"))
        return std::string(d) + "/default.json";
    return std::string(AG_SOURCE_CONFIG_DIR) + "/default.json";
}

} // namespace

ViewerArgs parse_viewer_args(int argc, char** argv) {
    ViewerArgs a;
    const std::vector<std::string> flags = {"--no-overlay", "--validation",    "--split",
                                            "--verbose",    "--screenshot-ui", "--help"};
    const std::vector<std::string> options = {
        "--graph",      "--scene",      "--input",      "--camera",         "--size",
        "--present",    "--frames",     "--screenshot", "--save",           "--device",
        "--resize-at",  "--compare",    "--orbit",      "--save-camera",    "--fps",
        "--pause-at",   "--hide-ui-at", "--probe",      "--compare-preset", "--reference",
        "--error-view", "--scopes",     "--edit"};
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        if (s == "--no-overlay")
            a.overlay = false;
        else if (s == "--validation")
            a.validation = true;
        else if (s == "--split")
            a.split = true;
        else if (s == "--verbose")
            a.verbose = true;
        else if (s == "--screenshot-ui")
            a.screenshot_ui = true;
        else if (s == "--help" || s == "-h")
            a.help = true;
        else if (std::find(options.begin(), options.end(), s) != options.end()) {
            if (i + 1 >= argc) ag::fail_config(s + " needs a value");
            const std::string v = argv[++i];
            if (s == "--graph")
                a.graph = v;
            else if (s == "--scene")
                a.scene = v;
            else if (s == "--input")
                a.input = v;
            else if (s == "--camera")
                a.camera = v;
            else if (s == "--device")
                a.device = v;
            else if (s == "--screenshot")
                a.screenshot = v;
            else if (s == "--compare")
                a.compare = v;
            else if (s == "--compare-preset")
                a.compare_preset = v;
            else if (s == "--edit")
                a.edits.push_back(v);
            else if (s == "--reference")
                a.reference = v;
            else if (s == "--scopes") {
                for (size_t at = 0; at <= v.size();) {
                    const size_t end = std::min(v.find(',', at), v.size());
                    const std::string name = v.substr(at, end - at);
                    if (name == "histogram")
                        a.scopes |= kHistogram;
                    else if (name == "waveform")
                        a.scopes |= kWaveform;
                    else if (name == "vectorscope")
                        a.scopes |= kVectorscope;
                    else
                        ag::fail_config("--scopes " + ag::config::echo(v) + ": " +
                                        ag::config::echo(name) +
                                        " is not histogram, waveform or vectorscope");
                    at = end + 1;
                }
            } else if (s == "--error-view") {
                if (v == "image")
                    a.error_view = ErrorView::Image;
                else if (v == "difference")
                    a.error_view = ErrorView::Difference;
                else if (v == "flip")
                    a.error_view = ErrorView::Flip;
                else
                    ag::fail_config("--error-view " + ag::config::echo(v) +
                                    ": expected image, difference or flip");
            } else if (s == "--save")
                a.save_path = v;
            else if (s == "--save-camera")
                a.save_camera = v;
            else if (s == "--orbit") {
                char* end = nullptr;
                a.orbit_deg = std::strtof(v.c_str(), &end);
                if (v.empty() || *end || !std::isfinite(a.orbit_deg) || std::abs(a.orbit_deg) > 180)
                    ag::fail_config("--orbit " + v + ": expected degrees in -180..180");
            } else if (s == "--size")
                parse_size(s, v, a.width, a.height);
            else if (s == "--frames" && v.find('-') != std::string::npos)
                a.frame_range = v; // checked with the input (ag::cli::resolve_sequence)
            else if (s == "--frames")
                a.frames = parse_count(s, v);
            else if (s == "--fps")
                a.fps = ag::cli::parse_fps(v);
            else if (s == "--pause-at")
                a.pause_at = parse_count(s, v);
            else if (s == "--hide-ui-at")
                a.hide_ui_at = parse_count(s, v);
            else if (s == "--probe") {
                unsigned long px = 0, py = 0;
                char comma = 0, extra = 0;
                if (std::sscanf(v.c_str(), "%lu%c%lu%c", &px, &comma, &py, &extra) != 3 ||
                    comma != ',' || px > 16383 || py > 16383 || v[0] == '-')
                    ag::fail_config("--probe " + ag::config::echo(v) +
                                    ": expected X,Y (pixels from the top left, each 0..16383)");
                a.probe = std::array<uint32_t, 2>{uint32_t(px), uint32_t(py)};
            } else if (s == "--present") {
                if (v == "fifo")
                    a.present_mode = PresentMode::Fifo;
                else if (v == "mailbox")
                    a.present_mode = PresentMode::Mailbox;
                else if (v == "immediate")
                    a.present_mode = PresentMode::Immediate;
                else
                    ag::fail_config("--present " + v + ": expected fifo, mailbox or immediate");
            } else if (s == "--resize-at") {
                const size_t colon = v.find(':');
                if (colon == std::string::npos)
                    ag::fail_config("--resize-at " + v + ": expected N:WxH");
                a.resize_at = parse_count(s, v.substr(0, colon));
                parse_size(s, v.substr(colon + 1), a.resize_width, a.resize_height);
            }
        } else {
            std::vector<std::string> all = flags;
            all.insert(all.end(), options.begin(), options.end());
            ag::fail_config("unknown argument " + s + ag::config::nearest(s, all) + "\n" +
                            kViewerUsage);
        }
    }
    if (!a.scene.empty() && !a.input.empty())
        ag::fail_config("--scene and --input: give one of them");
    if (!a.compare.empty() && !a.compare_preset.empty())
        ag::fail_config("--compare and --compare-preset: give one of them");
    if (!a.frame_range.empty() && a.input.empty())
        ag::fail_config("--frames " + a.frame_range +
                        ": a frame range needs a sequence --input (a #### pattern or a directory)");
    if (a.graph.empty()) a.graph = default_graph();
    if (a.save_path.empty())
        a.save_path = (std::filesystem::path(a.graph).parent_path() /
                       (std::filesystem::path(a.graph).stem().string() + ".saved.json"))
                          .string();
    if (!a.screenshot.empty() && std::filesystem::path(a.screenshot).extension() != ".png")
        ag::fail_config("--screenshot " + a.screenshot + ": expected a .png file");
    return a;
}

ag::cli::SequenceInput input_frames(const ViewerArgs& a) {
    return ag::cli::resolve_sequence(a.input, a.frame_range);
}

SceneSource load_source(const ViewerArgs& a, const ag::cli::SequenceInput* frames) {
    SceneSource s;
    if (!a.input.empty()) {
        const std::string& path = frames ? frames->paths.front() : a.input;
        std::string mapping;
        // World-space normals are not turned into view space here (`afterglow run` does);
        // the screen-space nodes reconstruct normals from depth instead.
        s.frame = read_exr_frame(path, &mapping);
        if (frames && frames->numbered) s.frame.shot_frame = uint32_t(frames->frames.front());
        s.width = s.frame.color.width;
        s.height = s.frame.color.height;
        s.description = (frames ? frames->description : a.input) + " (" + mapping + ")";
        if (!a.camera.empty())
            s.camera = ag::scene::load_camera_file(a.camera, float(s.width) / float(s.height));
        if (s.frame.depth) s.slots.insert("depth");
        if (s.frame.normal) s.slots.insert("normal");
        return s;
    }
    s.rendered = std::make_unique<ag::scene::Scene>(
        a.scene.empty() ? ag::scene::demo_scene() : ag::scene::load_gltf(a.scene));
    s.camera = s.rendered->camera;
    if (!a.camera.empty())
        s.camera = ag::scene::load_camera_file(a.camera, float(a.width) / float(a.height));
    s.description = a.scene.empty() ? "built-in demo scene" : a.scene;
    return s;
}

} // namespace viewer
