#pragma once
// 8-bit PNG output (and input, for tests and image-based resources) through stb.
#include "engine/io/image.h"

#include <string>

namespace ag {

// img holds display-encoded values in [0,1] with 1 (grey), 3 (RGB) or 4 (RGBA) channels.
// Each value becomes round(clamp(v, 0, 1) * 255); NaN becomes 0. The file is written
// atomically (whole or not at all); failures throw ag::Error (Runtime) naming path.
void write_png(const std::string& path, const Image& img);

// Reads an 8- or 16-bit PNG as 4-channel floats in [0,1] (grey expands to RGB, missing
// alpha is 1), with no colour-space conversion. Failures throw ag::Error (InputData)
// naming path and the decoder's reason.
Image read_png(const std::string& path);

} // namespace ag
