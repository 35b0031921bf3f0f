// The independent oracle for engine/metrics: npm's colorjs.io (CIEDE2000, sRGB -> CIELAB)
// and ssim.js (SSIM, its MATLAB-faithful 'original' path) on inputs generated here from a
// fixed seed. Prints one JSON document: the inputs and the oracle's answers, which
// check_oracle.cpp recomputes with afterglow's metrics. Run by run_oracle.sh.
import Color from "colorjs.io";
import ssimModule from "ssim.js";

const ssim = ssimModule.ssim;

// mulberry32: a small deterministic generator, so every run checks the same cases.
function rng(seed) {
    return () => {
        seed = (seed + 0x6d2b79f5) | 0;
        let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
        t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
        return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
    };
}
const r = rng(2005);
const uni = (lo, hi) => lo + (hi - lo) * r();

// CIEDE2000 on Lab pairs: uniform over a wide box, near-neutral colours (unstable hue),
// and pairs on opposite hues (the mean-hue branch at 180 degrees). Near-neutral a*, b*
// stay above 0.0025 in size: below that colorjs.io sets the chroma to 0 (its lch
// "achromatic" epsilon), which Sharma et al.'s formula does not.
const nearNeutral = () => (r() < 0.5 ? -1 : 1) * uni(0.003, 0.05);
const lab = [];
const pushLab = (l1, l2) => {
    const de = new Color("lab", l1).deltaE2000(new Color("lab", l2));
    lab.push({ lab1: l1, lab2: l2, de });
};
for (let i = 0; i < 1500; ++i)
    pushLab([uni(0, 100), uni(-128, 128), uni(-128, 128)],
            [uni(0, 100), uni(-128, 128), uni(-128, 128)]);
for (let i = 0; i < 300; ++i)
    pushLab([uni(0, 100), nearNeutral(), nearNeutral()],
            [uni(0, 100), uni(-2, 2), uni(-2, 2)]);
for (let i = 0; i < 300; ++i) {
    const h = uni(0, 2 * Math.PI), c1 = uni(0, 60), c2 = uni(0, 60), d = uni(179, 181) * Math.PI / 180;
    const L = uni(20, 80);
    pushLab([L, c1 * Math.cos(h), c1 * Math.sin(h)], [L + uni(-5, 5), c2 * Math.cos(h + d), c2 * Math.sin(h + d)]);
}

// sRGB (8-bit codes) -> CIELAB with D65 white, and Delta E 2000 between two such colours.
const srgb = [];
for (let i = 0; i < 500; ++i) {
    const c1 = [0, 1, 2].map(() => Math.floor(uni(0, 256)));
    const c2 = i % 2 ? c1.map((v) => Math.min(255, Math.max(0, v + Math.floor(uni(-12, 13)))))
                     : [0, 1, 2].map(() => Math.floor(uni(0, 256)));
    const lab1 = new Color("srgb", c1.map((v) => v / 255)).to("lab-d65").coords;
    const lab2 = new Color("srgb", c2.map((v) => v / 255)).to("lab-d65").coords;
    srgb.push({ rgb1: c1, rgb2: c2, lab1, lab2,
                de: new Color("lab", lab1).deltaE2000(new Color("lab", lab2)) });
}

// SSIM on grey 8-bit image pairs (grey, so ssim.js's rounding of luma to 8 bits is exact):
// noise, a gradient with noise, and blocks moved by a pixel; odd sizes and the 11x11 least.
const images = [];
const sizes = [[64, 48], [37, 23], [11, 11], [96, 17]];
for (const [w, h] of sizes)
    for (const kind of ["noise", "gradient", "blocks"]) {
        const a = [], b = [];
        for (let y = 0; y < h; ++y)
            for (let x = 0; x < w; ++x) {
                let va, vb;
                if (kind === "noise") {
                    va = uni(0, 256);
                    vb = va + uni(-40, 40);
                } else if (kind === "gradient") {
                    va = (255 * x) / w + uni(-10, 10);
                    vb = (255 * x) / w + uni(-10, 10) + 6;
                } else {
                    va = ((x >> 3) + (y >> 3)) % 2 ? 200 : 40;
                    vb = (((x + 1) >> 3) + (y >> 3)) % 2 ? 190 : 50;
                }
                a.push(Math.min(255, Math.max(0, Math.round(va))));
                b.push(Math.min(255, Math.max(0, Math.round(vb))));
            }
        const rgba = (g) => {
            const d = new Uint8ClampedArray(g.length * 4);
            g.forEach((v, i) => d.set([v, v, v, 255], i * 4));
            return { data: d, width: w, height: h };
        };
        const res = ssim(rgba(a), rgba(b),
                         { ssim: "original", downsample: false, rgb2grayVersion: "original" });
        images.push({ width: w, height: h, kind, a, b, mssim: res.mssim });
    }

process.stdout.write(JSON.stringify({ lab, srgb, images }));
