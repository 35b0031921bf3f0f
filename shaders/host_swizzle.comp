#version 460
// A host output in B8G8R8A8 (a swapchain's): the colour's channels in B, G, R, A order, so a
// plain image copy puts them where the host's format expects them. The body is
// shaders/include/pw_host_swizzle.glsl (fusable: it folds into the graph's last chain).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define AG_PW_FN ag_host_swizzle
#define AG_PW_PARAMS AgHostSwizzleParams
#define AG_PW_ID(x) x
#include "pw_host_swizzle.glsl"
#include "pw_main.glsl"
