// afterglow: the command-line front end. See DESIGN.md "The CLI" for the contract:
// exit 0 done, 2 bad config or arguments, 3 bad input data, 4 no device or runtime failure.
#include "engine/config/cli_values.h"
#include "engine/config/config.h"
#include "engine/error.h"
#include "engine/graph/verifier.h"
#include "engine/io/exr.h"
#include "engine/io/png.h"
#include "engine/pipeline.h"
#include "engine/scene/camera_file.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/demo_scene.h"
#include "engine/scene/gltf.h"
#include "engine/scene/test_frame.h"
#include "passes/node.h"
#include "samples/cli/lut_commands.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

namespace fs = std::filesystem;
using namespace ag;

namespace {

const char* kUsage = R"(usage:
  afterglow run   [--graph G.json] [--input frame.exr | --scene scene.glb | --test-frame]
                  --output out.png|out.exr
                  [--set pass.param=value ...] [--timings] [--size WxH] [--no-aliasing]
                  [--channels R,G,B[,A]] [--camera cam.json] [--device NAME|INDEX]
                  [--validation]
  afterglow plan  [--graph G.json] [--input frame.exr | --scene scene.glb | --test-frame]
                  [--format text|json|dot] [--size WxH] [--camera cam.json]
                  [--no-aliasing] [--set pass.param=value ...]
  afterglow passes [--format text|markdown]
  afterglow schema            the JSON Schema of graph configs, from the node registry
  afterglow validate G.json [G2.json ...] [--set pass.param=value ...]
  afterglow lut embed --input shot.png | --size WxH --output strip.png [--lut-size 16|32]
  afterglow lut extract --input graded.png --output grade.cube

With no --graph: graph-configs/default.json. With neither --input nor --scene: the
built-in demo scene (--size, default 960x540); --test-frame: a generated HDR test frame.
--camera: the camera of an EXR input (docs/scene-input.md), or one replacing a scene's.
Exit codes: 0 done, 2 bad config or arguments, 3 bad input data, 4 no device or a
Vulkan/runtime failure.
)";

struct Args {
    std::string command;
    std::map<std::string, std::string> values;
    std::vector<std::string> sets;
    std::vector<std::string> positional;
    bool has(const std::string& k) const { return values.count(k) > 0; }
    std::string get(const std::string& k, const std::string& d = "") const {
        auto it = values.find(k);
        return it == values.end() ? d : it->second;
    }
};

Args parse_args(int argc, char** argv) {
    Args a;
    if (argc < 2) fail_config(std::string("no command given\n") + kUsage);
    a.command = argv[1];
    const std::vector<std::string> flags = {"--timings", "--no-aliasing", "--validation", "--help",
                                            "--test-frame"};
    const std::vector<std::string> options = {"--graph",  "--input",  "--output",   "--format",
                                              "--size",   "--device", "--channels", "--scene",
                                              "--camera", "--set"};
    for (int i = 2; i < argc; ++i) {
        std::string s = argv[i];
        if (std::find(flags.begin(), flags.end(), s) != flags.end()) {
            a.values[s] = "1";
        } else if (std::find(options.begin(), options.end(), s) != options.end()) {
            if (i + 1 >= argc) fail_config(s + " needs a value");
            if (s == "--set")
                a.sets.push_back(argv[++i]);
            else
                a.values[s] = argv[++i];
        } else if (s.rfind("--", 0) == 0) {
            std::vector<std::string> all = flags;
            all.insert(all.end(), options.begin(), options.end());
            fail_config("unknown option " + s + config::nearest(s, all));
        } else {
            a.positional.push_back(s);
        }
    }
    return a;
}

std::string default_graph() {
    if (const char* d = std::getenv("AFTERGLOW_CONFIG_DIR"))
        return std::string(d) + "/default.json";
    return std::string(AG_SOURCE_CONFIG_DIR) + "/default.json";
}

void parse_size(const std::string& s, uint32_t& w, uint32_t& h) {
    config::parse_size_value(s, w, h);
}

struct Loaded {
    config::GraphConfig config;
    std::unique_ptr<scene::Scene> rendered; // a glTF or the demo scene, drawn by the G-buffer
    config::SceneInfo scene;
    FrameInputs frame;
    std::string input_description;
};

