#include "engine/metrics/colour.h"

#include <cmath>

namespace ag::metrics {

namespace {

using Mat3 = std::array<Vec3, 3>;

Vec3 mul(const Mat3& m, const Vec3& v) {
    return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
}

Mat3 inverse(const Mat3& m) {
    // The adjugate over the determinant; for 3x3 the cofactors follow the cyclic pattern.
    auto cof = [&](int r, int c) {
        return m[(r + 1) % 3][(c + 1) % 3] * m[(r + 2) % 3][(c + 2) % 3] -
               m[(r + 1) % 3][(c + 2) % 3] * m[(r + 2) % 3][(c + 1) % 3];
    };
    const double det = m[0][0] * cof(0, 0) + m[0][1] * cof(0, 1) + m[0][2] * cof(0, 2);
    Mat3 inv{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            inv[i][j] = cof(j, i) / det;
    return inv;
}

// RGB -> XYZ from the sRGB primaries and D65 chromaticities (ITU-R BT.709), derived rather
// than typed so that its rows sum to the white point exactly.
Mat3 derive_rgb_to_xyz() {
    const double xy[4][2] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}, {0.3127, 0.3290}};
    Mat3 p{};
    for (int c = 0; c < 3; ++c) {
        p[0][c] = xy[c][0] / xy[c][1];
        p[1][c] = 1.0;
        p[2][c] = (1.0 - xy[c][0] - xy[c][1]) / xy[c][1];
    }
    const Vec3 white = {xy[3][0] / xy[3][1], 1.0, (1.0 - xy[3][0] - xy[3][1]) / xy[3][1]};
    const Vec3 s = mul(inverse(p), white);
    for (auto& row : p)
        for (int c = 0; c < 3; ++c)
            row[c] *= s[c];
    return p;
}

const Mat3& rgb_to_xyz() {
    static const Mat3 m = derive_rgb_to_xyz();
    return m;
}
const Mat3& xyz_to_rgb() {
    static const Mat3 m = inverse(rgb_to_xyz());
    return m;
}
const Vec3& white() {
    static const Vec3 w = linear_rgb_to_xyz({1.0, 1.0, 1.0});
    return w;
}

} // namespace

double srgb_to_linear(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

double linear_to_srgb(double v) {
    return v <= 0.0031308 ? v * 12.92 : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

Vec3 linear_rgb_to_xyz(const Vec3& rgb) {
    return mul(rgb_to_xyz(), rgb);
}
Vec3 xyz_to_linear_rgb(const Vec3& xyz) {
    return mul(xyz_to_rgb(), xyz);
}

Vec3 xyz_to_lab(const Vec3& xyz) {
    // CIE 15:2004 with the exact rational constants (epsilon 216/24389, kappa 24389/27).
    auto f = [](double t) {
        return t > 216.0 / 24389.0 ? std::cbrt(t) : (24389.0 / 27.0 * t + 16.0) / 116.0;
    };
    const Vec3& w = white();
    const double fx = f(xyz[0] / w[0]), fy = f(xyz[1] / w[1]), fz = f(xyz[2] / w[2]);
    return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

Vec3 xyz_to_ycxcz(const Vec3& xyz) {
    const Vec3& w = white();
    const double x = xyz[0] / w[0], y = xyz[1] / w[1], z = xyz[2] / w[2];
    return {116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)};
}

Vec3 ycxcz_to_xyz(const Vec3& ycxcz) {
    const Vec3& w = white();
    const double y = (ycxcz[0] + 16.0) / 116.0;
    return {(ycxcz[1] / 500.0 + y) * w[0], y * w[1], (y - ycxcz[2] / 200.0) * w[2]};
}

} // namespace ag::metrics
