// afterglow-view: a window on the render graph. See docs/viewer.md.
// Exit codes as the CLI's: 0 done, 2 bad config or arguments, 3 bad input data, 4 no
// display, no device, a Vulkan/runtime failure or validation messages.
#include "engine/base/error.h"
#include "engine/base/json_messages.h"
#include "engine/config/config.h"
#include "engine/io/atomic_file.h"
#include "engine/io/png.h"
#include "samples/viewer/camera_control.h"
#include "samples/viewer/graph_edits.h"
#include "samples/viewer/graph_session.h"
#include "samples/viewer/overlay.h"
#include "samples/viewer/presenter.h"
#include "samples/viewer/print_line.h"
#include "samples/viewer/record_frames.h"
#include "samples/viewer/sequence_player.h"
#include "samples/viewer/viewer_args.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include <unistd.h>

using namespace viewer;
using Clock = std::chrono::steady_clock;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
    g_stop = 1;
}

// Keys and wheel arrive through GLFW callbacks (the overlay's backend chains to these).
std::vector<int> g_keys;
float g_scroll = 0;
void on_key(GLFWwindow*, int key, int, int action, int) {
    if (action == GLFW_PRESS) g_keys.push_back(key);
}
void on_scroll(GLFWwindow*, double, double y) {
    g_scroll += float(y);
}

void write_screenshot(const std::string& path, const Pixels& p) {
    ag::Image img(p.width, p.height, 3);
    for (size_t i = 0; i < img.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c)
            img.data[i * 3 + size_t(c)] = float(p.rgba[i * 4 + size_t(c)]) / 255.0f;
    ag::write_png(path, img);
}

void save_camera(const ag::scene::Camera& camera, const std::string& path, ViewState& view) {
    try {
        const std::string text = camera_file_text(camera);
        ag::write_file_atomic(path, text.data(), text.size());
        view.status = "saved the camera to " + path;
    } catch (const ag::Error& e) {
        view.status = std::string("saving the camera failed: ") + e.what();
    }
    print_line(std::cerr, "afterglow-view: " + view.status);
}

void show_error_image(const ErrorMeasure& m, ErrorView mode, RecordedFrames& frames) {
    if (mode != ErrorView::Image)
        frames.show_image(mode == ErrorView::Flip ? m.heat_rgba : m.difference_rgba, m.width,
                          m.height);
}

// The error view's numbers (afterglow compare's) into the overlay, and its image.
std::optional<ErrorMeasure> show_error(const Reference& ref, const ag::Image& frame,
                                       ViewState& view, RecordedFrames& frames) {
    if (frame.width != ref.image.width || frame.height != ref.image.height) {
        view.error_text = ag::config::echo(ref.path) + ": " + std::to_string(ref.image.width) +
                          "x" + std::to_string(ref.image.height) + ", the frame " +
                          std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                          ": no error view at another size";
        return std::nullopt;
    }
    ErrorMeasure m = measure_error(ref, frame);
    char s[160];
    std::snprintf(s, sizeof s, ": rmse %.6g, flip_mean %.6g (%s)", m.rmse, m.flip_mean,
                  m.linear ? "linear light, HDR-FLIP" : "display values, LDR-FLIP");
    view.error_text = ag::config::echo(ref.path) + s;
    show_error_image(m, view.error_view, frames);
    return m;
}