Loaded load(const Args& a, bool need_pixels) {
    Loaded l;
    if (a.has("--scene") && a.has("--input")) fail_config("--scene and --input: give one of them");
    l.config = config::load_file(a.get("--graph", default_graph()));
    for (const std::string& s : a.sets)
        config::apply_override(l.config, s);
    if (a.has("--input")) {
        const std::string path = a.get("--input");
        ExrFrame exr = read_exr(path);
        ChannelOverrides ov;
        if (a.has("--channels")) {
            std::stringstream ss(a.get("--channels"));
            for (std::string c; std::getline(ss, c, ',');)
                ov.color.push_back(c);
        }
        SceneFrame sf = map_exr_channels(exr, path, ov);
        l.scene.width = sf.color.width;
        l.scene.height = sf.color.height;
        l.input_description = path + " (" + sf.mapping + ")";
        if (a.has("--camera"))
            l.scene.camera = scene::load_camera_file(a.get("--camera"), float(sf.color.width) /
                                                                            float(sf.color.height));
        if (sf.normal && sf.normals_world_space) {
            // The screen-space nodes want view-space normals: turn them with the camera's
            // pose, or leave them out (they are reconstructed from depth where needed).
            if (l.scene.camera) {
                const scene::Mat4 view = scene::view_from_world(*l.scene.camera);
                for (size_t i = 0; i < sf.normal->pixel_count(); ++i) {
                    float* n = &sf.normal->data[i * sf.normal->channels];
                    const scene::Vec3 v = scene::transform_direction(view, {n[0], n[1], n[2]});
                    const float len = scene::length(v);
                    for (int c = 0; c < 3; ++c)
                        n[c] = len > 0 ? v[size_t(c)] / len : 0.0f;
                }
                l.input_description += "; world-space normals turned into view space";
            } else {
                sf.normal.reset();
                l.input_description += "; world-space normals ignored (no --camera to turn "
                                       "them into view space)";
            }
        }
        l.scene.slots = {"color"};
        if (sf.depth) l.scene.slots.insert("depth");
        if (sf.normal) l.scene.slots.insert("normal");
        l.frame.color = std::move(sf.color);
        l.frame.depth = std::move(sf.depth);
        l.frame.normal = std::move(sf.normal);
    } else if (a.has("--test-frame")) {
        uint32_t w = 960, h = 540;
        if (a.has("--size")) parse_size(a.get("--size"), w, h);
        l.scene.width = w;
        l.scene.height = h;
        l.input_description = "built-in test frame " + std::to_string(w) + "x" + std::to_string(h);
        if (need_pixels) l.frame.color = make_test_frame(w, h);
    } else {
        // A glTF scene, or the built-in demo scene: rendered by the G-buffer pass.
        const std::string path = a.get("--scene");
        l.rendered = std::make_unique<scene::Scene>(path.empty() ? scene::demo_scene()
                                                                 : scene::load_gltf(path));
        for (const std::string& w : l.rendered->warnings) // the loader's notes reach the user
            std::cerr << "afterglow: warning: " << config::echo(path) << ": "
                      << config::echo(w, 400) << "\n";
        uint32_t w = 960, h = 540;
        if (a.has("--size")) parse_size(a.get("--size"), w, h);
        l.scene.width = w;
        l.scene.height = h;
        l.scene.scene = l.rendered.get();
        l.scene.camera = l.rendered->camera;
        if (a.has("--camera"))
            l.scene.camera = scene::load_camera_file(a.get("--camera"), float(w) / float(h));
        l.input_description = (path.empty() ? std::string("built-in demo scene") : path) + " " +
                              std::to_string(w) + "x" + std::to_string(h);
        (void)need_pixels;
    }
    return l;
}

int cmd_run(const Args& a) {
    if (!a.has("--output")) fail_config("run: --output out.png|out.exr is required");
    const std::string output = a.get("--output");
    const std::string ext = config::lower_extension(output);
    if (ext != ".png" && ext != ".exr")
        fail_config("--output " + output + ": expected a .png or .exr file");
    Loaded l = load(a, true);
    vk::ContextOptions co = vk::ContextOptions::from_environment();
    if (a.has("--device")) co.device = a.get("--device");
    if (a.has("--validation")) co.validation = true;
    vk::Context ctx(co);
    vk::ShaderCompiler shaders;
    graph::CompileOptions opts;
    opts.aliasing = !a.has("--no-aliasing");
    Pipeline pipeline(ctx, shaders, l.config, l.scene, opts);
    pipeline.run(l.frame);
    Image img = pipeline.output(pipeline.outputs().front().first);
    if (ext == ".png")
        write_png(output, img);
    else
        write_exr(output, img, true);
    std::cout << "wrote " << output << " (" << img.width << "x" << img.height << ") from "
              << l.input_description << "\n";
    for (const std::string& n : pipeline.notes())
        std::cout << "note: " << n << "\n";
    if (a.has("--timings")) {
        std::cout << "device: " << ctx.device_description() << "\n";
        std::printf("%-28s %10s\n", "pass", "GPU ms");
        for (const graph::PassTiming& t : pipeline.timings())
            std::printf("%-28s %10.3f\n", t.name.c_str(), t.ms);
        std::printf("%-28s %10.3f\n", "frame", pipeline.gpu_frame_ms());
    }
    if (ctx.validation_enabled() && ctx.validation_error_count() > 0) {
        std::cerr << "error: " << ctx.validation_error_count() << " validation messages\n";
        return 4;
    }
    return 0;
}

