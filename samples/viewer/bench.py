#!/usr/bin/env python3
"""afterglow-view's frame time against `afterglow run`'s, for docs/performance.md (its
"Viewer" section). Round-robin in one session, for each size and graph:

  * the viewer's median present-to-present time (FIFO, --no-overlay, --frames N, under
    xvfb-run -a unless DISPLAY is set) and its last frame's GPU time (per-pass timestamps);
    "orbit" is the default graph with the camera moving every frame (--orbit 2);
  * `afterglow run --timings`'s GPU frame for the same graph and size (one cold frame: the
    pipelines and memory first used, as every CLI run is);
  * the unit: one plain pointwise pass, the gamma-only graph's `out` pass, as the viewer's
    last frame timed it in the same round (steady state), so rows compare across machines.

With --tools, the default graph also runs with the tuning tools on (docs/viewer.md): all
three scopes (--scopes), the pixel probe (--probe at the centre: every node's colour an
extra output and a 1x1 copy each) and the error view (--reference, the CLI's image of the
graph; in a scripted run the output is copied and FLIP runs on the CPU every frame).

usage: samples/viewer/bench.py [BUILD_DIR] [--runs 3] [--frames 12] [--sizes 960x540,1920x1080]
                               [--tools]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

GAMMA_ONLY = {"version": "1.0",
              "passes": [{"id": "out", "type": "gamma", "inputs": {"color": "scene.color"}}],
              "outputs": {"final": "out.color"}}


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (r.returncode, " ".join(cmd), r.stdout))
    return r.stdout


def number(pattern, text):
    m = re.search(pattern, text)
    if not m:
        sys.exit("no match for %r in:\n%s" % (pattern, text))
    return float(m.group(1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build", nargs="?", default="build")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--frames", type=int, default=12)
    ap.add_argument("--sizes", default="960x540,1920x1080")
    ap.add_argument("--tools", action="store_true")
    a = ap.parse_args()
    src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    view, cli = os.path.join(a.build, "bin", "afterglow-view"), os.path.join(a.build, "bin", "afterglow")
    tmp = tempfile.mkdtemp(prefix="afterglow-viewer-bench-")
    gamma = os.path.join(tmp, "gamma.json")
    with open(gamma, "w") as f:
        json.dump(GAMMA_ONLY, f)
    graphs = {"default": os.path.join(src, "graph-configs", "default.json"), "gamma only": gamma}
    xvfb = [] if os.environ.get("DISPLAY") else ["xvfb-run", "-a", "-s", "-screen 0 2048x1200x24"]
    rows = {}  # (size, graph) -> lists
    device = ""
    for r in range(a.runs):
        for size in a.sizes.split(","):
            w, h = (int(v) for v in size.split("x"))
            ref = os.path.join(tmp, "ref-%s.png" % size)
            tools = []
            if a.tools:
                if not os.path.exists(ref):
                    run([cli, "run", "--graph", graphs["default"], "--size", size, "--output", ref])
                tools = [("scopes", ["--scopes", "histogram,waveform,vectorscope"]),
                         ("probe", ["--probe", "%d,%d" % (w // 2, h // 2)]),
                         ("error view", ["--reference", ref])]
            for name, extra in [("default", []), ("orbit", ["--orbit", "2"])] + tools + [
                    ("gamma only", [])]:
                tool = name not in ("default", "gamma only")
                g = graphs["default" if tool else name]
                out = run(xvfb + [view, "--graph", g, "--size", size, "--frames", str(a.frames),
                                  "--no-overlay", "--verbose"] + extra)
                device = re.search(r"device: (.*) \(adopted", out).group(1)
                row = rows.setdefault((size, name), {"p2p": [], "gpu": [], "cli": [], "copy": []})
                row["p2p"].append(number(r"present-to-present median ([0-9.]+) ms", out))
                row["gpu"].append(number(r"last GPU frame ([0-9.]+) ms", out))
                if name == "gamma only":
                    for key in rows:
                        if key[0] == size:
                            rows[key].setdefault("units", []).append(
                                number(r"pass out ([0-9.]+) ms", out))
                if not tool:
                    c = run([cli, "run", "--graph", g, "--size", size, "--timings", "--output",
                             os.path.join(tmp, "cli.png")])
                    row["cli"].append(number(r"\nframe\s+([0-9.]+)", c))
                print("run %d %s %s: p2p %.1f ms, GPU %.1f ms%s" % (
                    r + 1, size, name, row["p2p"][-1], row["gpu"][-1],
                    ", CLI %.1f ms" % row["cli"][-1] if not tool else ""), file=sys.stderr)
    med = statistics.median
    print("Device: **%s**, under %s, FIFO, --no-overlay, %d frames a run, %d runs round-robin "
          "(medians; each run's figure is itself the median of its frames)." % (
              device, "xvfb-run" if xvfb else "the display", a.frames, a.runs))
    print()
    print("| size | graph | viewer present-to-present ms | viewer GPU frame ms | afterglow run "
          "GPU frame ms (cold) | copy unit ms | p2p copies | viewer GPU copies | run copies |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (size, name), row in rows.items():
        unit = med(row["units"])
        cli_ms = med(row["cli"]) if row["cli"] else None
        print("| %s | %s | %.1f | %.1f | %s | %.2f | %.1f | %.1f | %s |" % (
            size, name, med(row["p2p"]), med(row["gpu"]),
            "%.1f" % cli_ms if cli_ms else "(as default)", unit, med(row["p2p"]) / unit,
            med(row["gpu"]) / unit, "%.1f" % (cli_ms / unit) if cli_ms else ""))


if __name__ == "__main__":
    main()
