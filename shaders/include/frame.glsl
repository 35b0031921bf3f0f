// The per-frame constants (frame_members.glsl; C++: ag::nodes::FrameConstants), for passes
// that read per-frame values. Define AG_FRAME_BINDING to the binding of the pass's
// BufferRead of ctx.frame_constants(), and AG_FRAME_UNIFORM too where that use is Uniform.
#ifndef AG_FRAME_GLSL
#define AG_FRAME_GLSL
#include "frame_members.glsl"
#ifdef AG_FRAME_UNIFORM
// A uniform block, for a pass whose use is graph::Usage::Uniform: on lavapipe a storage
// buffer's loads are made per lane, about a tenth of a copy per scalar read in a
// full-resolution kernel (shaders/include/ssr_temporal.glsl).
layout(std140, binding = AG_FRAME_BINDING) uniform FrameConstants {
    AG_FRAME_MEMBERS
} ag_frame;
#else
layout(std430, binding = AG_FRAME_BINDING) readonly buffer FrameConstants {
    AG_FRAME_MEMBERS
} ag_frame;
#endif
#endif