int cmd_plan(const Args& a) {
    Loaded l = load(a, false);
    graph::CompileOptions opts;
    opts.aliasing = !a.has("--no-aliasing");
    std::vector<std::string> notes;
    graph::Plan plan = plan_for(l.config, l.scene, opts, &notes);
    const auto problems = graph::verify(plan);
    const std::string format = a.get("--format", "text");
    if (format == "text") {
        std::cout << "graph: " << l.config.path << "\ninput: " << l.input_description << "\n";
        for (const std::string& n : notes)
            std::cout << "note: " << n << "\n";
        std::cout << graph::dump_text(plan);
        std::cout << "verifier: " << (problems.empty() ? "every hazard covered" : "PROBLEMS")
                  << "\n";
    } else if (format == "json") {
        std::cout << graph::dump_json(plan);
    } else if (format == "dot") {
        std::cout << graph::dump_dot(plan);
    } else {
        fail_config("--format " + format + ": expected text, json or dot");
    }
    for (const std::string& p : problems)
        std::cerr << "verifier: " << p << "\n";
    return problems.empty() ? 0 : 4;
}

std::string param_range(const nodes::ParamSpec& p) {
    std::ostringstream o;
    if (p.type == nodes::ParamType::Enum) {
        for (size_t i = 0; i < p.choices.size(); ++i)
            o << (i ? ", " : "") << p.choices[i];
    } else if (p.type == nodes::ParamType::Number || p.type == nodes::ParamType::Integer) {
        o.precision(10);
        o << p.min << " .. " << p.max;
    }
    return o.str();
}

int cmd_passes(const Args& a) {
    const std::string format = a.get("--format", "text");
    if (format == "markdown") {
        std::cout << config::passes_markdown();
        return 0;
    }
    if (format != "text") fail_config("--format " + format + ": expected text or markdown");
    for (const nodes::NodeType& t : nodes::node_types()) {
        std::cout << t.name << ": " << t.doc << "\n  inputs:";
        for (const nodes::SlotSpec& s : t.inputs)
            std::cout << " " << s.name << (s.required ? "" : "?");
        std::cout << "\n  outputs:";
        for (const nodes::SlotSpec& s : t.outputs)
            std::cout << " " << s.name;
        std::cout << "\n";
        for (const nodes::ParamSpec& p : t.params)
            std::cout << "  " << p.name << " (" << nodes::param_type_name(p.type) << ", default "
                      << (p.default_value.is_null() ? "none" : p.default_value.dump()) << ", "
                      << param_range(p) << (p.unit.empty() ? "" : ", " + p.unit) << "): " << p.doc
                      << "\n";
    }
    return 0;
}

int cmd_schema(const Args& a) {
    if (!a.positional.empty()) fail_config("schema: takes no arguments");
    std::cout << config::json_schema_text();
    return 0;
}

// Loads, applies --set, then builds and compiles the graph (no device) for a scene that
// has every input, so whatever only shows at build time (an output that is unavailable)
// is caught too.
int cmd_validate(const Args& a) {
    if (a.positional.empty()) fail_config("validate: expected a graph config path");
    int status = 0;
    for (const std::string& path : a.positional) {
        try {
            config::GraphConfig c = config::load_file(path);
            for (const std::string& s : a.sets)
                config::apply_override(c, s);
            config::SceneInfo scene;
            scene.width = 64;
            scene.height = 64;
            scene.slots = {config::scene_slots().begin(), config::scene_slots().end()};
            // Every input a scene can give, and a camera with a lens: validate checks the
            // config, not whether some particular input suits it (run and plan do).
            scene.camera = scene::Camera{};
            scene.camera->f_stop = 2.8f;
            scene.camera->focus_distance_m = 5.0f;
            std::vector<std::string> notes;
            const graph::Plan plan = plan_for(c, scene, {}, &notes);
            const auto problems = graph::verify(plan);
            for (const std::string& p : problems)
                std::cerr << "verifier: " << p << "\n";
            if (!problems.empty()) return 4;
            std::cout << path << ": ok (" << c.nodes.size()
                      << (c.nodes.size() == 1 ? " pass, " : " passes, ") << c.outputs.size()
                      << (c.outputs.size() == 1 ? " output" : " outputs") << ")\n";
            for (const std::string& n : notes)
                std::cout << "note: " << n << "\n";
        } catch (const Error& e) {
            if (e.kind() != ErrorKind::Config) throw;
            std::cerr << "afterglow: error: " << e.what() << "\n";
            status = 2;
        }
    }
    return status;
}

} // namespace

int main(int argc, char** argv) {
    try {
        if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "help")) {
            std::cout << kUsage;
            return 0;
        }
        if (argc >= 2 && std::string(argv[1]) == "lut") return cli::lut_command(argc, argv);
        Args a = parse_args(argc, argv);
        if (a.has("--help")) {
            std::cout << kUsage;
            return 0;
        }
        if (a.command == "run") return cmd_run(a);
        if (a.command == "plan") return cmd_plan(a);
        if (a.command == "passes") return cmd_passes(a);
        if (a.command == "validate") return cmd_validate(a);
        if (a.command == "schema") return cmd_schema(a);
        fail_config(
            "unknown command '" + a.command + "'" +
            config::nearest(a.command, {"run", "plan", "passes", "schema", "validate", "lut"}) +
            "\n" + kUsage);
    } catch (const Error& e) {
        std::cerr << "afterglow: error: " << config::printable_message(e.what()) << "\n";
        return e.exit_code();
    } catch (const std::exception& e) {
        std::cerr << "afterglow: internal error: " << config::printable_message(e.what()) << "\n";
        return 4;
    }
}
