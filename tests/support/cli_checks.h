#pragma once
// Checks the CLI tests share: a message contains a text, two PNGs agree to N codes.
#include "engine/io/png.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#define EXPECT_HAS(haystack, needle)                                                               \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos)                               \
        << "expected to find: " << (needle) << "\nin: " << (haystack)

namespace ag::test {

// Largest difference in 8-bit codes between two PNGs (1000 if their sizes differ).
inline int code_difference(const std::string& a, const std::string& b) {
    const Image x = read_png(a), y = read_png(b);
    if (x.width != y.width || x.height != y.height) return 1000;
    int worst = 0;
    for (size_t i = 0; i < x.data.size(); ++i)
        worst = std::max(worst, int(std::lround(std::fabs(x.data[i] - y.data[i]) * 255)));
    return worst;
}

} // namespace ag::test
