#pragma once
// The body of the config fuzz target (tests/fuzz/fuzz_config.cpp), shared with the gtest
// that replays tests/data/fuzz-regressions/ and the seed corpus on every build.
//
// For any bytes: parse them as a graph config; when that succeeds, the config must round
// trip (to_json → parse → to_json is a fixed point), and building and compiling the graph
// for a few small scenes must either succeed with a plan the hazard verifier accepts or
// fail with a config/input error. Anything else (another exception, a verifier problem, a
// sanitizer report) is a bug.
#include "engine/config/builder.h"
#include "engine/config/config.h"
#include "engine/base/error.h"
#include "engine/graph/compiler.h"
#include "engine/graph/verifier.h"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace ag::fuzz {

struct FuzzFailure : std::logic_error {
    using std::logic_error::logic_error;
};

inline void check_config_bytes(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    config::GraphConfig g;
    try {
        g = config::parse(text, "fuzz.json");
    } catch (const Error& e) {
        if (e.kind() != ErrorKind::Config)
            throw FuzzFailure(std::string("parse failed with a non-config error: ") + e.what());
        return;
    }

    const nlohmann::ordered_json dumped = config::to_json(g);
    config::GraphConfig again;
    try {
        again = config::parse(dumped.dump(), "fuzz.json");
    } catch (const Error& e) {
        throw FuzzFailure(std::string("to_json output does not parse again: ") + e.what());
    }
    if (config::to_json(again) != dumped) throw FuzzFailure("to_json → parse is not a fixed point");

    // Scene sizes include the degenerate ones (1x1, odd) so size arithmetic gets exercised;
    // one scene has every input, one only colour (optional passes get bypassed).
    const uint32_t sizes[3][2] = {{32, 16}, {1, 1}, {3, 7}};
    const uint32_t* wh = sizes[size % 3];
    for (int full = 0; full < 2; ++full) {
        config::SceneInfo scene;
        scene.width = wh[0];
        scene.height = wh[1];
        if (full) scene.slots = {config::scene_slots().begin(), config::scene_slots().end()};
        try {
            config::BuiltGraph built = config::build_graph(g, scene);
            const graph::Plan plan = graph::compile(built.graph);
            const auto problems = graph::verify(plan);
            if (!problems.empty())
                throw FuzzFailure("the verifier rejects the compiled plan: " + problems.front());
        } catch (const Error& e) {
            if (e.kind() == ErrorKind::Runtime)
                throw FuzzFailure(std::string("build/compile failed with a runtime error: ") +
                                  e.what());
        }
    }
}

} // namespace ag::fuzz
