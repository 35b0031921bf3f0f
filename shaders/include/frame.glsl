// The per-frame constants (frame_members.glsl; C++: ag::nodes::FrameConstants), for passes
// that read per-frame values. Define AG_FRAME_BINDING to the binding of the pass's
// BufferRead of ctx.frame_constants().
#ifndef AG_FRAME_GLSL
#define AG_FRAME_GLSL
#include "frame_members.glsl"
layout(std430, binding = AG_FRAME_BINDING) readonly buffer FrameConstants {
    AG_FRAME_MEMBERS
} ag_frame;
#endif
