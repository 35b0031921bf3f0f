// The built-in node types: each effect's pass file provides one NodeType; this list is
// where they are registered by name, in documentation order. (An explicit list, not static
// registrars: a static library drops object files nothing refers to.)
#include "engine/nodes/registry.h"

namespace ag::nodes {

NodeType gbuffer_node();
NodeType ssr_node();
NodeType fog_node();
NodeType light_shafts_node();
NodeType exposure_node();
NodeType bloom_node();
NodeType glow_node();
NodeType lens_flare_node();
NodeType tonemap_node();
NodeType color_grade_node();
NodeType ocio_node();
NodeType gamma_node();
NodeType vignette_node();
NodeType chromatic_aberration_node();
NodeType film_grain_node();
NodeType trail_node();
NodeType fxaa_node();
NodeType sharpen_node();
NodeType depth_of_field_node();
NodeType ssao_node();
NodeType taa_node();
NodeType motion_blur_node();

const Registry& builtin_nodes() {
    // One per line, in documentation order (the lecture's pipeline order).
    // clang-format off
    static const Registry registry({
        gbuffer_node(),
        ssao_node(),
        ssr_node(),
        fog_node(),
        light_shafts_node(),
        taa_node(),
        exposure_node(),
        depth_of_field_node(),
        motion_blur_node(),
        bloom_node(),
        glow_node(),
        lens_flare_node(),
        tonemap_node(),
        vignette_node(),
        chromatic_aberration_node(),
        film_grain_node(),
        trail_node(),
        color_grade_node(),
        ocio_node(),
        gamma_node(),
        fxaa_node(),
        sharpen_node(),
    });
    // clang-format on
    return registry;
}

} // namespace ag::nodes
