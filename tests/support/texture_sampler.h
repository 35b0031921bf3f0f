#pragma once
// The ray tracer's texture sampling: the G-buffer's rule (shaders/include/material_textures.glsl,
// the Vulkan spec's "Texel Filtering" and "Level-of-Detail Operation") written again in
// fp64 from scene::Texture and scene::Sampler, with its own mip chain (each level half the
// last, floor, at least 1; each texel the mean of the 2x2 above it, the last row or column of
// an odd level repeated), so the two meet only in the spec.
//   lambda = log2(max(|duv/dx * size|, |duv/dy * size|)) from the uv footprint of one
//   pixel step in x and in y (the G-buffer's dFdx/dFdy; zero footprint: level 0);
//   lambda <= 0: the magnification filter on level 0, else the minification filter on
//   level 0 (no mipmaps), level ceil(lambda + 0.5) - 1 (MIPMAP_NEAREST) or a blend of
//   floor(lambda) and floor + 1 (MIPMAP_LINEAR), clamped to the last level; linear takes
//   the four texels around uv * size - 0.5, nearest the one at floor(uv * size); indices
//   wrap per axis (repeat, clamp to edge, mirrored repeat).
// The G-buffer holds texels in fp16 (relative error <= 2^-11), this in fp64 from the fp32
// texture: thresholds allow for that.
#include "engine/scene/scene.h"

#include <array>
#include <vector>

namespace ag::rt {

class TextureSampler {
  public:
    explicit TextureSampler(const scene::Texture& texture);
    // RGBA at uv, with the footprint (dx, dy: the uv change of one pixel step).
    std::array<double, 4> sample(const double uv[2], const double dx[2], const double dy[2]) const;

  private:
    std::array<double, 4> level(size_t l, const double uv[2], bool linear) const;
    std::array<double, 4> texel(size_t l, long x, long y) const;
    scene::Sampler sampler_;
    std::vector<std::vector<double>> levels_;
    std::vector<std::array<long, 2>> sizes_;
};

} // namespace ag::rt
