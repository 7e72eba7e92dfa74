#!/usr/bin/env python3
"""Path guiding (`--guiding sd-tree`) against unguided rendering at equal time, and its learning
curve (docs/measurements/guiding.md). Efficiency: each configuration renders a scene twice
(seeds 1 and 2) for the same time; its error is the relative variance of one render from the
pair, mean over pixels of ((a - b)^2 / 2) / (ref^2 + 0.01), `ref` the mean of every render of
the scene (neither a reference's noise nor a bias enters); efficiency = 1 / (variance x CPU
seconds), as a ratio to unguided rendering. Also per render: rays per camera sample, CPU
nanoseconds per ray, and the guide's spatial nodes and bytes (EXR metadata).
Learning curve (--curve SCENE): guided and unguided at 1, 3, 7, ... spp (the ends of the
guide's iterations), two seeds each.
Default: issue 34's goal form, 10 s per render at each scene's own resolution. Standard
library only.

usage: measure_guiding.py [--time S] [--scenes a.json,b.glb] [--curve SCENE] [--out FILE.md]
"""
import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exr_read import read_exr  # noqa: E402
from measure.common import ROOT, run, two_seed_variance  # noqa: E402

# (scene, width, height): the scenes' own resolutions (the glTF Cornell box renders the JSON
# one's image: measured once, as JSON).
SCENES = [
    ("assets/scenes/cornell-box.json", 512, 512),
    ("assets/scenes/veach-mis.json", 768, 512),
    ("assets/scenes/env-courtyard.json", 640, 320),
    ("assets/scenes/many-lights.json", 640, 400),
    ("assets/scenes/many-lights-rooms.json", 480, 300),
    ("assets/scenes/caustic.json", 320, 240),
    ("assets/scenes/interior.glb", 800, 533),
]
CONFIGS = [
    ("unguided", "--estimator best"),
    ("guided (learned mix)", "--estimator best --guiding sd-tree"),
    ("guided (fixed 0.5)", "--estimator best --guiding sd-tree --guide-mix fixed"),
]


def render(scene, w, h, flags, seed, out, seconds=None, spp=None):
    args = ["render", os.path.join(ROOT, scene), "--seed", str(seed), "--threads", "2",
            "--width", str(w), "--height", str(h), "--quiet", "-o", out] + flags.split()
    run(args + (["--time", str(seconds), "--spp", "0"] if seconds else ["--spp", str(spp)]))
    img = read_exr(out)
    r, g, b = img.rgb()
    at = img.attributes
    num = lambda key, default="nan": float(at.get(key, default))  # noqa: E731
    return {"lum": [(r[i] + g[i] + b[i]) / 3.0 for i in range(len(r))],
            "spp": int(num("paprsek.spp")), "cpu": num("paprsek.cpu_seconds"),
            "rays": num("paprsek.rays"), "samples": num("paprsek.samples"),
            "nodes": int(num("paprsek.guide_nodes", "0")),
            "bytes": int(num("paprsek.guide_bytes", "0"))}


def efficiency_table(scenes, seconds, tmp):
    lines = ["| scene | configuration | efficiency | relative variance | spp | rays / sample "
             "| ns / ray | guide: nodes, MiB |", "|---|---|---:|---:|---:|---:|---:|---|"]
    for scene, w, h in scenes:
        runs = {}
        for seed in (1, 2):  # seed by seed through the configurations: load changes spread
            for name, flags in CONFIGS:
                out = os.path.join(tmp, f"eff-{os.path.basename(scene)}-{len(runs)}-{seed}.exr")
                runs.setdefault(name, []).append(render(scene, w, h, flags, seed, out, seconds))
        n = w * h
        ref = [sum(runs[c][s]["lum"][i] for c, _ in CONFIGS for s in (0, 1)) / (2 * len(CONFIGS))
               for i in range(n)]
        base = None
        for name, _ in CONFIGS:
            a, b = runs[name]
            v = two_seed_variance(a["lum"], b["lum"], ref)
            cost = v * (a["cpu"] + b["cpu"]) / 2
            base = base or cost
            rays = (a["rays"] + b["rays"]) / (a["samples"] + b["samples"])
            nsray = 1e9 * (a["cpu"] + b["cpu"]) / (a["rays"] + b["rays"])
            guide = f"{a['nodes']}, {a['bytes'] / 2**20:.1f}" if a["nodes"] else ""
            lines.append(f"| {os.path.basename(scene)} {w} x {h} | {name} | {base / cost:.2f}x "
                         f"| {v:.3e} | {a['spp']} | {rays:.2f} | {nsray:.0f} | {guide} |")
            print(lines[-1], flush=True)
    return lines


def learning_curve(scene, w, h, tmp, iterations=8):
    lines = [f"Learning curve, {os.path.basename(scene)} {w} x {h}: at the end of each of the "
             "guide's iterations, two seeds each; efficiency = 1 / (relative variance x CPU "
             "seconds), guided against unguided at the same spp.", "",
             "| spp | unguided: variance | unguided: CPU s | guided: variance | guided: CPU s "
             "| guided: efficiency |", "|---:|---:|---:|---:|---:|---:|"]
    cfg = {"unguided": CONFIGS[0][1], "guided": CONFIGS[1][1]}
    for k in range(1, iterations + 1):
        spp = 2 ** k - 1
        runs = {name: [render(scene, w, h, flags, seed,
                              os.path.join(tmp, f"c-{name}-{k}-{seed}.exr"), spp=spp)
                       for seed in (1, 2)] for name, flags in cfg.items()}
        ref = [sum(runs[c][s]["lum"][i] for c in cfg for s in (0, 1)) / 4 for i in range(w * h)]
        row = {}
        for name in cfg:
            a, b = runs[name]
            row[name] = (two_seed_variance(a["lum"], b["lum"], ref), (a["cpu"] + b["cpu"]) / 2)
        eff = (row["unguided"][0] * row["unguided"][1]) / (row["guided"][0] * row["guided"][1])
        lines.append(f"| {spp} | {row['unguided'][0]:.3e} | {row['unguided'][1]:.2f} | "
                     f"{row['guided'][0]:.3e} | {row['guided'][1]:.2f} | {eff:.2f}x |")
        print(lines[-1], flush=True)
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time", type=float, default=10.0, help="seconds per render")
    ap.add_argument("--scenes", default="", help="comma-separated subset of the scenes")
    ap.add_argument("--curve", default="assets/scenes/caustic.json",
                    help="scene of the learning curve ('' for none)")
    ap.add_argument("--out", default="", help="also write the tables here (Markdown)")
    a = ap.parse_args()
    scenes = SCENES
    if a.scenes:
        keep = a.scenes.split(",")
        scenes = [s for s in SCENES if any(s[0].endswith(k) for k in keep)]
    tmp = tempfile.mkdtemp(prefix="guiding-")
    start = time.time()
    lines = [f"Equal time: {a.time:g} s per render, 2 threads, seeds 1 and 2; efficiency "
             "against unguided rendering.", ""] + efficiency_table(scenes, a.time, tmp)
    if a.curve:
        w, h = next(((sw, sh) for s, sw, sh in SCENES if s.endswith(a.curve)), (160, 120))
        lines += [""] + learning_curve(a.curve, w, h, tmp)
    lines += ["", f"({time.time() - start:.0f} s)"]
    print("\n".join(lines))
    if a.out:
        with open(a.out, "w") as f:
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
