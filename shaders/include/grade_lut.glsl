// LUT look-ups for color_grade.comp. The including shader declares the table as a storage
// buffer, `lut_f` (fp32, three floats per entry) or, with LUT_HALF, `lut_h` (two uints per
// entry: packHalf2x16(r, g), packHalf2x16(b, 0)), in the .cube order: entry (r, g, b) at
// r + N (g + N b). Coordinates t are domain-normalised, in [0, 1].
//
// Addressing is half-texel correct in the sense that matters for LUTs: the entries sit on
// the lattice points, so t maps to t (N - 1), and t = 0 and t = 1 hit the first and last
// entry exactly (a texture sampler would need (t (N - 1) + 0.5) / N for the same).
#ifndef AG_GRADE_LUT_GLSL
#define AG_GRADE_LUT_GLSL

vec3 ag_lut_entry(int i) {
#if LUT_HALF
    uvec2 w = lut_h[i];
    return vec3(unpackHalf2x16(w.x), unpackHalf2x16(w.y).x);
#else
    return vec3(lut_f[3 * i], lut_f[3 * i + 1], lut_f[3 * i + 2]);
#endif
}

float ag_lut_channel(int i, int ch) {
#if LUT_HALF
    uvec2 w = lut_h[i];
    return ch == 0 ? unpackHalf2x16(w.x).x : ch == 1 ? unpackHalf2x16(w.x).y
                                                     : unpackHalf2x16(w.y).x;
#else
    return lut_f[3 * i + ch];
#endif
}

// Lower lattice index and fraction along each axis: the last cell takes t = 1 with f = 1.
void ag_lut_cell(vec3 t, int n, out ivec3 i0, out vec3 f) {
    vec3 c = t * float(n - 1);
    i0 = min(ivec3(c), ivec3(n - 2)); // c >= 0, so the conversion is floor
    f = c - vec3(i0);
}

int ag_lut_index(ivec3 i, int n) { return i.r + n * (i.g + n * i.b); }

// Trilinear: seven lerps over the cell's eight corners. Written a + f (b - a), so equal
// corners give that value exactly (the identity LUT's off-axis channels).
vec3 ag_lut_trilinear(vec3 t, int n) {
    ivec3 i0;
    vec3 f;
    ag_lut_cell(t, n, i0, f);
    int b = ag_lut_index(i0, n);
    int dg = n, db = n * n;
    vec3 c000 = ag_lut_entry(b), c100 = ag_lut_entry(b + 1);
    vec3 c010 = ag_lut_entry(b + dg), c110 = ag_lut_entry(b + dg + 1);
    vec3 c001 = ag_lut_entry(b + db), c101 = ag_lut_entry(b + db + 1);
    vec3 c011 = ag_lut_entry(b + db + dg), c111 = ag_lut_entry(b + db + dg + 1);
    vec3 c00 = c000 + f.r * (c100 - c000), c10 = c010 + f.r * (c110 - c010);
    vec3 c01 = c001 + f.r * (c101 - c001), c11 = c011 + f.r * (c111 - c011);
    vec3 c0 = c00 + f.g * (c10 - c00), c1 = c01 + f.g * (c11 - c01);
    return c0 + f.b * (c1 - c0);
}

// Tetrahedral (Sakamoto & Itooka, US patent 4,275,413, 1981; Kasson, Nin, Plouffe & Hafner,
// "Performing color space conversions with three-dimensional linear interpolation",
// J. Electronic Imaging 4(3), 1995): the cube splits into six tetrahedra along its main
// diagonal; the fractions in falling order (hi >= mid >= lo) pick one, and the result
// weights four corners by (1 - hi, hi - mid, mid - lo, lo). Four fetches instead of eight,
// and a grey input (equal fractions) uses only the two diagonal corners: exact greys.
vec3 ag_lut_tetrahedral(vec3 t, int n) {
    ivec3 i0;
    vec3 f;
    ag_lut_cell(t, n, i0, f);
    ivec3 e1, e2; // first and second corner steps from c000 towards c111
    float hi, mid, lo;
    if (f.r >= f.g) {
        if (f.g >= f.b) {
            e1 = ivec3(1, 0, 0), e2 = ivec3(1, 1, 0), hi = f.r, mid = f.g, lo = f.b;
        } else if (f.r >= f.b) {
            e1 = ivec3(1, 0, 0), e2 = ivec3(1, 0, 1), hi = f.r, mid = f.b, lo = f.g;
        } else {
            e1 = ivec3(0, 0, 1), e2 = ivec3(1, 0, 1), hi = f.b, mid = f.r, lo = f.g;
        }
    } else {
        if (f.b > f.g) {
            e1 = ivec3(0, 0, 1), e2 = ivec3(0, 1, 1), hi = f.b, mid = f.g, lo = f.r;
        } else if (f.b > f.r) {
            e1 = ivec3(0, 1, 0), e2 = ivec3(0, 1, 1), hi = f.g, mid = f.b, lo = f.r;
        } else {
            e1 = ivec3(0, 1, 0), e2 = ivec3(1, 1, 0), hi = f.g, mid = f.r, lo = f.b;
        }
    }
    vec3 c000 = ag_lut_entry(ag_lut_index(i0, n));
    vec3 c1 = ag_lut_entry(ag_lut_index(i0 + e1, n));
    vec3 c2 = ag_lut_entry(ag_lut_index(i0 + e2, n));
    vec3 c111 = ag_lut_entry(ag_lut_index(i0 + ivec3(1), n));
    return (1.0 - hi) * c000 + (hi - mid) * c1 + (mid - lo) * c2 + lo * c111;
}

// 1D: each channel through its own curve, linear between entries.
vec3 ag_lut_1d(vec3 t, int n) {
    vec3 y;
    for (int ch = 0; ch < 3; ++ch) {
        float c = t[ch] * float(n - 1);
        int i0 = min(int(c), n - 2);
        float f = c - float(i0);
        float a = ag_lut_channel(i0, ch), b = ag_lut_channel(i0 + 1, ch);
        y[ch] = a + f * (b - a);
    }
    return y;
}

#endif
