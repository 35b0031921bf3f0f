#include "engine/metrics/ciede2000.h"

#include "engine/metrics/plane.h"

#include <cmath>
#include <numbers>

namespace ag::metrics {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Hue angle in degrees, [0, 360); 0 where a = b = 0 (Sharma et al., eq. 4).
double hue_deg(double b, double a) {
    if (a == 0.0 && b == 0.0) return 0.0;
    const double h = std::atan2(b, a) / kDeg;
    return h < 0.0 ? h + 360.0 : h;
}

} // namespace

double ciede2000(const Vec3& lab1, const Vec3& lab2, double kL, double kC, double kH) {
    const double pow25_7 = 6103515625.0; // 25^7
    const double C1 = std::hypot(lab1[1], lab1[2]), C2 = std::hypot(lab2[1], lab2[2]);
    const double Cbar7 = std::pow((C1 + C2) / 2.0, 7.0);
    const double G = 0.5 * (1.0 - std::sqrt(Cbar7 / (Cbar7 + pow25_7)));
    const double a1 = (1.0 + G) * lab1[1], a2 = (1.0 + G) * lab2[1];
    const double Cp1 = std::hypot(a1, lab1[2]), Cp2 = std::hypot(a2, lab2[2]);
    const double hp1 = hue_deg(lab1[2], a1), hp2 = hue_deg(lab2[2], a2);

    const double dL = lab2[0] - lab1[0];
    const double dC = Cp2 - Cp1;
    double dh = 0.0; // eq. 10: zero when either chroma is zero
    if (Cp1 * Cp2 != 0.0) {
        dh = hp2 - hp1;
        if (dh > 180.0) dh -= 360.0;
        if (dh < -180.0) dh += 360.0;
    }
    const double dH = 2.0 * std::sqrt(Cp1 * Cp2) * std::sin(dh * kDeg / 2.0);

    const double Lbar = (lab1[0] + lab2[0]) / 2.0;
    const double Cbarp = (Cp1 + Cp2) / 2.0;
    double hbar = hp1 + hp2; // eq. 14: the sum when either chroma is zero
    if (Cp1 * Cp2 != 0.0) {
        if (std::abs(hp1 - hp2) <= 180.0)
            hbar = (hp1 + hp2) / 2.0;
        else
            hbar = (hp1 + hp2 < 360.0) ? (hp1 + hp2 + 360.0) / 2.0 : (hp1 + hp2 - 360.0) / 2.0;
    }
    const double T =
        1.0 - 0.17 * std::cos((hbar - 30.0) * kDeg) + 0.24 * std::cos(2.0 * hbar * kDeg) +
        0.32 * std::cos((3.0 * hbar + 6.0) * kDeg) - 0.20 * std::cos((4.0 * hbar - 63.0) * kDeg);
    const double dTheta = 30.0 * std::exp(-std::pow((hbar - 275.0) / 25.0, 2.0));
    const double Cbarp7 = std::pow(Cbarp, 7.0);
    const double RC = 2.0 * std::sqrt(Cbarp7 / (Cbarp7 + pow25_7));
    const double L50 = (Lbar - 50.0) * (Lbar - 50.0);
    const double SL = 1.0 + 0.015 * L50 / std::sqrt(20.0 + L50);
    const double SC = 1.0 + 0.045 * Cbarp;
    const double SH = 1.0 + 0.015 * Cbarp * T;
    const double RT = -std::sin(2.0 * dTheta * kDeg) * RC;

    const double l = dL / (kL * SL), c = dC / (kC * SC), h = dH / (kH * SH);
    return std::sqrt(l * l + c * c + h * h + RT * c * h);
}

std::vector<float> ciede2000_map(const Image& a, const Image& b) {
    require_same_size(a, b);
    std::vector<float> out(a.pixel_count());
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = float(ciede2000(srgb_to_lab(display_rgb(a, i)), srgb_to_lab(display_rgb(b, i))));
    return out;
}

} // namespace ag::metrics
