#!/usr/bin/env python3
"""The defaults table: each candidate setting against today's default, at equal time, on every
committed scene. Each configuration renders the scene twice (seeds 1 and 2) for the same wall
time; its error is the relative variance of one render, estimated from the pair as
mean over pixels of ((a - b)^2 / 2) / (ref^2 + 0.01) (relMSE's weighting), with `ref` the mean
of every render of the scene (so neither a reference's own noise nor a bias enters). Equal time: the ratio of two configurations' variances
is the ratio of their efficiencies (1 / (variance x time)). Standard library only.

usage: measure_defaults.py [--time S] [--out FILE.md] [--scenes a.json,b.glb] [--goal]
                           [--configs NAME=FLAGS;...]
"""
import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exr_read import read_exr  # noqa: E402
from measure.common import ROOT, SMALL_SCENES, run, two_seed_variance  # noqa: E402

SCENES = SMALL_SCENES

# Today's defaults spelled out (the baseline), then one change each, then the candidates.
BASE = "--estimator best --sampler sobol --rr-start 3 --heuristic balance --lights power " \
       "--light-sampling area --tree-importance bsdf"
CONFIGS = [
    ("today", BASE),
    ("power heuristic", BASE + " --heuristic power"),
    ("lights auto", BASE + " --lights auto"),
    ("light-sampling auto", BASE + " --light-sampling auto"),
    ("light-sampling solid-angle", BASE + " --light-sampling solid-angle"),
    ("zsobol", BASE + " --sampler zsobol"),
    ("power + auto", BASE + " --heuristic power --lights auto"),
]


def render(scene, w, h, flags, seed, seconds, out):
    run(["render", os.path.join(ROOT, scene), "--time", str(seconds), "--seed", str(seed),
         "--threads", "2", "--width", str(w), "--height", str(h), "--quiet", "-o", out]
        + flags.split())
    img = read_exr(out)
    r, g, b = img.rgb()
    spp = img.attributes.get("paprsek.spp", "?")
    cpu = float(img.attributes.get("paprsek.cpu_seconds", "nan"))
    return [(r[i] + g[i] + b[i]) / 3.0 for i in range(len(r))], spp, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time", type=float, default=4.0, help="seconds per render")
    ap.add_argument("--out", default="", help="also write the table here (Markdown)")
    ap.add_argument("--scenes", default="", help="comma-separated subset of the scenes")
    ap.add_argument("--configs", default="", help="NAME=FLAGS;NAME=FLAGS instead of the list")
    ap.add_argument("--goal", action="store_true",
                    help="issue 32's goal form instead: no flags against the former defaults, "
                         "10 s, Veach's scene at 768 x 512 and the Cornell box at 512 x 512")
    a = ap.parse_args()
    if a.goal:
        from measure_survival import efficiency_table
        lines = efficiency_table([("assets/scenes/veach-mis.json", 768, 512),
                                  ("assets/scenes/cornell-box.json", 512, 512)], 10.0,
                                 tempfile.mkdtemp(prefix="defaults-goal-"),
                                 [("former defaults", BASE), ("no flags", "")])
        print("\n".join(lines))
        return
    scenes = SCENES
    if a.scenes:
        keep = a.scenes.split(",")
        scenes = [s for s in SCENES if any(s[0].endswith(k) for k in keep)]
    configs = CONFIGS
    if a.configs:
        configs = [tuple(c.split("=", 1)) for c in a.configs.split(";")]
    tmp = tempfile.mkdtemp(prefix="defaults-")
    rows = []
    start = time.time()
    for scene, w, h in scenes:
        renders = {}
        # Alternate the configurations seed by seed, so a change in the machine's load spreads
        # over all of them.
        for seed in (1, 2):
            for name, flags in configs:
                out = os.path.join(tmp, f"{len(rows)}-{name.replace(' ', '_')}-{seed}.exr")
                renders.setdefault(name, []).append(render(scene, w, h, flags, seed, a.time, out))
        n = w * h
        ref = [sum(renders[c][s][0][i] for c, _ in configs for s in (0, 1)) / (2 * len(configs))
               for i in range(n)]
        # Efficiency = 1 / (variance x CPU seconds): the workers' CPU time, not the wall clock,
        # so that other jobs on a shared machine do not decide the comparison.
        var = {}
        for name, _ in configs:
            (pa, sa, ca), (pb, sb, cb) = renders[name]
            v = two_seed_variance(pa, pb, ref)
            var[name] = (v, v * (ca + cb) / 2, sa)
        base = var[configs[0][0]][1]
        rows.append((scene, {k: (v[0], base / v[1] if v[1] > 0 else float("inf"), v[2])
                             for k, v in var.items()}))
        print(f"{scene}: " + ", ".join(f"{k} {base / v[1]:.2f}x" for k, v in var.items()),
              flush=True)
    lines = [f"Equal time ({a.time:g} s per render, 2 threads, seeds 1 and 2); each cell: the "
             "efficiency against `today` (1 / (relative variance x CPU seconds), relative to "
             "today's), the relative variance of one render and its spp. `python3 scripts/measure_defaults.py --time "
             f"{a.time:g}` ({time.time() - start:.0f} s).", "",
             "| scene | " + " | ".join(c for c, _ in configs) + " |",
             "|---|" + "---:|" * len(configs)]
    for scene, cells in rows:
        lines.append(f"| {os.path.basename(scene)} | " + " | ".join(
            f"{cells[c][1]:.2f}x ({cells[c][0]:.2e}, {cells[c][2]} spp)" for c, _ in configs)
            + " |")
    table = "\n".join(lines)
    print(table)
    if a.out:
        with open(a.out, "w") as f:
            f.write(table + "\n")


if __name__ == "__main__":
    main()
