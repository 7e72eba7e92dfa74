#!/usr/bin/env python3
"""Learned roulette and splitting (`--survival adrrs|ears`) against today's survival at equal
time, on every committed scene, and EARS's learning curve (docs/measurements/survival.md).

Efficiency: each configuration renders the scene twice (seeds 1 and 2) for the same time; its
error is the relative variance of one render from the pair, mean over pixels of
((a - b)^2 / 2) / (ref^2 + 0.01), `ref` the mean of every render of the scene (so neither a
reference's noise nor a bias enters); efficiency = 1 / (variance x CPU seconds), as a ratio to
today's default. Also per render: rays per camera sample, CPU nanoseconds per ray, and the
learned cache's iterations, nodes and bytes (EXR metadata).

Learning curve (--curve): EARS and today's default at 1, 3, 7, ... spp (the ends of EARS's
learning iterations), two seeds each: relative variance, CPU seconds and efficiency per
iteration. Standard library only.

usage: measure_survival.py [--time S] [--scenes a.json,b.glb] [--curve SCENE] [--out FILE.md]
"""
import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exr_read import read_exr  # noqa: E402
from measure.common import ROOT, SMALL_SCENES, run, two_seed_variance  # noqa: E402

# The glTF Cornell box renders the JSON one's image: measured once, as JSON.
SCENES = [s for s in SMALL_SCENES if not s[0].endswith(".glb") or "interior" in s[0]]
CONFIGS = [
    ("today (rr-albedo, rr-start 3)", "--estimator best"),
    ("lecture roulette (rr-start 1)", "--estimator best --rr-start 1"),
    ("adrrs", "--estimator best --survival adrrs"),
    ("ears", "--estimator best --survival ears"),
]


def render(scene, w, h, flags, seed, out, seconds=None, spp=None):
    args = ["render", os.path.join(ROOT, scene), "--seed", str(seed), "--threads", "2",
            "--width", str(w), "--height", str(h), "--quiet", "-o", out] + flags.split()
    run(args + (["--time", str(seconds), "--spp", "0"] if seconds else ["--spp", str(spp)]))
    img = read_exr(out)
    r, g, b = img.rgb()
    at = img.attributes

    def num(key, default="nan"):
        return float(at.get(key, default))
    return {"lum": [(r[i] + g[i] + b[i]) / 3.0 for i in range(len(r))],
            "spp": int(num("paprsek.spp")), "cpu": num("paprsek.cpu_seconds"),
            "rays": num("paprsek.rays"), "samples": num("paprsek.samples"),
            "iterations": int(num("paprsek.learned_iterations", "0")),
            "nodes": int(num("paprsek.learned_nodes", "0")),
            "bytes": int(num("paprsek.learned_bytes", "0")),
            "guide_nodes": int(num("paprsek.guide_nodes", "0")),
            "guide_bytes": int(num("paprsek.guide_bytes", "0"))}


def efficiency_table(scenes, seconds, tmp, configs=None):
    configs = configs or CONFIGS
    lines = ["| scene | configuration | efficiency | relative variance | spp | rays / sample "
             "| ns / ray | learned: iterations, nodes, KiB; guide: nodes, MiB |", "|---|---|---:|---:|---:|---:|---:|---|"]
    for scene, w, h in scenes:
        runs = {}
        # Seed by seed through the configurations, so that a change in the machine's load
        # spreads over all of them.
        for seed in (1, 2):
            for name, flags in configs:
                out = os.path.join(tmp, f"eff-{os.path.basename(scene)}-{len(runs)}-{seed}.exr")
                runs.setdefault(name, []).append(render(scene, w, h, flags, seed, out, seconds))
        n = w * h
        ref = [sum(runs[c][s]["lum"][i] for c, _ in configs for s in (0, 1)) / (2 * len(configs))
               for i in range(n)]
        base = None
        for name, _ in configs:
            a, b = runs[name]
            v = two_seed_variance(a["lum"], b["lum"], ref)
            cost = v * (a["cpu"] + b["cpu"]) / 2
            base = base or cost
            rays = (a["rays"] + b["rays"]) / (a["samples"] + b["samples"])
            nsray = 1e9 * (a["cpu"] + b["cpu"]) / (a["rays"] + b["rays"])
            learned = "; ".join(
                ([f"{a['iterations']}, {a['nodes']}, {a['bytes'] / 1024:.0f}"]
                 if a["nodes"] else []) +
                ([f"guide {a['guide_nodes']}, {a['guide_bytes'] / 2**20:.1f}"]
                 if a["guide_nodes"] else []))
            lines.append(f"| {os.path.basename(scene)} {w} x {h} | {name} | {base / cost:.2f}x | {v:.3e} "
                         f"| {a['spp']} | {rays:.2f} | {nsray:.0f} | {learned} |")
            print(lines[-1], flush=True)
    return lines


