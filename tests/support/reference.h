#pragma once
// fp64 CPU references of the engine's maths: the oracles the GPU output is measured
// against. Written from the formulas, independently of the shaders.
#include <algorithm>
#include <cmath>

namespace ag::ref {

inline double sanitize(double v) {
    if (std::isnan(v)) return 0.0;
    return std::clamp(v, 0.0, 65504.0);
}

inline double srgb_encode(double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}
inline double srgb_decode(double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// ACES fitted (Hill): input matrix, RRT+ODT rational fit, output matrix, clamp.
inline void aces_fitted(const double in[3], double out[3]) {
    const double m_in[3][3] = {
        {0.59719, 0.35458, 0.04823}, {0.07600, 0.90834, 0.01566}, {0.02840, 0.13383, 0.83777}};
    const double m_out[3][3] = {{1.60475, -0.53108, -0.07367},
                                {-0.10208, 1.10813, -0.00605},
                                {-0.00327, -0.07276, 1.07602}};
    double v[3], f[3];
    for (int i = 0; i < 3; ++i)
        v[i] = m_in[i][0] * in[0] + m_in[i][1] * in[1] + m_in[i][2] * in[2];
    for (int i = 0; i < 3; ++i)
        f[i] = (v[i] * (v[i] + 0.0245786) - 0.000090537) /
               (v[i] * (0.983729 * v[i] + 0.4329510) + 0.238081);
    for (int i = 0; i < 3; ++i)
        out[i] = std::clamp(m_out[i][0] * f[0] + m_out[i][1] * f[1] + m_out[i][2] * f[2], 0.0, 1.0);
}

} // namespace ag::ref
