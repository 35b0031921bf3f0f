#pragma once
// Colour conversions the perceptual metrics share: the sRGB transfer function
// (IEC 61966-2-1), linear sRGB <-> CIE XYZ (D65), CIELAB, and YCxCz (the linearised
// CIELAB of Kolpatzik & Bouman 1992, which FLIP filters in). All in double precision;
// white is the XYZ of linear RGB (1,1,1), i.e. D65 with Y = 1.
#include <array>

namespace ag::metrics {

using Vec3 = std::array<double, 3>;

double srgb_to_linear(double v); // the sRGB decoding curve, v in [0,1]
double linear_to_srgb(double v); // its inverse, v in [0,1]

Vec3 linear_rgb_to_xyz(const Vec3& rgb);
Vec3 xyz_to_linear_rgb(const Vec3& xyz);
Vec3 xyz_to_lab(const Vec3& xyz); // CIELAB (CIE 15:2004), white D65
Vec3 xyz_to_ycxcz(const Vec3& xyz);
Vec3 ycxcz_to_xyz(const Vec3& ycxcz);

inline Vec3 linear_rgb_to_lab(const Vec3& rgb) {
    return xyz_to_lab(linear_rgb_to_xyz(rgb));
}
inline Vec3 srgb_to_lab(const Vec3& srgb) {
    return linear_rgb_to_lab(
        {srgb_to_linear(srgb[0]), srgb_to_linear(srgb[1]), srgb_to_linear(srgb[2])});
}

} // namespace ag::metrics