// Each scope's non-zero counts as index:count (tests/viewer checks them against a CPU
// count), the index from the scope's start in ScopeCounts' layout.
void print_scopes(const ScopeCounts& c) {
    if (c.counts.empty()) return;
    const struct {
        const char* name;
        uint32_t bit;
        size_t begin, end;
    } parts[] = {{"histogram_linear", kHistogram, ScopeCounts::kHistLinear, ScopeCounts::kHistEv},
                 {"histogram_ev", kHistogram, ScopeCounts::kHistEv, ScopeCounts::kWave},
                 {"waveform", kWaveform, ScopeCounts::kWave, ScopeCounts::kVector},
                 {"vectorscope", kVectorscope, ScopeCounts::kVector, ScopeCounts::kTotal}};
    for (const auto& p : parts) {
        if (!(c.which & p.bit)) continue;
        std::string line = std::string("afterglow-view: scope ") + p.name;
        for (size_t i = p.begin; i < p.end; ++i)
            if (c.counts[i])
                line += " " + std::to_string(i - p.begin) + ":" + std::to_string(c.counts[i]);
        std::printf("%s\n", line.c_str());
    }
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

int run(const ViewerArgs& args) {
    std::optional<ag::cli::SequenceInput> input;
    if (!args.input.empty()) input = input_frames(args);
    SceneSource source = load_source(args, input ? &*input : nullptr);
    // A numbered input (a pattern or a directory) plays; a single file is a still.
    std::optional<SequencePlayer> player;
    if (input && input->numbered) player.emplace(*input, args.fps, source.frame);
    // The graph and the arguments that name its nodes are checked before any window opens,
    // so a bad config is exit 2 with or without a display.
    const ag::config::GraphConfig probe = ag::config::load_file(args.graph);
    if (!args.compare.empty() && !probe.find(args.compare))
        ag::fail_config("--compare " + args.compare + ": the graph has no node of that id");
    if (!args.compare_preset.empty()) ag::config::load_file(args.compare_preset);
    for (const std::string& e : args.edits)
        edits::parse_edit(e); // the syntax, before any window
    std::optional<Reference> reference;
    if (!args.reference.empty()) {
        reference = load_reference(args.reference);
        const uint32_t w = source.rendered ? args.width : source.width;
        const uint32_t h = source.rendered ? args.height : source.height;
        if (reference->image.width != w || reference->image.height != h)
            ag::fail_config("--reference " + ag::config::echo(args.reference) + " is " +
                            std::to_string(reference->image.width) + "x" +
                            std::to_string(reference->image.height) + ", the frame " +
                            std::to_string(w) + "x" + std::to_string(h) +
                            " (the error view needs the same size)");
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);

    // Validation and the device choice as the CLI's (environment, then flags); the
    // presenter picks the device and afterglow adopts it.
    ag::vk::ContextOptions co = ag::vk::ContextOptions::from_environment();
    if (!args.device.empty()) co.device = args.device;
    if (args.validation) co.validation = true;

    PresenterOptions po;
    po.width = source.rendered ? args.width : source.width;
    po.height = source.rendered ? args.height : source.height;
    if (args.probe && ((*args.probe)[0] >= po.width || (*args.probe)[1] >= po.height))
        ag::fail_config("--probe " + std::to_string((*args.probe)[0]) + "," +
                        std::to_string((*args.probe)[1]) + ": outside the " +
                        std::to_string(po.width) + "x" + std::to_string(po.height) + " frame");
    po.mode = args.present_mode;
    po.validation = co.validation;
    po.device = co.device;
    po.output = graph_output(probe); // an HDR swapchain where the graph and the display allow
    Presenter presenter(po);
    GLFWwindow* window = presenter.window();
    glfwSetKeyCallback(window, on_key);
    glfwSetScrollCallback(window, on_scroll);

    ag::vk::HostDevice hd;
    hd.instance = presenter.instance();
    hd.physical_device = presenter.physical_device();
    hd.device = presenter.device();
    hd.queue_family = presenter.queue_family();
    hd.api_version = VK_API_VERSION_1_3;
    hd.enabled_features = presenter.enabled_features();
    hd.debug_utils = presenter.debug_utils();
    ag::vk::Context ctx(hd);

    GraphSession session(ctx, args.graph, std::move(source));
    session.use_record_path(Presenter::kFramesInFlight, [&] { presenter.wait_idle(); });
    session.set_probe(args.probe.has_value());
    session.start(po.width, po.height);
    for (const std::string& e : args.edits)
        if (!session.edit(edits::parse_edit(e)))
            ag::fail_config("--edit " + ag::config::echo(e) + ": " + session.last_error());
    RecordedFrames frames(presenter, session);
    print_line(std::cout, "afterglow-view: pid " + std::to_string(::getpid()) + ", " +
                              session.source().description + ", graph " + args.graph +
                              "\n  device: " + ctx.device_description() +
                              " (adopted from the presenter; frames recorded into its command "
                              "buffers)");

    std::unique_ptr<Overlay> overlay;
    if (args.overlay) overlay = std::make_unique<Overlay>(presenter);
    std::optional<CameraControl> camera;
    if (session.is_scene()) camera.emplace(*session.source().camera);
    const std::string camera_path =
        args.save_camera.empty() ? "afterglow-view-camera.json" : args.save_camera;

    ViewState view;
    view.split = args.split;
    view.swapchain = presenter.swapchain_note();
    view.compare_node = args.compare;
    view.compare_preset = args.compare_preset;
    view.save_as = args.save_path;
    view.has_reference = reference.has_value();
    view.scopes = args.scopes;
    view.error_view = args.error_view;
    // The error view's last measure (re-shown when the mode changes) and when it was taken.
    std::optional<ErrorMeasure> measured;
    ErrorView shown_view = view.error_view;
    Clock::time_point last_measure{};
    std::string measured_key; // what the measured frame showed: graph build, pose, sequence frame
    if (!args.compare_preset.empty()) session.add_preset(args.compare_preset);
    view.probe = args.probe.has_value();
    if (args.probe) view.probe_pixel = *args.probe;
    std::vector<double> present_ms, source_ms;
    Clock::time_point last_present{};
    Clock::time_point last_frame = Clock::now();
    Clock::time_point last_poll = Clock::now();
    bool save_shot = false;
    uint64_t frame = 0, shots = 0;
    const uint64_t waits_before_loop = presenter.device_waits(); // the EXR upload, the fonts
    for (;;) {
        glfwPollEvents();
        // The last frame: the count is reached, or a signal / the window asks to stop (it is
        // still drawn, so --screenshot gets it).
        const bool last =
            (args.frames && frame + 1 >= args.frames) || g_stop || presenter.should_close();
        if (args.resize_at && frame == args.resize_at)
            glfwSetWindowSize(window, int(args.resize_width), int(args.resize_height));
        const Clock::time_point now = Clock::now();
        const float dt = std::chrono::duration<float>(now - last_frame).count();
        last_frame = now;

        // Keys (unless a text field of the overlay has them).
        const bool keys_free = !overlay || !view.ui_visible || !overlay->wants_keyboard();
        for (int key : g_keys) {
            if (!keys_free) break;
            const bool flying = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
            if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(window, GLFW_TRUE);
            const bool ctrl = glfwGetKey(window, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS ||
                              glfwGetKey(window, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS;
            if (ctrl && (key == GLFW_KEY_Z || key == GLFW_KEY_Y)) {
                if (!(key == GLFW_KEY_Z ? session.undo() : session.redo()))
                    view.status = key == GLFW_KEY_Z ? "nothing to undo" : "nothing to redo";
                continue;
            }
            if (key == GLFW_KEY_H) view.ui_visible = !view.ui_visible;
            if (key == GLFW_KEY_G) view.graph_on = !view.graph_on;
            if (key == GLFW_KEY_B) view.split = !view.split;
            if (key == GLFW_KEY_F12 || key == GLFW_KEY_P) save_shot = true;
            if (key == GLFW_KEY_C && camera) save_camera(camera->camera(), camera_path, view);
            if (key == GLFW_KEY_SPACE && player) player->toggle_pause();
            if (key == GLFW_KEY_S && !flying) {
                try {
                    session.save(args.save_path);
                    view.status = "saved the parameters to " + args.save_path;
                } catch (const ag::Error& e) {
                    view.status = std::string("save failed: ") + e.what();
                }
                print_line(std::cerr, "afterglow-view: " + view.status);
            }
        }
        g_keys.clear();

        // Files on disk: often enough to feel live, rarely enough to cost nothing.
        if (args.frames || now - last_poll > std::chrono::milliseconds(250)) {
            session.poll_files();
            last_poll = now;
        }
        session.set_size(presenter.width(), presenter.height());
        if (camera) {
            const bool mouse_free =
                (!overlay || !view.ui_visible || !overlay->wants_mouse()) && !view.dragging_divider;
            camera->scroll(g_scroll);
            bool moved = camera->update(window, dt, mouse_free, keys_free);
            if (args.orbit_deg != 0 && frame > 0) {
                camera->orbit(args.orbit_deg * 3.14159265f / 180.0f, 0.0f);
                moved = true;
            }
            // Per-frame data of the next recording: no rebuild, no device wait.
            if (moved) session.set_camera_pose(camera->camera().world_from_camera);
        }
        g_scroll = 0;

        FrameValues values;
        values.dt_s = frame == 0 ? 1.0f / 60.0f : dt;
        values.shot_frame = uint32_t(frame);
        if (view.probe) values.probe = view.probe_pixel;
        values.show_image = reference && view.error_view != ErrorView::Image;
        values.scopes = view.scopes;
        if (player) {
            if (args.pause_at && frame == args.pause_at) player->toggle_pause();
            // A scripted run's clock: 1/60 s a frame, so tests see what a 60 Hz display does.
            if (frame > 0 && player->advance(args.frames ? 1.0 / 60.0 : double(dt))) {
                try {
                    frames.set_input(player->pixels());
                } catch (const ag::Error& e) {
                    view.status = e.what(); // the last good frame stays on screen
                    print_line(std::cerr, std::string("afterglow-view: error: ") + e.what());
                }
            }
            // The grain of a played shot follows its frame numbers, as `afterglow run` does.
            values.shot_frame = uint32_t(player->frame_number());
            view.playback = "sequence frame " + std::to_string(player->frame_number()) + " (" +
                            std::to_string(player->index() + 1) + " of " +
                            std::to_string(player->size()) + ") at " +
                            ag::config::number_text(player->fps()) + " fps" +
                            (player->paused() ? ", paused (space)" : "");
        }
        if (args.hide_ui_at && frame == args.hide_ui_at) view.ui_visible = !view.ui_visible;
        // A hidden UI is not built: it takes no input and draws nothing.
        const bool ui = overlay && view.ui_visible;
        view.probe_samples = frames.probe_samples();
        view.scope_counts = &frames.scope_counts();
        view.probe_samples_pixel = frames.probe_pixel();
        const bool probe_was = view.probe;
        bool edited = ui && overlay->build(session, view);
        if (view.probe != probe_was) {
            // The probe's taps are extra outputs of the graph: a rebuild.
            session.set_probe(view.probe);
            edited = true;
        }
        if (edited && !session.rebuild())
            print_line(std::cerr, "afterglow-view: error: " + session.last_error());
        // The error view: a copy of the output every frame of a scripted run; else when what
        // the frame shows changed (a build, the camera, a sequence frame), and every 5 s
        // for temporal nodes: FLIP runs on the CPU, seconds a frame on a CPU device.
        if (reference) {
            std::string key = std::to_string(session.generation()) + "/" +
                              std::to_string(player ? player->frame_number() : 0);
            if (const auto& pose = session.camera_pose())
                key.append(reinterpret_cast<const char*>(pose->data()), sizeof(*pose));
            values.copy_output =
                args.frames || key != measured_key || now - last_measure > std::chrono::seconds(5);
            if (values.copy_output) {
                measured_key = std::move(key);
                last_measure = now;
            }
        }
        // The B side (built here, outside the frame's recording, when first needed).
        ag::Pipeline* raw = !view.graph_on ? session.compare_pipeline("")
                            : !view.split  ? nullptr
                            : view.compare_preset.empty()
                                ? session.compare_pipeline(view.compare_node)
                                : session.preset_pipeline(view.compare_preset);
        // Graph off: B alone (if it built); split: B left of the divider, the graph right.
        ag::Pipeline* main_graph = (!view.graph_on && raw) ? nullptr : &session.pipeline();
        if (main_graph && !(view.split && view.graph_on)) raw = nullptr;
        const FrameRecorder record_graphs = [&](VkCommandBuffer cmd) {
            const Clock::time_point s0 = Clock::now();
            std::vector<Blit> blits = frames.record(cmd, main_graph, raw, view.divider, values);
            source_ms.push_back(
                std::chrono::duration<double, std::milli>(Clock::now() - s0).count());
            view.source_ms = source_ms.back();
            return blits;
        };

        const bool capture = save_shot || (last && !args.screenshot.empty());
        Pixels shot;
        const bool shown =
            presenter.present(record_graphs,
                              ui ? std::function<void(VkCommandBuffer)>(
                                       [&](VkCommandBuffer cmd) { overlay->record(cmd); })
                                 : std::function<void(VkCommandBuffer)>(),
                              capture ? &shot : nullptr, args.screenshot_ui);
        if (!shown) {
            // Swapchain recreated (the frame is drawn again) or minimised: wait for events
            // rather than spin.
            int w = 0, h = 0;
            glfwGetFramebufferSize(window, &w, &h);
            if (w == 0 || h == 0) glfwWaitEventsTimeout(0.1);
            continue;
        }
        if (ag::Image out; reference && frames.take_output(out)) {
            measured = show_error(*reference, out, view, frames);
            shown_view = view.error_view;
        }
        if (measured && shown_view != view.error_view) {
            shown_view = view.error_view;
            show_error_image(*measured, view.error_view, frames);
        }
        const Clock::time_point presented = Clock::now();
        if (last_present != Clock::time_point{}) {
            present_ms.push_back(
                std::chrono::duration<double, std::milli>(presented - last_present).count());
            view.present_ms = present_ms.back();
        }
        last_present = presented;
        if (capture) {
            std::string path = args.screenshot;
            if (save_shot && (path.empty() || !last))
                path = path.empty() ? "afterglow-view-" + std::to_string(++shots) + ".png" : path;
            write_screenshot(path, shot);
            view.status = "wrote " + path;
            print_line(std::cout, "afterglow-view: wrote " + path + " (" +
                                      std::to_string(shot.width) + "x" +
                                      std::to_string(shot.height) + ")");
            save_shot = false;
        }
        if (args.verbose)
            std::cout << "afterglow-view: frame " << frame << " presented, graph "
                      << session.generation()
                      << (player ? ", sequence frame " + std::to_string(player->frame_number())
                                 : std::string())
                      << std::endl;
        ++frame;
        if (last) break;
    }
    const uint64_t loop_waits = presenter.device_waits() - waits_before_loop;
    presenter.wait_idle();
    if (args.probe || reference || args.scopes) frames.collect_all_probes(); // the last frame's
    if (args.scopes) print_scopes(frames.scope_counts());
    if (ag::Image out; reference && frames.take_output(out)) {
        show_error(*reference, out, view, frames);
        std::printf("afterglow-view: error against %s\n", view.error_text.c_str());
    }
    if (args.probe) {
        // The last frame's values (tests/viewer compares them with the CLI's node outputs).
        const std::array<uint32_t, 2> px = frames.probe_pixel();
        for (const ProbeSample& s : frames.probe_samples())
            std::printf("afterglow-view: probe %u,%u after %s\n", px[0], px[1], s.text().c_str());
    }
    if (camera && !args.save_camera.empty()) save_camera(camera->camera(), camera_path, view);
    if (!args.edits.empty()) {
        session.save(args.save_path);
        print_line(std::cout, "afterglow-view: saved the edited graph to " + args.save_path);
    }
    overlay.reset();
    // Every frame has finished: the last one's timings are readable now.
    if (const uint64_t n = session.frames_recorded(session.pipeline()); n > 0) {
        std::vector<ag::graph::PassTiming> t = session.pipeline().frame_timings(n - 1);
        if (!t.empty()) session.set_timings(std::move(t));
    }

    std::printf("afterglow-view: %llu frames at %ux%u; present-to-present median %.3f ms, "
                "CPU record median %.3f ms, last GPU frame %.3f ms\n",
                static_cast<unsigned long long>(frame), presenter.width(), presenter.height(),
                median(present_ms), median(source_ms), session.gpu_frame_ms());
    // What proves the record path (tests/viewer checks it): graphs recorded, and the
    // pipeline holds no host-visible memory (the CPU-image path's staging would be > 0);
    // and what proves frames overlap: builds and device waits (a camera move adds neither).
    std::printf("afterglow-view: frame source: record path, %llu graphs recorded, pipeline "
                "host-visible bytes %llu\n",
                static_cast<unsigned long long>(frames.frames_recorded()),
                static_cast<unsigned long long>(session.pipeline().host_visible_bytes()));
    std::printf("afterglow-view: graph builds %u, device waits in the frame loop %llu\n",
                session.generation(), static_cast<unsigned long long>(loop_waits));
    // The last frame's per-pass GPU times (samples/viewer/bench.sh reads a copy-like pass).
    if (args.verbose)
        for (const ag::graph::PassTiming& t : session.timings())
            std::printf("afterglow-view: pass %s %.3f ms\n", ag::config::echo(t.name).c_str(),
                        t.ms);
    const size_t messages = ctx.validation_error_count() + presenter.validation_message_count();
    if (co.validation && messages > 0) {
        for (const std::string& m : ctx.validation_messages())
            print_line(std::cerr, "validation: " + m);
        for (const std::string& m : presenter.validation_messages())
            print_line(std::cerr, "validation (present): " + m);
        std::cerr << "afterglow-view: error: " << messages << " validation messages\n";
        return 4;
    }
    if (co.validation) std::cout << "afterglow-view: validation: 0 messages\n";
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        const ViewerArgs args = parse_viewer_args(argc, argv);
        if (args.help) {
            std::cout << kViewerUsage;
            return 0;
        }
        return run(args);
    } catch (const ag::Error& e) {
        print_line(std::cerr, std::string("afterglow-view: error: ") + e.what());
        return e.exit_code();
    } catch (const std::exception& e) {
        print_line(std::cerr, std::string("afterglow-view: internal error: ") + e.what());
        return 4;
    }
}
