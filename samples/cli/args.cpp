#include "samples/cli/args.h"

#include "engine/base/error.h"
#include "engine/config/config.h"
#include "samples/cli/commands.h"
#include "samples/cli/lut_commands.h"

#include <algorithm>

namespace ag::cli {

namespace {

const char* kCommonInput = R"(
  --graph G.json        the graph config (default: graph-configs/default.json)
  --input frame.exr     an EXR frame; with neither --input nor --scene, the built-in demo
                        scene (--size, default 960x540)
  --scene scene.glb     a glTF scene, drawn by the G-buffer pass
  --test-frame          a generated HDR test frame (--size)
  --size WxH            size of the demo scene, a glTF render or the test frame
  --camera cam.json     the camera of an EXR input (docs/scene-input.md), or one replacing
                        a scene's
  --channels R,G,B[,A]  the EXR channels to take as colour
  --set pass.param=v    override a parameter (repeatable)
  --no-aliasing         give every image its own memory
  --no-fusion           run every pointwise node as its own pass (no fused kernels)
  --lut-bake            bake fused pure colour chains into a 3D LUT where the device
                        measures it within 1 code of the exact chain)";

} // namespace

const std::vector<CommandSpec>& command_specs() {
    static const std::vector<CommandSpec> specs = {
        {"run",
         std::string(R"(usage:
  afterglow run   [--graph G.json] [--input frame.exr | --scene scene.glb | --test-frame]
                  --output out.png|out.exr
                  [--set pass.param=value ...] [--timings] [--size WxH] [--no-aliasing]
                  [--no-fusion] [--lut-bake] [--channels R,G,B[,A]] [--camera cam.json]
                  [--device NAME|INDEX]
                  [--validation]
  afterglow run   ... --input 'shot/beauty.####.exr' --frames 1001-1100[xSTEP]
                  --output 'out/final.####.png' [--fps 24] [--shard I/N | --chunk A-B]
                  [--resume] [--keep-going] [--quiet]
  afterglow run   ... --output final=a.png --output ao=b.exr   (one per graph output)
  afterglow run   [--scene shot.glb] --frames A-B[xS] [--fps 24] [--camera-path path.json]
                  --output 'out/final.####.png'   (a scene's animation, or the demo scene)

Runs the graph on a frame or a sequence and writes every output of the graph.
)") + kCommonInput +
             R"(
  --output PATH         the output file (.png or .exr); with several graph outputs, one
                        --output name=PATH per output, or a single .exr holding every
                        output as a layer (layer.R, layer.G, ...). In a sequence, PATH
                        holds a frame token: #### (zero-padded to the number of #) or %04d
  --frames A-B[xS]      the frames of a sequence (default: every frame the input pattern
                        matches); a directory --input takes its sorted .exr files
  --fps N               frames per second of the sequence (default 24): the temporal
                        nodes' time step is STEP/fps
                        With a scene (--scene, or the demo scene), --frames A-B renders its
                        animation: frame f is the scene at (f - A) / fps seconds
  --camera-path P.json  keyframed camera poses (times, position, rotation or look_at;
                        docs/scene-input.md) moving a scene's camera over --frames
  --shard I/N           render the I-th (0-based) of N contiguous chunks of the range,
                        after warm-up frames for temporal nodes; without it a Slurm job
                        array's SLURM_ARRAY_TASK_ID/COUNT/MIN pick the chunk
  --chunk A-B           render only frames A to B of the range (a Deadline or OpenCue
                        chunk) after warm-up frames from the range before A, so the chunk
                        equals those frames of one run; Slurm array variables are ignored
  --resume              skip frames whose outputs exist (outputs are written atomically)
  --keep-going          record frames that fail (unreadable, or a bad pose) and go on;
                        exit 3 at the end
  --quiet               no progress on stderr
  --timings             per-pass GPU times
  --device NAME|INDEX   the Vulkan device (also GPU-<uuid>, or slurm: the task's GPU,
                        docs/farm.md; default AFTERGLOW_DEVICE)
  --validation          Vulkan validation layers on; a message makes the exit code 4
)",
         {"--timings", "--no-aliasing", "--no-fusion", "--lut-bake", "--validation", "--help",
          "--test-frame", "--resume", "--keep-going", "--quiet"},
         {"--graph", "--input", "--output", "--size", "--device", "--channels", "--scene",
          "--camera", "--set", "--frames", "--fps", "--shard", "--camera-path", "--chunk"},
         {"--output", "--set"}},
        {"plan",
         std::string(R"(usage:
  afterglow plan  [--graph G.json] [--input frame.exr | --scene scene.glb | --test-frame]
                  [--format text|json|dot] [--size WxH] [--camera cam.json]
                  [--no-aliasing] [--no-fusion] [--lut-bake] [--set pass.param=value ...]
                  [--fps 24]

Prints the compiled plan for what that input provides: order, culled and bypassed passes,
barriers, allocations, the verifier's verdict, and the warm-up frames a shard of a
sequence runs first for the graph's temporal nodes.
)") + kCommonInput +
             R"(
  --format F            text (default), json or dot
  --fps N               the sequence's frame rate, for the warm-up count (default 24)
)",
         {"--no-aliasing", "--no-fusion", "--lut-bake", "--help", "--test-frame"},
         {"--graph", "--input", "--format", "--size", "--channels", "--scene", "--camera", "--set",
          "--fps"},
         {"--set"}},
        {"passes",
         R"(usage:
  afterglow passes [--format text|markdown]

Lists every node type with its slots and parameters (markdown: docs/passes.md).
)",
         {"--help"},
         {"--format"},
         {}},
        {"schema",
         R"(usage:
  afterglow schema

Prints the JSON Schema of graph configs, generated from the node registry.
)",
         {"--help"},
         {},
         {}},
        {"validate",
         R"(usage:
  afterglow validate G.json [G2.json ...] [--set pass.param=value ...]

Checks configs without a device: loads, applies --set, builds and compiles each for a
scene with every input, and runs the hazard verifier. Exit 2 if any config is bad.
)",
         {"--help"},
         {"--set"},
         {"--set"}},
        {"compare",
         kCompareUsage,
         {"--help"},
         {"--threshold", "--heatmap", "--heatmap-metric", "--ppd"},
         {"--threshold"}},
        {"lut", std::string("usage:\n") + kLutUsage, {"--help"}, {}, {}},
    };
    return specs;
}

