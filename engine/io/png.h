#pragma once
// 8-bit PNG output (and input, for tests and image-based resources) through stb.
#include "engine/io/colour_encoding.h"
#include "engine/io/image.h"

#include <string>

namespace ag {

// img holds display-encoded values in [0,1] with 1 (grey), 3 (RGB) or 4 (RGBA) channels.
// Each value becomes round(clamp(v, 0, 1) * 255); NaN becomes 0. The file is written
// atomically (whole or not at all); failures throw ag::Error (Runtime) naming path.
void write_png(const std::string& path, const Image& img);

// The same with the colour chunks of `colour`: cHRM (its primaries), gAMA (sRGB, power) and
// cICP (ITU-T H.273; not for a power curve H.273 has no code for). bits: 8, 16, or 0 for 16
// when the encoding is PQ, HLG or BT.2020 and 8 otherwise; each value becomes
// round(clamp(v, 0, 1) * (2^bits - 1)). Refused with ag::Error (Config): 8 bits of PQ or HLG
// (BT.2100 specifies 10 or 12: 8 bands visibly) and scRGB (its extended range needs an EXR).
// An image whose raw 16-bit scanlines pass 2 GiB is refused (Runtime).
void write_png(const std::string& path, const Image& img, const ColourEncoding& colour,
               int bits = 0);

// Reads an 8- or 16-bit PNG as 4-channel floats in [0,1] (grey expands to RGB, missing
// alpha is 1), with no colour-space conversion. Failures throw ag::Error (InputData)
// naming path and the decoder's reason.
Image read_png(const std::string& path);

} // namespace ag
