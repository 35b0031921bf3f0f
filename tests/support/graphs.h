#pragma once
// Small render graphs built in code, shared by the compiler, verifier and executor tests.
#include "engine/graph/graph.h"

#include <random>
#include <string>

namespace ag::test {

struct GraphBuilder {
    graph::Graph g;
    graph::ImageDesc desc(uint32_t w = 16, uint32_t h = 16,
                          graph::Format f = graph::Format::RGBA16F) {
        graph::ImageDesc d;
        d.format = f;
        d.size = graph::SizeSpec::absolute(w, h);
        return d;
    }
    graph::ResourceId input(const std::string& name = "in") {
        return g.import_image(name, desc(16, 16, graph::Format::RGBA32F));
    }
    graph::ResourceId image(const std::string& name) { return g.create_image(name, desc()); }
    // A pass with the given uses; `shader` defaults to the copy shader so executor tests can run
    // it.
    graph::PassId pass(const std::string& name, std::vector<graph::Use> uses,
                       bool never_cull = false, const std::string& shader = "sanitize.comp") {
        graph::Pass p;
        p.name = name;
        graph::ComputeWork& work = p.work.emplace<graph::ComputeWork>();
        work.shader = shader;
        p.uses = std::move(uses);
        // The copy shader binds by name: a two-use pass on it is its src and dst.
        if (shader == "sanitize.comp" && p.uses.size() == 2 && p.uses[0].binding.empty() &&
            p.uses[1].binding.empty()) {
            p.uses[0].binding = "src";
            p.uses[1].binding = "dst";
        }
        p.never_cull = never_cull;
        for (auto& u : p.uses)
            if (graph::usage_writes(u.usage) && graph::usage_is_image(u.usage))
                work.dispatch.cover = u.resource;
        return g.add_pass(p);
    }
};

inline graph::Use R(graph::ResourceId r) {
    return {r, graph::Usage::StorageRead};
}
inline graph::Use S(graph::ResourceId r) {
    return {r, graph::Usage::Sampled};
}
inline graph::Use W(graph::ResourceId r) {
    return {r, graph::Usage::StorageWrite};
}
inline graph::Use RW(graph::ResourceId r) {
    return {r, graph::Usage::ReadWrite};
}

// A random DAG: each pass reads one or two earlier images (storage or sampled) and writes
// a new one; a few are outputs. All images share one description, so aliasing has room.
inline graph::Graph random_graph(unsigned seed, int passes = 12) {
    std::mt19937 rng(seed);
    GraphBuilder b;
    std::vector<graph::ResourceId> images = {b.input()};
    for (int i = 0; i < passes; ++i) {
        const graph::ResourceId out = b.image("t" + std::to_string(i));
        std::vector<graph::Use> uses;
        const graph::ResourceId a = images[rng() % images.size()];
        uses.push_back(rng() % 2 ? R(a) : S(a));
        const graph::ResourceId c = images[rng() % images.size()];
        if (c != a && rng() % 2) uses.push_back(rng() % 2 ? R(c) : S(c));
        uses.push_back(W(out));
        b.pass("p" + std::to_string(i), uses);
        images.push_back(out);
    }
    b.g.mark_output(images.back());
    if (passes > 4) b.g.mark_output(images[images.size() / 2]);
    return b.g;
}

} // namespace ag::test
