// `afterglow run`: the graph on one frame or a sequence, every output written.
//
// A sequence runs in one process on one device with the graph built once; history is
// carried from frame to frame (dt = step / fps). Three things overlap: a reader thread
// loads frame n+1 and a writer thread encodes frame n-1 while the GPU works on frame n
// (the main thread records, submits, waits and reads back, the only one touching Vulkan).
#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/frame_jitter.h"
#include "engine/nodes/jitter.h"
#include "engine/pipeline.h"
#include "engine/scene/test_frame.h"
#include "samples/cli/commands.h"
#include "samples/cli/frame_range.h"
#include "samples/cli/output_encoding.h"
#include "samples/cli/outputs.h"
#include "samples/cli/progress.h"
#include "samples/cli/scene_input.h"
#include "samples/cli/scene_sequence.h"
#include "samples/cli/warmup.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <iostream>

#include <unistd.h>

namespace fs = std::filesystem;

namespace ag::cli {

namespace {

std::vector<std::string> output_names(const config::GraphConfig& c) {
    std::vector<std::string> names;
    for (const auto& [name, ref] : c.outputs)
        names.push_back(name);
    return names;
}

// One frame of the work list: rendered, and written unless it is a warm-up frame.
struct Step {
    size_t index; // into the sequence's frames
    bool write;
};

// The frames this process renders: its shard's chunk (less those --resume finds
// complete), each run of them preceded by warm-up frames that bring the temporal nodes'
// history to where a single run from the range's start would have it.
std::vector<Step> plan_steps(const std::vector<int64_t>& frames, std::pair<size_t, size_t> chunk,
                             int64_t warm_up, const std::vector<OutputFile>& files, bool resume,
                             size_t& skipped) {
    std::vector<Step> steps;
    std::optional<size_t> last; // the last index rendered
    skipped = 0;
    for (size_t k = chunk.first; k < chunk.second; ++k) {
        if (resume && outputs_complete(files, frames[k])) {
            ++skipped;
            continue;
        }
        if (!last || *last + 1 != k) {
            size_t from = k - size_t(std::min<int64_t>(int64_t(k), warm_up));
            if (last) from = std::max(from, *last + 1);
            for (size_t w = from; w < k; ++w)
                steps.push_back({w, false});
        }
        steps.push_back({k, true});
        last = k;
    }
    return steps;
}

std::optional<Shard> shard_of(const Args& a) {
    if (a.has("--shard")) return parse_shard(a.get("--shard"));
    return shard_from_slurm([](const char* n) { return std::getenv(n); });
}

// The frames this process writes, as [begin, end) indexes into the sequence's `frames`:
// --chunk A-B, else --shard I/N, else a Slurm array's task, else all of them. `label` says
// which for the summary line, empty for all. The warm-up frames before `range` come from
// the same `frames`, so a chunk renders what the single run over `frames` does.
struct Portion {
    std::pair<size_t, size_t> range;
    std::string label;
};
Portion portion_of(const Args& a, const std::vector<int64_t>& frames) {
    if (a.has("--chunk")) {
        if (a.has("--shard")) fail_config("--chunk and --shard: give one of them");
        const auto r = parse_chunk(a.get("--chunk"), frames);
        return {r, "chunk " + std::to_string(frames[r.first]) + "-" +
                       std::to_string(frames[r.second - 1])};
    }
    const std::optional<Shard> shard = shard_of(a);
    if (!shard) return {{0, frames.size()}, ""};
    const auto r = shard_chunk(frames.size(), *shard);
    return {r, "shard " + std::to_string(shard->index) + "/" + std::to_string(shard->count) +
                   (r.first < r.second ? ": frames " + std::to_string(frames[r.first]) + "-" +
                                             std::to_string(frames[r.second - 1])
                                       : ": no frames")};
}

void print_timings(const vk::Context& ctx, const Pipeline& pipeline) {
    std::cout << "device: " << ctx.device_description() << "\n";
    std::printf("%-28s %10s\n", "pass", "GPU ms");
    for (const graph::PassTiming& t : pipeline.timings())
        std::printf("%-28s %10.3f\n", t.name.c_str(), t.ms);
    std::printf("%-28s %10.3f\n", "frame", pipeline.gpu_frame_ms());
}

// "slowest: ssr 41.2, bloom.down1 9.8, tm 3.1 ms", for the per-frame progress line.
std::string slowest_passes(const Pipeline& pipeline, size_t count) {
    std::vector<graph::PassTiming> t = pipeline.timings();
    std::sort(t.begin(), t.end(), [](const auto& x, const auto& y) { return x.ms > y.ms; });
    std::string s;
    char ms[32];
    for (size_t i = 0; i < std::min(count, t.size()); ++i) {
        std::snprintf(ms, sizeof ms, " %.1f", t[i].ms);
        s += (s.empty() ? "slowest: " : ", ") + t[i].name + ms;
    }
    return s.empty() ? s : s + " ms";
}

std::map<std::string, Image> read_outputs(const Pipeline& pipeline) {
    std::map<std::string, Image> images;
    for (const auto& [name, id] : pipeline.outputs())
        images[name] = pipeline.output(name);
    return images;
}

vk::ContextOptions context_options(const Args& a) {
    vk::ContextOptions co = vk::ContextOptions::from_environment();
    if (a.has("--device")) co.device = a.get("--device");
    if (a.has("--validation")) co.validation = true;
    return co;
}

int validation_status(const vk::Context& ctx) {
    if (ctx.validation_enabled() && ctx.validation_error_count() > 0) {
        std::cerr << "error: " << ctx.validation_error_count() << " validation messages\n";
        return 4;
    }
    return 0;
}

// --keep-going's summary: the frames that failed (the first kListedFailures of them, so a
// range of a million missing frames is a short message), and exit 3.
constexpr size_t kListedFailures = 20;
int report_failures(const std::vector<std::pair<int64_t, std::string>>& failed, size_t total) {
    std::string list;
    for (size_t i = 0; i < std::min(failed.size(), kListedFailures); ++i)
        list += "\n  " + failed[i].second;
    if (failed.size() > kListedFailures)
        list += "\n  ... and " + std::to_string(failed.size() - kListedFailures) + " more";
    std::cerr << "afterglow: error: " << failed.size() << " of " << total
              << " frames failed:" << list << "\n";
    return 3;
}

// A rendered scene over --frames A-B (scene_sequence.h: frame f at (f - A) / fps), one
// set of outputs per frame; the graph is built once and every pose is per-frame data.
int run_scene_sequence(const Args& a, Progress& progress) {
    if (a.has("--test-frame")) fail_config("--frames needs an --input sequence or a scene");
    if (!a.has("--frames")) fail_config("--camera-path needs --frames A-B (the frames to render)");
    const FrameRange range = parse_frame_range(a.get("--frames"));
    const std::vector<int64_t> frames = range.frames();
    const Portion part = portion_of(a, frames);
    const double fps = parse_fps(a.get("--fps", "24"));
    const config::GraphConfig graph = load_graph(a);
    const std::vector<OutputFile> files = with_encodings(
        plan_outputs(a.all("--output"), output_names(graph), frames.size() > 1), graph);
    const float dt = float(double(range.step) / fps);
    const WarmUp warm = warm_up_frames(graph, dt);
    // The G-buffer's motion comes from the previous frame's poses: one warm-up frame at
    // least, so a chunk's or a resumed run's first frame moves as in the single run.
    const int64_t warm_frames = std::max<int64_t>(warm.frames, 1);
    // As for an --input sequence: --resume leaves out the frames whose outputs are complete
    // (each run of the rest after its warm-up frames); --keep-going lists a frame that fails
    // with bad input (an object pose the animation makes singular) and renders the rest.
    const bool keep_going = a.has("--keep-going");
    size_t skipped = 0;
    const std::vector<Step> steps =
        plan_steps(frames, part.range, warm_frames, files, a.has("--resume"), skipped);
    const size_t to_write =
        size_t(std::count_if(steps.begin(), steps.end(), [](const Step& s) { return s.write; }));
    std::string where = "frames " + a.get("--frames");
    if (!part.label.empty()) where += "; " + part.label;
    if (skipped) where += "; " + std::to_string(skipped) + " frames already complete";
    if (const size_t warm_ups = steps.size() - to_write)
        where += "; " + std::to_string(warm_ups) + " warm-up frames first (" +
                 (warm.frames ? "the temporal nodes need " + std::to_string(warm.frames)
                              : std::string("the motion of the frame before")) +
                 ")";
    if (steps.empty()) {
        std::cout << "nothing to render (" << where << ")\n";
        return 0;
    }
    progress.stage("loading the scene");
    Loaded l = load(a, true);
    const SceneMotion motion = scene_motion(a, std::move(l.animation), fps);
    progress.stage("building the graph and compiling shaders");
    vk::Context ctx(context_options(a));
    vk::ShaderCompiler shaders;
    Pipeline pipeline(ctx, shaders, l.config, l.scene, compile_options(a));
    progress.message("afterglow: " + l.input_description + ", " + where + " at " +
                     a.get("--fps", "24") + " fps; " + motion.description);
    const bool jitter = wants_jitter(l.config);
    std::vector<std::pair<int64_t, std::string>> failed;
    std::optional<int64_t> previous; // the last frame run, for dt across a resumed gap
    progress.start(to_write);
    for (const Step& step : steps) {
        const int64_t f = frames[step.index];
        const scene::FramePose pose = motion.at(double(f - range.first) / fps);
        FrameInputs in;
        in.dt_s = previous ? float(double(f - *previous) / fps) : dt;
        in.shot_frame = uint32_t(f); // wraps like the hash it seeds
        in.camera_pose = pose.camera;
        in.object_poses = pose.object_poses;
        // The jitter phase of the frame's place in the range, not of the frames this process
        // ran: a chunk's warm-up then jitters each frame as the single run does.
        if (jitter) in.jitter_px = nodes::jitter_for_frame(step.index);
        try {
            pipeline.run(in); // checks the poses before it records anything
        } catch (const Error& e) {
            if (e.kind() != ErrorKind::InputData) throw;
            const std::string why = "frame " + std::to_string(f) + ": " + e.what();
            if (!keep_going) fail_input(why);
            if (step.write) {
                failed.push_back({f, why});
                progress.frame_failed(f, why);
            }
            continue;
        }
        previous = f;
        if (!step.write) continue; // a warm-up frame
        const std::vector<std::string> written = write_outputs(files, f, read_outputs(pipeline));
        progress.frame_done(f, written, pipeline.gpu_frame_ms(), "");
    }
    progress.finish();
    std::printf("wrote %zu frames of %s (%ux%u) from %s, %s\n", to_write - failed.size(),
                files.front().path.c_str(), l.scene.width, l.scene.height,
                l.input_description.c_str(), where.c_str());
    for (const std::string& n : pipeline.notes())
        std::cout << "note: " << n << "\n";
    if (a.has("--timings")) print_timings(ctx, pipeline);
    if (!failed.empty()) return report_failures(failed, to_write);
    return validation_status(ctx);
}

// A scene, the demo scene or the test frame: one frame, rendered by the graph itself.
int run_single(const Args& a, Progress& progress) {
    if (a.has("--frames") || a.has("--camera-path")) return run_scene_sequence(a, progress);
    for (const char* f : {"--chunk", "--shard", "--resume", "--keep-going"})
        if (a.has(f))
            fail_config(std::string(f) + " needs a sequence: an --input pattern or directory, "
                                         "or --frames A-B with a scene");
    const config::GraphConfig graph = load_graph(a);
    const std::vector<OutputFile> files =
        with_encodings(plan_outputs(a.all("--output"), output_names(graph), false), graph);
    progress.stage("loading the input");
    // The test frame's pixels are made once the device has accepted the plan: at
    // --size 16384x16384 they alone are 4 GiB, for a plan the device refuses.
    const bool test_frame = a.has("--test-frame");
    Loaded l = load(a, !test_frame);
    progress.stage("building the graph and compiling shaders");
    vk::Context ctx(context_options(a));
    vk::ShaderCompiler shaders;
    const graph::CompileOptions opts = compile_options(a);
    Pipeline pipeline(ctx, shaders, l.config, l.scene, opts);
    if (test_frame) l.frame.color = make_test_frame(l.scene.width, l.scene.height);
    progress.stage("rendering");
    pipeline.run(l.frame);
    progress.stage("writing");
    const auto images = read_outputs(pipeline);
    const auto written = write_outputs(files, 0, images);
    progress.finish();
    const Image& first = images.begin()->second;
    for (const std::string& w : written)
        std::cout << "wrote " << w << " (" << first.width << "x" << first.height << ") from "
                  << l.input_description << "\n";
    for (const std::string& n : pipeline.notes())
        std::cout << "note: " << n << "\n";
    if (a.has("--timings")) print_timings(ctx, pipeline);
    return validation_status(ctx);
}

// "frame N: " before a message about a frame of a sequence; nothing for a single file.
std::string frame_label(const SequenceInput& seq, size_t index) {
    return seq.numbered ? "frame " + std::to_string(seq.frames[index]) + ": " : "";
}

// An output that names an input file would replace a frame before (or while) it is read.
// Checked on the chunk's first frame, by name and by identity (a link to the input): the
// same pattern for both names every frame alike.
void refuse_overwriting_input(const SequenceInput& seq, const std::vector<OutputFile>& files,
                              size_t index) {
    const fs::path in = fs::absolute(seq.paths[index]).lexically_normal();
    for (const OutputFile& f : files) {
        const fs::path out = fs::absolute(f.path_for(seq.frames[index])).lexically_normal();
        std::error_code ec;
        if (out == in || fs::equivalent(out, in, ec))
            fail_config("--output " + config::echo(f.path) + ": it is the input frame " +
                        config::echo(seq.paths[index]) +
                        ", which would be overwritten; write the outputs elsewhere");
    }
}

struct FrameRead {
    ExrInput input;
    std::string error; // set instead of input when the frame could not be read (InputData)
};

} // namespace

int cmd_run(const Args& a) {
    Progress progress(a.has("--quiet"), ::isatty(2) != 0);
    if (!a.has("--output")) fail_config("run: --output out.png|out.exr is required");
    if (!a.has("--input")) return run_single(a, progress);
    if (a.has("--scene")) fail_config("--scene and --input: give one of them");
    if (a.has("--camera-path"))
        fail_config("--camera-path moves a rendered scene's camera (--scene or the demo scene), "
                    "not an --input sequence's");

    const SequenceInput seq = resolve_sequence(a.get("--input"), a.get("--frames"));
    const config::GraphConfig graph = load_graph(a);
    const std::vector<OutputFile> files = with_encodings(
        plan_outputs(a.all("--output"), output_names(graph), seq.frames.size() > 1), graph);
    if (!seq.frames.empty()) refuse_overwriting_input(seq, files, 0);
    const double fps = parse_fps(a.get("--fps", "24"));
    const float dt = float(double(seq.step) / fps);
    const Portion part = portion_of(a, seq.frames);
    const auto chunk = part.range;
    const WarmUp warm = warm_up_frames(graph, dt);
    const bool keep_going = a.has("--keep-going");
    size_t skipped = 0;
    std::vector<Step> steps =
        plan_steps(seq.frames, chunk, warm.frames, files, a.has("--resume"), skipped);

    // Missing frames are found before any work; corrupt ones when they are read.
    std::vector<std::pair<int64_t, std::string>> failed;
    std::vector<bool> missing(seq.frames.size(), false);
    size_t missing_writes = 0;
    for (const Step& s : steps) {
        if (seq.found[s.index]) continue; // one that vanished since fails when it is read
        const std::string why = frame_label(seq, s.index) + seq.paths[s.index] + ": file not found";
        if (!keep_going) fail_input(why);
        missing[s.index] = true;
        if (s.write) {
            failed.push_back({seq.frames[s.index], why});
            ++missing_writes;
        }
    }
    steps.erase(
        std::remove_if(steps.begin(), steps.end(), [&](const Step& s) { return missing[s.index]; }),
        steps.end());
    const size_t to_write =
        size_t(std::count_if(steps.begin(), steps.end(), [](const Step& s) { return s.write; }));
    std::string where = seq.description;
    if (!part.label.empty()) where += "; " + part.label;
    if (skipped) where += "; " + std::to_string(skipped) + " frames already complete";
    const size_t warm_ups = steps.size() - to_write;
    if (warm_ups)
        where += "; " + std::to_string(warm_ups) +
                 " warm-up frames first (the temporal nodes need " + std::to_string(warm.frames) +
                 ")";
    if (steps.empty()) {
        std::cout << "nothing to render (" << where << ")\n";
        return failed.empty() ? 0 : report_failures(failed, missing_writes);
    }

    const ChannelOverrides channels = channel_overrides(a);
    progress.stage("reading frame " + std::to_string(seq.frames[steps.front().index]));
    // The first frame that reads sets the size the graph is built for.
    ExrInput first;
    for (;;) {
        try {
            first = read_exr_input(seq.paths[steps.front().index], channels);
            break;
        } catch (const Error& e) {
            if (e.kind() != ErrorKind::InputData) throw;
            const std::string why = frame_label(seq, steps.front().index) + e.what();
            if (!keep_going) fail_input(why);
            if (steps.front().write) failed.push_back({seq.frames[steps.front().index], why});
            steps.erase(steps.begin());
            if (steps.empty()) return report_failures(failed, to_write + missing_writes);
        }
    }
    const std::optional<scene::Camera> camera =
        camera_for(a, float(first.scene.width) / float(first.scene.height));
    orient_normals(first, camera);
    const std::string first_description = first.description;
    config::SceneInfo scene = first.scene;
    scene.camera = camera;
    const std::string first_path = seq.paths[steps.front().index];
    const int64_t first_frame = seq.frames[steps.front().index];

    // Reads a frame and checks it matches the first (size, channels). Input errors become
    // a FrameRead's error, naming the frame; others propagate.
    auto read = [&](size_t index) {
        FrameRead r;
        const std::string label = frame_label(seq, index);
        try {
            if (index == steps.front().index) {
                r.input = std::move(first);
            } else {
                r.input = read_exr_input(seq.paths[index], channels);
                orient_normals(r.input, camera);
            }
            const config::SceneInfo& s = r.input.scene;
            if (s.width != scene.width || s.height != scene.height)
                fail_input(seq.paths[index] + " is " + std::to_string(s.width) + "x" +
                           std::to_string(s.height) + ", the sequence's first frame (" +
                           std::to_string(first_frame) + ", " + first_path + ") is " +
                           std::to_string(scene.width) + "x" + std::to_string(scene.height));
            if (s.slots != scene.slots)
                fail_input(seq.paths[index] +
                           " has other scene inputs (colour, depth, normals) "
                           "than the sequence's first frame (" +
                           first_path + ")");
        } catch (const Error& e) {
            if (e.kind() != ErrorKind::InputData) throw;
            r.error = label + e.what();
        }
        return r;
    };

    progress.stage("building the graph and compiling shaders");
    vk::Context ctx(context_options(a));
    vk::ShaderCompiler shaders;
    const graph::CompileOptions opts = compile_options(a);
    Pipeline pipeline(ctx, shaders, graph, scene, opts);
    progress.message("afterglow: " + where);
    progress.start(to_write);

    std::future<FrameRead> next = std::async(std::launch::async, read, steps.front().index);
    std::future<std::vector<std::string>> writing;
    int64_t writing_frame = 0;
    double writing_gpu_ms = 0;
    std::string writing_detail;
    std::vector<double> gpu_ms;
    auto finish_write = [&] {
        if (!writing.valid()) return;
        const std::vector<std::string> written = writing.get();
        progress.frame_done(writing_frame, written, writing_gpu_ms, writing_detail);
    };
    std::optional<int64_t> previous; // the last frame run, for dt
    try {
        for (size_t i = 0; i < steps.size(); ++i) {
            const Step step = steps[i];
            const int64_t frame = seq.frames[step.index];
            FrameRead in = next.get();
            if (i + 1 < steps.size())
                next = std::async(std::launch::async, read, steps[i + 1].index);
            if (!in.error.empty()) {
                if (!keep_going) fail_input(in.error);
                if (step.write) {
                    failed.push_back({frame, in.error});
                    progress.frame_failed(frame, in.error);
                }
                continue;
            }
            in.input.frame.dt_s = previous ? float(double(frame - *previous) / fps) : dt;
            // The absolute frame (warm-up frames too): film grain is seeded by it, so a
            // shard's frames are one run's. Wraps modulo 2^32 like the hash it feeds.
            in.input.frame.shot_frame = uint32_t(frame);
            if (step.write && progress.done() == 0 && to_write == 1)
                progress.stage("rendering frame " + std::to_string(frame));
            pipeline.run(in.input.frame);
            previous = frame;
            if (!step.write) continue;
            std::map<std::string, Image> images = read_outputs(pipeline);
            finish_write();
            gpu_ms.push_back(pipeline.gpu_frame_ms());
            writing_frame = frame;
            writing_gpu_ms = pipeline.gpu_frame_ms();
            if (a.has("--timings")) writing_detail = slowest_passes(pipeline, 3);
            writing = std::async(std::launch::async, [&files, frame, images = std::move(images)] {
                return write_outputs(files, frame, images);
            });
        }
        finish_write();
    } catch (...) {
        // Frames already handed to the writer are finished (each file is atomic anyway).
        if (writing.valid()) writing.wait();
        if (next.valid()) next.wait();
        throw;
    }
    const double seconds = progress.elapsed_s();
    const size_t rendered = gpu_ms.size();
    std::sort(gpu_ms.begin(), gpu_ms.end());
    if (rendered == 1 && seq.frames.size() == 1) {
        for (const OutputFile& f : files)
            std::cout << "wrote " << f.path_for(seq.frames.front()) << " (" << scene.width << "x"
                      << scene.height << ") from " << first_description << "\n";
    } else {
        std::string paths;
        for (const OutputFile& f : files)
            paths += (paths.empty() ? "" : ", ") + f.path;
        std::printf("wrote %zu frames of %s (%ux%u) from %s in %.2f s: %.2f frames/s; GPU frame "
                    "time median %.2f ms\n",
                    rendered, paths.c_str(), scene.width, scene.height, where.c_str(), seconds,
                    seconds > 0 ? double(rendered) / seconds : 0.0,
                    rendered ? gpu_ms[rendered / 2] : 0.0);
    }
    for (const std::string& n : pipeline.notes())
        std::cout << "note: " << n << "\n";
    if (a.has("--timings")) print_timings(ctx, pipeline);
    if (!failed.empty()) return report_failures(failed, to_write + missing_writes);
    return validation_status(ctx);
}

} // namespace ag::cli
