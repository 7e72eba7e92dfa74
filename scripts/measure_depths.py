#!/usr/bin/env python3
"""Where sobol's gain over independent goes: the Cornell box by path depth and by where Russian
roulette starts (issue 12, the full-path-tracing goal). Writes docs/measurements/sampling-depth.md.

usage: scripts/measure_depths.py [--quick] [--doc-only]     (PAPRSEK=binary, default build/app/paprsek)

Each configuration: the mean relMSE over SEEDS seeds of a 64 x 64 image at 64 spp, independent and
sobol, against a 16384-spp sobol reference of the same configuration (fixed depths: a reference of
that depth; roulette: one reference of the full paths, which roulette does not change in
expectation). Renders and references go to out/measure/samplers/ (measure_samplers.py's folder).
"""
import json
import math
import os
import sys
import time

from measure import common
from measure import samplers as ms

RES = (64, 64)
SEEDS = 24 if not ms.QUICK else 4
SPP = ms.spp(64)
REF_SPP = ms.spp(16384)
# (name, flags, reference key): the fixed depths trace exactly N bounces (biased, but each has its
# own reference), the roulette rows are the product's estimator with --rr-start N.
CONFIGS = [
    ("direct light only (depth 1)", ["--survival", "max-depth", "--max-depth", "1"], "d1"),
    ("depth 2 (one indirect bounce)", ["--survival", "max-depth", "--max-depth", "2"], "d2"),
    ("depth 3", ["--survival", "max-depth", "--max-depth", "3"], "d3"),
    ("depth 5", ["--survival", "max-depth", "--max-depth", "5"], "d5"),
    ("full paths, roulette from vertex 1 (the lecture's)", ["--rr-start", "1"], "full"),
    ("full paths, roulette from vertex 3 (the default)", ["--rr-start", "3"], "full"),
    ("full paths, roulette from vertex 5", ["--rr-start", "5"], "full"),
]


def mean_se(xs):
    m = sum(xs) / len(xs)
    return m, math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1) / len(xs))


def measure():
    w, h = RES
    res = ["--width", str(w), "--height", str(h)]
    rows = []
    for name, flags, key in CONFIGS:
        ref = os.path.join(ms.OUT, f"ref-depth-{key}-{w}x{h}-{REF_SPP}.exr")
        ms.reference(ms.CORNELL, ref, REF_SPP, res + flags)
        got = {}
        for sampler in ["independent", "sobol"]:
            rel = []
            for k in range(SEEDS):
                img = os.path.join(ms.OUT, f"depth-{sampler}.exr")
                ms.render(ms.CORNELL, img, res + flags + ["--sampler", sampler, "--spp", str(SPP),
                                                         "--seed", str(100 + k)])
                rel.append(ms.compare(img, ref)["relmse"])
            got[sampler] = mean_se(rel)
        r, se = ms.ratio_se(got["independent"], got["sobol"])
        print(f"{name}: independent {ms.fmt(got['independent'][0])} sobol {ms.fmt(got['sobol'][0])} "
              f"ratio {r:.2f} +- {se:.2f}", flush=True)
        rows.append((name, got, r, se))
    return rows