def learning_curve(scene, w, h, tmp, iterations=8, base=None, other=None):
    """`other` against `base` ((name, flags) each; today's default and EARS unless told) at the
    ends of the learning iterations, 1, 3, 7, ... spp."""
    (bn, bf), (on, of) = base or ("today", CONFIGS[0][1]), other or ("ears", CONFIGS[3][1])
    lines = [f"Learning curve, {os.path.basename(scene)} {w} x {h}: at the end of each learning "
             "iteration, two seeds each; efficiency = 1 / (relative variance x CPU seconds), "
             f"{on} relative to {bn} at the same spp.", "",
             f"| spp | {bn}: variance | {bn}: CPU s | {on}: variance | {on}: CPU s "
             f"| {on}: efficiency |", "|---:|---:|---:|---:|---:|---:|"]
    cfg = {bn: bf, on: of}
    for k in range(1, iterations + 1):
        spp = 2 ** k - 1
        runs = {name: [render(scene, w, h, flags, seed, os.path.join(tmp, f"c-{name}-{k}-{seed}.exr"),
                              spp=spp) for seed in (1, 2)] for name, flags in cfg.items()}
        ref = [sum(runs[c][s]["lum"][i] for c in cfg for s in (0, 1)) / 4 for i in range(w * h)]
        row = {}
        for name in cfg:
            a, b = runs[name]
            row[name] = (two_seed_variance(a["lum"], b["lum"], ref), (a["cpu"] + b["cpu"]) / 2)
        eff = (row[bn][0] * row[bn][1]) / (row[on][0] * row[on][1])
        lines.append(f"| {spp} | {row[bn][0]:.3e} | {row[bn][1]:.2f} | "
                     f"{row[on][0]:.3e} | {row[on][1]:.2f} | {eff:.2f}x |")
        print(lines[-1], flush=True)
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time", type=float, default=4.0, help="seconds per render")
    ap.add_argument("--scenes", default="", help="comma-separated subset of the scenes")
    ap.add_argument("--curve", default="assets/scenes/cornell-box.json",
                    help="scene of the learning curve ('' for none)")
    ap.add_argument("--out", default="", help="also write the tables here (Markdown)")
    ap.add_argument("--goal", action="store_true",
                    help="the issue's goal form instead: today and ears, 10 s, the Cornell box "
                         "at 512 x 512 and the rooms at their own resolution")
    a = ap.parse_args()
    if a.goal:
        tmp = tempfile.mkdtemp(prefix="survival-goal-")
        lines = efficiency_table([("assets/scenes/cornell-box.json", 512, 512),
                                  ("assets/scenes/many-lights-rooms.json", 480, 300)], 10.0, tmp,
                                 [CONFIGS[0], CONFIGS[3]])
        print("\n".join(lines))
        return
    scenes = SCENES
    if a.scenes:
        keep = a.scenes.split(",")
        scenes = [s for s in SCENES if any(s[0].endswith(k) for k in keep)]
    tmp = tempfile.mkdtemp(prefix="survival-")
    start = time.time()
    lines = [f"Equal time: {a.time:g} s per render, 2 threads, seeds 1 and 2; efficiency "
             "relative to today's default.", ""]
    lines += efficiency_table(scenes, a.time, tmp)
    if a.curve:
        w, h = next(((w, h) for s, w, h in SCENES if s.endswith(a.curve)), (128, 128))
        lines += [""] + learning_curve(a.curve, w, h, tmp)
    lines += ["", f"`python3 scripts/measure_survival.py --time {a.time:g}` "
              f"({time.time() - start:.0f} s)."]
    text = "\n".join(lines)
    print(text)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
