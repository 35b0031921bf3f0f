#pragma once
// The OpenColorIO side of the ocio node (passes/ocio.cpp): from a config file and the
// node's choice of transform to what its GPU pass needs, with no OpenColorIO type in sight,
// so the node's table and passes build without the library. Implemented twice:
// passes/ocio_backend.cpp (with OpenColorIO, the afterglow_ocio library) and
// passes/ocio_absent.cpp (without it: one clear error), one of which is linked.
#include <cstdint>
#include <string>
#include <vector>

namespace ag::nodes {

// What the node asks for; names as the user wrote them (the pass id prefixes messages).
struct OcioRequest {
    std::string pass;        // the node's id
    std::string config_path; // resolved against the graph config; empty: $OCIO
    std::string src, dst;    // a colour-space conversion (dst empty: a display/view)
    std::string display, view, looks;
    bool baked = false; // the baked 3D LUT even where OCIO's shader applies
    int lattice = 33;   // entries per axis of the baked LUT
    double shaper_min_ev = -10, shaper_max_ev = 10; // its log2 shaper around 0.18
};

// The generated shader path: OCIO's GLSL for `vec4 ag_ocio(vec4)`, its texture look-ups
// rewritten to read `luts` (shaders/include/ocio_textures.glsl), every texture's texels
// packed one after another as fp32.
struct OcioShader {
    std::string glsl;        // empty: not applicable here (see OcioProgram::why_baked)
    std::vector<float> luts; // empty: the transform needs no texture
};

// The baked path: the CPU processor evaluated on a lattice of lattice^3 points spaced by
// the log2 shaper of shaders/include/ocio_baked.glsl (red fastest, RGB fp32).
struct OcioBaked {
    int lattice = 0;
    std::vector<float> rgb;
};

struct OcioProgram {
    std::string config_file; // the file the config came from (for messages and plans)
    OcioShader shader;
    OcioBaked baked;       // filled when shader.glsl is empty
    std::string why_baked; // why the shader path did not apply ("" when it did or was not asked)
};

// Throws ag::Error: kind 2 (config) for a name the config lacks (colour space, display,
// view, look) or contradictory parameters, kind 3 (input data) for a config or LUT file
// that cannot be read or parsed, each naming the pass, the file and the place.
OcioProgram ocio_program(const OcioRequest& request);

// The OpenColorIO library this build links ("" when built without it).
std::string ocio_version();

} // namespace ag::nodes
