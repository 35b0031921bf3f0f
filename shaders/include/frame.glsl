// The per-frame constants (passes/node.h FrameConstants), for temporal passes. Define
// AG_FRAME_BINDING to the binding of the pass's BufferRead of ctx.frame_constants().
#ifndef AG_FRAME_GLSL
#define AG_FRAME_GLSL
layout(std430, binding = AG_FRAME_BINDING) readonly buffer FrameConstants {
    float dt_s;         // seconds since the previous frame
    uint frame_index;   // frames run before this one
    uint history_valid; // 0 on the first frame: history holds zeros, not a previous frame
    uint shot_frame;    // the frame's absolute number in the shot (per-frame noise)
    mat4 view_from_world; // the frame's camera pose (the G-buffer's view matrix)
} ag_frame;
#endif
