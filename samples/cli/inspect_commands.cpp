// The commands that look at graphs without running them: plan, passes, schema, validate.
#include "engine/config/cli_values.h"
#include "engine/config/config.h"
#include "engine/config/generators.h"
#include "engine/base/error.h"
#include "engine/graph/verifier.h"
#include "engine/pipeline.h"
#include "engine/nodes/node.h"
#include "samples/cli/commands.h"
#include "samples/cli/frame_range.h"
#include "samples/cli/scene_input.h"
#include "samples/cli/warmup.h"

#include <iostream>
#include <sstream>

namespace ag::cli {

int cmd_plan(const Args& a) {
    Loaded l = load(a, false);
    const graph::CompileOptions opts = compile_options(a);
    std::vector<std::string> notes;
    graph::Plan plan = plan_for(l.config, l.scene, opts, &notes);
    const auto problems = graph::verify(plan);
    const std::string format = a.get("--format", "text");
    if (format == "text") {
        std::cout << "graph: " << l.config.path << "\ninput: " << l.input_description << "\n";
        for (const std::string& n : notes)
            std::cout << "note: " << n << "\n";
        const double fps = parse_fps(a.get("--fps", "24"));
        const WarmUp warm = warm_up_frames(l.config, 1.0 / fps);
        std::cout << "warm-up: " << warm.frames << " frames before a shard's first frame at " << fps
                  << " fps\n";
        for (const std::string& r : warm.reasons)
            std::cout << "  " << r << "\n";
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

namespace {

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

} // namespace

int cmd_passes(const Args& a) {
    const std::string format = a.get("--format", "text");
    if (format == "markdown") {
        std::cout << config::passes_markdown();
        return 0;
    }
    if (format != "text") fail_config("--format " + format + ": expected text or markdown");
    for (const nodes::NodeType& t : nodes::builtin_nodes().types()) {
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
            std::cerr << "afterglow: error: " << config::printable_message(e.what()) << "\n";
            status = 2;
        }
    }
    return status;
}

} // namespace ag::cli
