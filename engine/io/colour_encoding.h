#pragma once
// What an output image's values mean, for the metadata the PNG and EXR writers record: the
// transfer function and primaries the gamma node encoded them with (docs/colour-pipeline.md).
#include <cstdint>

namespace ag {

enum class Transfer { Srgb, Power, Pq, Hlg, Linear }; // Linear: scRGB
enum class Primaries { Bt709, Bt2020 };               // both with the D65 white

struct ColourEncoding {
    Transfer transfer = Transfer::Srgb;
    Primaries primaries = Primaries::Bt709;
    double gamma = 2.2;    // Power: the values are linear^(1 / gamma)
    double white_nits = 0; // Linear: the luminance of 1.0 in cd/m² (scRGB: 80); 0: unknown
    double peak_nits = 0;  // PQ, HLG: the display peak the encoding clipped to; 0: unknown
};

// PQ and HLG signals need more than 8 bits (ITU-R BT.2100 specifies 10 or 12).
inline bool is_hdr(const ColourEncoding& e) {
    return e.transfer == Transfer::Pq || e.transfer == Transfer::Hlg;
}

// ITU-T H.273 code points, as PNG's cICP chunk stores them. Transfer: 0 where H.273 has no
// code (a power curve other than 2.2 or 2.8).
inline uint8_t h273_primaries(Primaries p) {
    return p == Primaries::Bt2020 ? 9 : 1;
}
inline uint8_t h273_transfer(const ColourEncoding& e) {
    switch (e.transfer) {
    case Transfer::Srgb:
        return 13;
    case Transfer::Pq:
        return 16;
    case Transfer::Hlg:
        return 18;
    case Transfer::Linear:
        return 8;
    case Transfer::Power:
        return e.gamma == 2.2 ? 4 : e.gamma == 2.8 ? 5 : 0;
    }
    return 0;
}

// The CIE 1931 xy chromaticities of red, green, blue and white (D65).
struct Chromaticities {
    double xy[4][2];
};
inline Chromaticities chromaticities(Primaries p) {
    if (p == Primaries::Bt2020)
        return {{{0.708, 0.292}, {0.170, 0.797}, {0.131, 0.046}, {0.3127, 0.3290}}};
    return {{{0.640, 0.330}, {0.300, 0.600}, {0.150, 0.060}, {0.3127, 0.3290}}};
}

} // namespace ag