const CommandSpec* find_command(const std::string& name) {
    for (const CommandSpec& s : command_specs())
        if (s.name == name) return &s;
    return nullptr;
}

std::string global_usage() {
    std::string u = "usage:\n";
    for (const CommandSpec& s : command_specs()) {
        // The usage lines: everything between "usage:\n" and the first blank line.
        const size_t begin = s.usage.find('\n') + 1;
        const size_t end = s.usage.find("\n\n");
        u += s.usage.substr(begin, end == std::string::npos ? std::string::npos : end - begin + 1);
    }
    return u + R"(
With no --graph: graph-configs/default.json. With neither --input nor --scene: the
built-in demo scene (--size, default 960x540); --test-frame: a generated HDR test frame.
--camera: the camera of an EXR input (docs/scene-input.md), or one replacing a scene's.
`afterglow COMMAND --help` describes a command's options.
Exit codes: 0 done, 2 bad config or arguments, 3 bad input data, 4 no device or a
Vulkan/runtime failure.
)";
}

Args parse_args(int argc, char** argv) {
    Args a;
    if (argc < 2) fail_config("no command given\n" + global_usage());
    a.command = argv[1];
    const CommandSpec* spec = find_command(a.command);
    if (!spec) {
        std::vector<std::string> names;
        for (const CommandSpec& s : command_specs())
            names.push_back(s.name);
        fail_config("unknown command '" + a.command + "'" + config::nearest(a.command, names) +
                    "\n" + global_usage());
    }
    auto listed = [](const std::vector<std::string>& v, const std::string& s) {
        return std::find(v.begin(), v.end(), s) != v.end();
    };
    for (int i = 2; i < argc; ++i) {
        const std::string s = argv[i];
        if (listed(spec->flags, s)) {
            a.values[s] = "1";
        } else if (listed(spec->options, s)) {
            if (i + 1 >= argc) fail_config(s + " needs a value");
            const std::string v = argv[++i];
            if (s == "--set")
                a.sets.push_back(v);
            else if (listed(spec->repeated, s))
                a.repeated[s].push_back(v);
            else if (a.values.count(s))
                fail_config(s + " given twice (" + a.values[s] + ", " + v + ")");
            else
                a.values[s] = v;
        } else if (s.rfind("--", 0) == 0) {
            std::vector<std::string> all = spec->flags;
            all.insert(all.end(), spec->options.begin(), spec->options.end());
            fail_config("unknown option " + s + config::nearest(s, all) + " (afterglow " +
                        a.command + " --help lists the options)");
        } else {
            a.positional.push_back(s);
        }
    }
    return a;
}

} // namespace ag::cli
