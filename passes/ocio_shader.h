#pragma once
// OCIO's GPU shader description as the ocio node's kernel (passes/ocio_shader.cpp). Part
// of the afterglow_ocio library, the one place that includes OpenColorIO's headers.
#include "passes/ocio_backend.h"

#include <OpenColorIO/OpenColorIO.h>

namespace ag::nodes {

struct OcioShaderResult {
    OcioShader shader;   // glsl empty when the shader path does not apply
    std::string why_not; // then: why
};

OcioShaderResult ocio_shader(const OCIO_NAMESPACE::ConstGPUProcessorRcPtr& gpu);

} // namespace ag::nodes
