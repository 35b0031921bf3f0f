// film_grain: seeded per-frame grain with a luminance response; mean-preserving. The frame
// is the shot's (FrameInputs::shot_frame, read from the frame constants each frame) plus
// the `frame` parameter, so a sequence's grain moves and every shard agrees with one run.
#include "engine/nodes/node.h"

#include <cstdint>

namespace ag::nodes {

namespace {
struct GrainPush {
    float intensity, grain_size_px, response;
    uint32_t frame, seed_hash;
};

// The shader's hash (shaders/include/pw_film_grain.glsl): the seed's hash is the same in
// every pixel and frame, so it is made once here instead of in every invocation.
uint32_t pcg_hash(uint32_t v) {
    const uint32_t state = v * 747796405u + 2891336453u;
    const uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}
} // namespace

NodeType film_grain_node() {
    NodeType t;
    t.name = "film_grain";
    t.doc = "Film grain: zero-mean multiplicative noise from an integer hash of (seed, frame, "
            "pixel), identical on every run and device; less grain in highlights. The frame is "
            "the shot's frame number (a sequence's absolute frame, 0 for a single image) plus "
            "the frame parameter: a new pattern every frame.";
    t.inputs = {{"color", "linear colour, normally display-referred (after tonemap)"}};
    t.outputs = {{"color", "colour with grain; its local mean is the input's"}};
    t.params = {
        number(
            "intensity", 0.06, {0, 0.28}, "",
            "standard deviation of the grain relative to the colour, before the response; at most "
            "0.28 so that c (1 + intensity n) stays positive for the bounded noise |n| <= 2 "
            "sqrt(3) "
            "(no clipping, so the mean is exact)"),
        number("grain_size_px", 1.5, {1, 64}, "px", "spacing of the grain lattice"),
        number("response", 0.8, {0, 1}, "",
               "luminance response: grain scales by 1 - response sqrt(min(L, 1)); 0 = the same "
               "everywhere"),
        integer("frame", 0, {0, 2147483647.0}, "",
                "offset added to the shot's frame number (the frame the noise is seeded by); a "
                "single image is frame 0 of its shot"),
        integer("seed", 0, {0, 2147483647.0}, "", "seed of the hash"),
    };
    t.build = [](BuildContext& ctx) {
        const Params& p = ctx.params;
        const GrainPush push{float(p.number("intensity")), float(p.number("grain_size_px")),
                             float(p.number("response")), uint32_t(p.integer("frame")),
                             pcg_hash(uint32_t(p.integer("seed")))};
        // ctx.pointwise's pass plus the frame constants as the body's third use (its
        // AG_PW_B2 read, which the fusion contract allows), so the grain still fuses.
        const graph::ResourceId src = ctx.input("color");
        const graph::ResourceId out = ctx.image_like("color", src, graph::Format::RGBA16F);
        ctx.compute("",
                    {.shader = "film_grain.comp",
                     .uses = {{graph::kPointwiseIn, src, graph::Usage::StorageRead},
                              {graph::kPointwiseOut, out, graph::Usage::StorageWrite},
                              {"frame_constants", ctx.frame_constants(), graph::Usage::Uniform}},
                     .push = graph::push_bytes(push),
                     .cover = out,
                     .pointwise = "film_grain"});
        ctx.outputs["color"] = out;
    };
    return t;
}

} // namespace ag::nodes