def doc(rows, started, load0, load1, binary):
    w, h = RES
    g = {name: got for name, got, _, _ in rows}
    d1, d2 = g[CONFIGS[0][0]], g[CONFIGS[1][0]]
    # The one-bounce indirect light's error alone: depth 2's less depth 1's (the two parts are
    # independent estimates, so their squared errors add).
    ind1 = {s: d2[s][0] - d1[s][0] for s in d1}
    # Results (the table and what it says), then how they were measured.
    method = [f"Cornell box {w} x {h}, {SPP} spp, `--threads 2`. Each row: the mean relMSE over {SEEDS} "
              f"seeds (100...) with its standard error, against a {REF_SPP}-spp sobol reference of the "
              "same configuration (the fixed depths each have their own; the roulette rows share one of the "
              "full paths, which roulette does not change in expectation)."]
    lines = ["# Samplers by path depth: where sobol's gain goes", "", "## Results", "",
             f"Date: {started} (UTC). Machine: 2-core VM, load average {load0} at the start and {load1} "
             f"at the end. Binary built at {binary[0]} (HEAD {binary[1]}). Produced by "
             "`scripts/measure_depths.py`; see [sampling.md](sampling.md) for the samplers.", "",
             "| paths | independent | sobol | independent / sobol |", "|---|---|---|---|"]
    for name, got, r, se in rows:
        lines.append(f"| {name} | {ms.fmt(got['independent'][0])} +- {ms.fmt(got['independent'][1])} | "
                     f"{ms.fmt(got['sobol'][0])} +- {ms.fmt(got['sobol'][1])} | {r:.2f} +- {se:.2f} |")
    lines += ["", "Reading it:", "",
              f"- Direct light alone is a 2D integral per vertex (the light sample, paired with the "
              f"position in the pixel): sobol gains {rows[0][2]:.1f}x.",
              f"- The one-bounce indirect light (depth 2 less depth 1, taking their errors to add): independent "
              f"{ms.fmt(ind1['independent'])}, sobol {ms.fmt(ind1['sobol'])}, a gain of "
              f"{ind1['independent'] / ind1['sobol']:.1f}x. Its integrand is 4D (the direction leaving "
              "the first vertex and the light sample at the second, one 4D point of the pair) and "
              "discontinuous (the shadows of the boxes, the light's edge seen from the walls). Stratified "
              "sampling of a discontinuous integrand in s dimensions has variance O(N^(-1-1/s)) (Mitchell "
              "1996, \"Consequences of stratified sampling in graphics\"), and the 4D net of a pair "
              "stratifies it no better: in 4D the gain at 64 samples is at most "
              "of order 64^(1/4) = 2.8 over independent samples, times a constant.",
              "- Each further bounce adds dimensions whose pairs are padded against each other, and the "
              "gain falls towards that of the highest-dimensional part. Russian roulette adds a 1D "
              "decision per vertex whose noise (the survivors weighted by 1 / q) both samplers share; "
              "it is a larger part of sobol's smaller error, so starting it later helps sobol more. "
              "The roulette number is the third coordinate of the vertex's BSDF sample (sampler.h), "
              "so the survivors keep well-spread directions; measured by this script on 2026-12-21 "
              "before that change (a padded roulette number), sobol's relMSE was 0.00334 +- 2.1e-05 "
              "with roulette from vertex 1 (ratio 1.79), 0.00143 +- 1.0e-05 from vertex 3 and "
              "0.00119 +- 9.7e-06 from vertex 5: the change gains 10 % where roulette starts at the "
              "first vertex and nothing measurable where it starts later.",
              "- So the issue's goal of 3x with full path tracing is not one the sampler reaches on this "
              "scene with the default roulette: most of the error left is the indirect light's, whose "
              "dimension and discontinuities bound what a scrambled low-discrepancy sequence gains at "
              "64 spp. It is reached at lower resolutions, where the 2D, well-stratified variation "
              "within a pixel is a larger part of the error (3.3x at 32 x 32, section 7 of sampling.md), "
              "and falls at higher ones (2.2x at 128 x 128, section 1).", "",
              "## Method", ""] + method + [""]
    path = os.path.join(ms.DOCS, "sampling-depth.md")
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(lines))
    os.replace(path + ".tmp", path)
    print("wrote", path)


if __name__ == "__main__":
    os.makedirs(ms.OUT, exist_ok=True)
    started = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    load0, binary = common.loadavg(), common.binary_info()
    saved = os.path.join(ms.OUT, "depths-quick.json" if ms.QUICK else "depths.json")
    if "--doc-only" in sys.argv:  # the doc again from the saved figures, no rendering
        r = json.load(open(saved))
    else:
        r = {"rows": measure(), "started": started, "load0": load0, "binary": binary}
        r["load1"] = common.loadavg()
        json.dump(r, open(saved, "w"), indent=1)
    doc(r["rows"], r["started"], r["load0"], r["load1"], r["binary"])
