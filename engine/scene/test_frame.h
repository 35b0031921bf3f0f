#pragma once
// A procedural stand-in scene for the demo and the tests until the real demo scene exists.
#include "engine/io/image.h"

#include <cstdint>

namespace ag {

// A deterministic linear-HDR RGBA frame: sky-like vertical gradient over a darker ground,
// coloured diffuse patches (0.02-0.8), a grey ramp (0-1), and small emitters (5-50) for
// bloom and flares to find; alpha 1. Features sit at fractions of the size, so any
// resolution (1x1 and odd sizes included) shows the same picture.
Image make_test_frame(uint32_t width, uint32_t height);

} // namespace ag
