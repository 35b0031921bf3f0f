#pragma once
// The colour-LUT bake (issue 23): in a fused pointwise chain, a run of members that are pure
// colour functions (per pixel, parameter-constant in a frame, alpha passed through, no
// position, noise, history or other image) is evaluated every frame by a small generated
// kernel over the lattice of a 3D LUT, and the fused kernel does one trilinear look-up in
// place of calling them. The technique of Unity's LutBuilder (URP/HDRP post-processing:
// the grading and tone curve baked into a 3D LUT over a log encoding, each frame) and
// Unreal's CombineLUTs pass (PostProcessCombineLUTs.usf); the code here is our own.
//
// A pass opts in with one of the defines below (its node decides per parameter set): a
// body without one is never baked, so new nodes default to exact.
//
// The shaper: u = log2(1 + x / eps) / log2(1 + max / eps) per channel, eps = 2^-8,
// max = 65504 (the fp16 maximum): 0 maps to 0 exactly (a linear toe below eps, a log2 above,
// ~24 stops). Before it, NaN -> 0, negative -> 0 and anything above 65504 (Inf included)
// -> 65504, which is what every bakeable body does first (ag_sanitize then max(0) in tonemap
// and color_grade, the clamp in gamma), so the hard cases look up the lattice points the
// exact chain meets. shaders/include/lut_bake.glsl holds the GLSL twin.
#include "engine/graph/graph.h"

#include <cstdint>
#include <string>
#include <vector>

namespace ag::graph {

// Output display-linear in [0, 1]: measured after the sRGB encode.
inline constexpr const char* kBakeLinear = "AG_BAKE=1";
// Output display-encoded in [0, 1]: measured as it is.
inline constexpr const char* kBakeEncoded = "AG_BAKE=2";
// Output maybe HDR (color_grade): bakeable, but a run never ends on it, since its error
// has no display code to be measured in. (Exposure's fixed scale is not bakeable: it does
// not clear NaN first, min(NaN, 65504) giving 65504 on lavapipe, not the shaper's 0.)
inline constexpr const char* kBakeInner = "AG_BAKE=3";

enum class BakeKind { None, Linear, Encoded, Inner };
BakeKind bake_kind(const Pass& p);

inline constexpr double kLutShaperEps = 1.0 / 256;
inline constexpr double kLutShaperMax = 65504;
double lut_shaper(double x);         // the C++ twin of ag_lut_shaper (NaN/negative -> 0)
double lut_shaper_inverse(double u); // and of ag_lut_shaper_inverse

// Lattice points per axis (65³ RGBA16F: 2.2 MB; 0.375 stops a cell). By the sRGB curve's
// bend (its 1/2.4 power over a cell in log2), 33 would leave ~1.5 codes at white, 65 a
// quarter of that (estimated; the probe measures each chain).
inline constexpr uint32_t kLutSize = 65;
// A candidate bakes only where its measured error is at most this (8-bit codes).
inline constexpr double kMaxBakeCodeError = 1.0;
// A run shorter than this stays exact: one body costs about what a look-up does.
inline constexpr size_t kMinBakeRun = 2;

// The bake kernel of members[first, first + count) of `members` (a fused chain of `g`):
// one invocation per lattice point writes the chain at the shaper's inverse of its
// coordinates into `ag_lut` (size² x size, entry (r, g, b) at texel (r + size b, g)). The
// parameter block is the fused kernel's (`offsets`, push constants or, with
// `params_binding` >= 0, the uniform buffer at that binding).
std::string bake_source(const Graph& g, const std::vector<PassId>& members,
                        const std::vector<size_t>& offsets, size_t first, size_t count,
                        uint32_t size, int params_binding);

// The GLSL that declares the look-up of bake j (image `ag_lut<j>`, function
// `ag_lut_apply<j>`) in a fused kernel whose LUT binding is `binding`.
std::string lookup_source(size_t j, uint32_t size, uint32_t binding);

// The probe the bake is measured on, width x height RGBA32F texels: a dense log grid over
// the shaper's domain (off the lattice), blacks, 65504 and beyond, NaN, ±Inf, negatives.
struct LutProbe {
    uint32_t width = 0, height = 0;
    std::vector<float> rgba;
};
LutProbe lut_probe();
// 8-bit code error of `baked` against `exact` (RGBA32F, same size) over rgb, after the sRGB
// encode of each clamped to [0, 1] when `linear`: {max, mean}. A NaN on either side where
// the other has none counts as 255.
std::pair<double, double> lut_code_error(const std::vector<float>& exact,
                                         const std::vector<float>& baked, bool linear);

} // namespace ag::graph
