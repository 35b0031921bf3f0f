// The kernel around OpenColorIO's generated function (passes/ocio_shader.cpp puts that
// text, `vec4 ag_ocio(vec4)`, before this): load, the transform, store. Both ends are
// sanitised (NaN -> 0, +-Inf -> +-65504) as the graph promises every node: the input
// because a node in front may not have been, the output because a log or a power of a
// value outside a transform's domain can give NaN, and no node after this one may see it.
// Negative values pass: scene-linear spaces hold them, and OCIO handles them.
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_ocio_src) uniform readonly image2D ocio_src;
layout(binding = 1, AG_FMT_ocio_dst) uniform writeonly image2D ocio_dst;

vec4 ag_ocio_sanitize(vec4 c) { return vec4(ag_sanitize(c.rgb), ag_sanitize(c.a)); }

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(ocio_dst);
    if (ag_outside(p, size)) return;
    vec4 c = ag_ocio_sanitize(imageLoad(ocio_src, p));
    imageStore(ocio_dst, p, ag_ocio_sanitize(ag_ocio(c)));
}
