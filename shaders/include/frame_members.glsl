// The per-frame constants' members, the one definition: shaders declare their block with
// AG_FRAME_MEMBERS (frame.glsl: a storage buffer; a fused body: a uniform block), and
// cmake/frame_constants.cmake generates the C++ struct (ag::nodes::FrameConstants) from
// these lines at build time, with its std430 offsets checked. One member a line,
// `type name; /* doc */ \`; types: float, uint, int, vec2, vec4, mat4 (column-major).
// Their std140 and std430 offsets are the same (no scalar arrays), so both blocks read the
// one buffer. New members go at the end: offsets of the old ones stay.
#ifndef AG_FRAME_MEMBERS_GLSL
#define AG_FRAME_MEMBERS_GLSL
#define AG_FRAME_MEMBERS \
    float dt_s; /* seconds since the previous frame */ \
    uint frame_index; /* frames run before this one by this pipeline */ \
    uint history_valid; /* 0 on the first frame: history holds zeros, not a previous frame */ \
    uint shot_frame; /* the frame's absolute number in the shot (per-frame noise) */ \
    mat4 view_from_world; /* this frame's camera pose, view from world (the G-buffer's) */ \
    mat4 prev_view_from_world; /* the previous frame's (this frame's on the first) */ \
    mat4 clip_from_view; /* the projection, unjittered (Vulkan clip: y down, z in [0, 1]) */ \
    vec2 jitter_px; /* this frame's sub-pixel offset of the projection, pixels */ \
    float time_s; /* seconds since the pipeline's first frame (the sum of dt_s) */
#endif
