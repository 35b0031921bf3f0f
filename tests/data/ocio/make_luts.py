#!/usr/bin/env python3
# Writes the two LUT files of the test config (config.ocio): a 1D display curve (.spi1d)
# and a 3D "film" look (.cube). Run once; the outputs are committed (small text files).
import math, os

here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "luts")

# 1D: a display encoding with a toe, on [0, 1] (sRGB-like power curve).
n = 64
with open(os.path.join(here, "display.spi1d"), "w") as f:
    f.write("Version 1\nFrom 0.0 1.0\nLength %d\nComponents 1\n{\n" % n)
    for i in range(n):
        x = i / (n - 1)
        f.write("  %.7f\n" % (x ** (1 / 2.4) * 1.055 - 0.055 if x > 0.0031308 else 12.92 * x))
    f.write("}\n")

# 3D: a film-like look on log-encoded values in [0, 1]: an S-curve on each channel with
# some cross-talk (so hue shifts, not separable), red fastest as .cube wants.
s = 9
def s_curve(x):
    return x * x * (3 - 2 * x)
with open(os.path.join(here, "film.cube"), "w") as f:
    f.write('TITLE "afterglow ocio test film"\nLUT_3D_SIZE %d\n' % s)
    for b in range(s):
        for g in range(s):
            for r in range(s):
                x = [r / (s - 1), g / (s - 1), b / (s - 1)]
                y = [0.7 * s_curve(x[0]) + 0.2 * x[0] + 0.1 * x[1],
                     0.8 * s_curve(x[1]) + 0.1 * x[1] + 0.05 * x[0] + 0.05 * x[2],
                     0.6 * s_curve(x[2]) + 0.3 * x[2] + 0.1 * x[1]]
                f.write("%.6f %.6f %.6f\n" % tuple(y))
