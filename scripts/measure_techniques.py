#!/usr/bin/env python3
"""Measures the lecture's claims about its techniques with paprsek's own commands and writes
markdown tables to docs/measurements/:

  veach-mis.md     relMSE of bsdf / light / mis in each plate x light region of Veach's scene
                   (the lecture's figure 2) at equal spp and at equal time, and samples/s;
  many-lights.md   light selection all / uniform / power / heuristic / tree at equal time on
                   both many-lights scenes;
  environment.md   relMSE of env-sampling bsdf / map / mis on each surface of the figure 5-8
                   scenes at 300 spp, and samples/s.

usage: scripts/measure_techniques.py [--quick] [--rounds N] [veach] [lights] [env]
Renders go to out/measure/ (not committed). Run on an otherwise idle machine: the equal-time
comparisons and samples/s depend on it. --quick divides every sample count by 8 (a smoke run).
--rounds N (lights): every strategy N times, the rounds interleaved (each a different seed), and
each figure the median of its N, so that a load that comes and goes on a shared machine hits
all strategies alike.
"""
import json
import math
import os
import re
import subprocess
import sys
import time

from measure.common import loadavg, progress_figures, provenance
from pinhole import Pinhole

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPRSEK = os.environ.get("PAPRSEK", os.path.join(ROOT, "build", "app", "paprsek"))
OUT = os.path.join(ROOT, "out", "measure")
DOCS = os.path.join(ROOT, "docs", "measurements")
QUICK = "--quick" in sys.argv
ROUNDS = int(sys.argv[sys.argv.index("--rounds") + 1]) if "--rounds" in sys.argv else 1
# When this run started and the load then, for the reports' opening line.
STARTED, LOAD0 = time.strftime("%Y-%m-%d %H:%M", time.gmtime()), loadavg()


def spp(n):
    return max(4, n // 8) if QUICK else n


def run(args):
    t0 = time.time()
    p = subprocess.run([PAPRSEK] + args, cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"paprsek {' '.join(args)} failed:\n{p.stderr}")
    return p.stdout, p.stderr, time.time() - t0


def render(scene, out, flags):
    """Returns (seconds, Msamples/s, Mrays/s) from the render's final progress line."""
    _, err, _ = run(["render", scene, "-o", out] + flags)
    return progress_figures(err)


def reference(scene, out, n, flags):
    if not os.path.exists(out):
        run(["reference", scene, "--spp", str(n), "--seed", "1000", "-o", out] + flags)


def compare_regions(img, ref, regions):
    out, _, _ = run(["compare", img, ref, "--regions", regions])
    rows = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 5 and parts[0] in REGION_NAMES:
            rows[parts[0]] = float(parts[3])
    total = float(re.search(r"relMSE\s+([0-9.e+-]+)", out).group(1))
    return rows, total


REGION_NAMES = set()


def mean_se(xs):
    """'m +- se': the mean and its standard error (the rounds' ratios scatter with the seeds: three
    rounds' median of the rooms was 10x where nine gave 8.9x)."""
    m = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))
    return f"{m:.2f} +- {sd / math.sqrt(len(xs)):.2f}"


def fmt(x):
    return f"{x:.3g}"


def best_marks(values):
    b = min(values)
    return [f"**{fmt(v)}**" if v == b else fmt(v) for v in values]


def veach():
    scene = "assets/scenes/veach-mis.json"
    # Direct light only (max depth 1), as in the lecture's figure 2: the plates then reflect the
    # lights alone, and what is measured is the direct-lighting estimator.
    res = ["--width", "384", "--height", "256", "--max-depth", "1"]
    ref = os.path.join(OUT, "veach-ref.exr")
    reference(scene, ref, spp(8192), res)
    regions = "assets/regions/veach-mis.json"
    names = [r["name"] for r in json.load(open(os.path.join(ROOT, regions)))["regions"]]
    REGION_NAMES.update(names)
    n = spp(64)
    modes = ["bsdf", "light", "mis"]
    eq_spp, eq_time, speed = {}, {}, {}
    for i, m in enumerate(modes):
        img = os.path.join(OUT, f"veach-{m}-{n}spp.exr")
        secs, msps, mrps = render(scene, img, res + ["--spp", str(n), "--direct", m, "--seed", str(i + 1)])
        speed[m] = (secs, msps, mrps)
        eq_spp[m] = compare_regions(img, ref, regions)
    t = speed["mis"][0]
    for i, m in enumerate(modes):
        img = os.path.join(OUT, f"veach-{m}-{t:.1f}s.exr")
        render(scene, img, res + ["--time", f"{t:.2f}", "--direct", m, "--seed", str(i + 11)])
        eq_time[m] = compare_regions(img, ref, regions)
    # Results first, then how they were measured.
    method = [
        f"384 x 256, direct light only (`--max-depth 1`, as in the figure), reference {spp(8192)}",
        f"spp (MIS); renders at {n} spp each and at the time",
        f"MIS took for {n} spp ({t:.1f} s); relMSE (tev's definition) inside each of the 16",
        "regions of `assets/regions/veach-mis.json` (plate 1 is the roughest, alpha 0.09; plate 4",
        "the sharpest, alpha 0.0025; light 1 is the smallest, r = 0.033; light 4 the largest,",
        "r = 0.9). Bold: the best of the three. Produced by `scripts/measure_techniques.py veach`.",
    ]
    lines = [
        "# Veach MIS: direct-lighting techniques per plate x light region",
        "",
        "## Results",
        "",
        provenance("python3 scripts/measure_techniques.py veach", STARTED, LOAD0),
        "",
        "| region | bsdf (equal spp) | light | mis | bsdf (equal time) | light | mis |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in names:
        a = best_marks([eq_spp[m][0][r] for m in modes])
        b = best_marks([eq_time[m][0][r] for m in modes])
        lines.append(f"| {r} | " + " | ".join(a + b) + " |")
    a = best_marks([eq_spp[m][1] for m in modes])
    b = best_marks([eq_time[m][1] for m in modes])
    lines.append("| whole image | " + " | ".join(a + b) + " |")
    lines += ["", "| mode | seconds for %d spp | Msamples/s | Mrays/s |" % n, "|---|---|---|---|"]
    for m in modes:
        s = speed[m]
        lines.append(f"| {m} | {s[0]:.2f} | {s[1]:.2f} | {s[2]:.2f} |")
    write("veach-mis.md", lines + ["", "## Method", ""] + method)


LIGHT_SCENES = [
    # name, description, resolution, reference spp
    # many-lights.json at 65536 spp: the 4096-spp reference's own noise (relMSE 1.0e-4,
    # estimated against this one) was a fifth of tree's measured relMSE at 10 s and 8 % of
    # power's, so tree / power read 2.6x where three rounds against this one gave 2.8-2.9x.
    ("many-lights", "72 lights whose powers span five orders of magnitude", (320, 200), 65536),
    # The rooms at 16384 spp: tree's error at 10 s is about 1/300 of a sample's, and a 4096-spp
    # reference's own noise added about 6 % to it (to power's, nine times larger, under 1 %).
    ("many-lights-rooms", "11,200 emitters in eight rooms, almost all occluded or far", (160, 100), 16384),
    # Four lights over four glossy plates: where the tree's GGX lobe weighs most.
    ("veach-mis", "four lights of four sizes over four glossy plates (full path tracing)", (384, 256), 4096),
]
# label: flags. `tree` weighs GGX receivers by their lobe (the default); `tree-cosine` by the
# cosine alone, as before 2026-12-22.
LIGHT_STRATEGIES = {
    "all": ["--lights", "all"],
    "uniform": ["--lights", "uniform"],
    "power": ["--lights", "power"],
    "heuristic": ["--lights", "heuristic"],
    "tree": ["--lights", "tree"],
    "tree-cosine": ["--lights", "tree", "--tree-importance", "cosine"],
}


def lights():
    t = 10.0 if not QUICK else 2.0
    # The results, then the notes kept below the marker: the conclusion, and the method (what
    # the strategies are, the rounds and seeds, the references).
    lines = [
        "# Many lights: light-selection strategies at equal time",
        "",
        "## Results",
        "",
        provenance(f"python3 scripts/measure_techniques.py{f' --rounds {ROUNDS}' if ROUNDS > 1 else ''} lights",
                   STARTED, LOAD0),
        f"MIS, 2 threads, {t:.0f} s each. Scenes: `scripts/make_many_lights_scene.py`; how they were "
        "measured: [Method](#method).",
        "",
    ]
    for name, desc, (w, h), nref in LIGHT_SCENES:
        scene = f"assets/scenes/{name}.json"
        res = ["--width", str(w), "--height", str(h), "--threads", "2"]
        ref = os.path.join(OUT, f"{name}-ref.exr")
        reference(scene, ref, spp(nref), res + ["--lights", "tree"])
        runs = {ls: [] for ls in LIGHT_STRATEGIES}
        for rnd in range(ROUNDS):
            for i, ls in enumerate(LIGHT_STRATEGIES):
                img = os.path.join(OUT, f"{name}-{ls}.exr")
                # The first five keep the seeds of the runs before `tree-cosine` was added.
                seed = i + 1 + 5 * rnd if i < 5 else 101 + rnd
                secs, msps, mrps = render(scene, img, res + ["--time", str(t), "--seed", str(seed)] + LIGHT_STRATEGIES[ls])
                out, _, _ = run(["compare", img, ref])
                rel = float(re.search(r"relMSE\s+([0-9.e+-]+)", out).group(1))
                got = int(re.search(r"\((\d+) spp\)", out).group(1))
                runs[ls].append((got, secs, msps, mrps, rel, 1.0 / (rel * secs)))
        rows = []
        for ls in LIGHT_STRATEGIES:
            # Each column's median over the rounds (the efficiency's own median, not recomputed).
            cols = [sorted(c)[len(c) // 2] for c in zip(*runs[ls])]
            rows.append((ls, *cols))
        # Against power: per round (runs close in time), then the median of the rounds.
        vs = {ls: sorted(a[5] / b[5] for a, b in zip(runs[ls], runs["power"])) for ls in LIGHT_STRATEGIES}
        ratios = vs["tree"]
        lines += [
            f"### `{name}.json`: {desc}",
            "",
            f"{w} x {h}; reference {spp(nref)} spp."
            + (f" Medians of {ROUNDS} interleaved rounds (`vs power`: the median of the rounds' ratios);"
               f" tree / power efficiency per round: {', '.join(f'{x:.2f}' for x in ratios)}"
               f" (mean {mean_se(ratios)})." if ROUNDS > 1 else ""),
            "",
            "| lights | spp | seconds | Msamples/s | Mrays/s | relMSE | efficiency | vs power |",
            "|---|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for r in rows:
            v = vs[r[0]][len(vs[r[0]]) // 2]
            lines.append(f"| {r[0]} | {r[1]} | {r[2]:.1f} | {r[3]:.2f} | {r[4]:.2f} | {fmt(r[5])} | {fmt(r[6])} | {v:.2f} |")
        lines.append("")
    # The notes below the marker (build time, memory, one-light cost, the default) are kept.
    path = os.path.join(DOCS, "many-lights.md")
    marker = "<!-- notes: kept by measure_techniques.py -->"
    if os.path.exists(path):
        text = open(path).read()
        if marker in text:
            lines += text[text.index(marker):].rstrip("\n").split("\n")
    write("many-lights.md", lines)


def env_regions():
    """Boxes inscribed in the four spheres and a patch of ground, for the env scenes' camera."""
    cam = Pinhole([0, 2.4, 9.5], [0, 0.8, 0], 30.0, 640, 320)  # assets/scenes/env-*.json
    proj, r, u = cam.project, cam.right, cam.up
    regions = []
    for i, name in enumerate(["diffuse", "glossy_rough", "glossy_medium", "glossy_sharp"]):
        c = [-3.3 + 2.2 * i, 1.0, 0.0]
        a = proj([c[j] - 0.6 * r[j] - 0.6 * u[j] for j in range(3)])
        b = proj([c[j] + 0.6 * r[j] + 0.6 * u[j] for j in range(3)])
        regions.append({"name": name, "box": [round(min(a[0], b[0]), 4), round(min(a[1], b[1]), 4),
                                              round(max(a[0], b[0]), 4), round(max(a[1], b[1]), 4)]})
    g0, g1 = proj([-2, 0, 3]), proj([2, 0, 1.8])
    regions.append({"name": "ground", "box": [round(g0[0], 4), round(g1[1], 4), round(g1[0], 4), round(g0[1], 4)]})
    path = os.path.join(OUT, "env-regions.json")
    json.dump({"regions": regions}, open(path, "w"), indent=1)
    REGION_NAMES.update(r["name"] for r in regions)
    return path, [r["name"] for r in regions]


def env():
    regions, names = env_regions()
    res = ["--width", "320", "--height", "160", "--max-depth", "1"]  # direct light, as in the figures
    modes = ["bsdf", "map", "mis"]
    # Results first, then how they were measured.
    method = [
        f"The figure 5-8 scenes (`assets/scenes/env-*.json`: a diffuse sphere, GGX spheres of",
        "alpha 0.3, 0.1 and 0.02, a diffuse ground) at 320 x 160, direct light only (`--max-depth 1`),",
        "300 spp per technique, against a",
        f"reference of {spp(4096)} spp (MIS); relMSE inside each surface's region. Bold: the best.",
        "Produced by `scripts/measure_techniques.py env`.",
    ]
    lines = [
        "# Environment maps: BSDF vs map importance sampling vs MIS (lecture figures 5-8)",
        "",
        "## Results",
        "",
        provenance("python3 scripts/measure_techniques.py env", STARTED, LOAD0),
        "",
    ]
    for e in ["studio", "courtyard", "city"]:
        scene = f"assets/scenes/env-{e}.json"
        ref = os.path.join(OUT, f"env-{e}-ref.exr")
        reference(scene, ref, spp(4096), res)
        results, speed = {}, {}
        for i, m in enumerate(modes):
            img = os.path.join(OUT, f"env-{e}-{m}.exr")
            speed[m] = render(scene, img, res + ["--spp", str(spp(300)), "--env-sampling", m, "--seed", str(i + 1)])
            results[m] = compare_regions(img, ref, regions)
        lines += [f"### {e}", "", "| surface | bsdf | map | mis | mis / best |", "|---|---|---|---|---|"]
        for r in names + ["whole image"]:
            vals = [results[m][0][r] if r in results[m][0] else results[m][1] for m in modes]
            lines.append(f"| {r} | " + " | ".join(best_marks(vals)) + f" | {vals[2] / min(vals):.2f} |")
        lines += ["", "| technique | seconds | Msamples/s | Mrays/s |", "|---|---|---|---|"]
        for m in modes:
            s = speed[m]
            lines.append(f"| {m} | {s[0]:.2f} | {s[1]:.2f} | {s[2]:.2f} |")
        lines.append("")
    write("environment.md", lines + ["## Method", ""] + method)


def write(name, lines):
    os.makedirs(DOCS, exist_ok=True)
    with open(os.path.join(DOCS, name), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", os.path.join("docs", "measurements", name))


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    args = sys.argv[1:]
    if "--rounds" in args:
        del args[args.index("--rounds") : args.index("--rounds") + 2]
    which = [a for a in args if not a.startswith("--")] or ["veach", "lights", "env"]
    for w in which:
        {"veach": veach, "lights": lights, "env": env}[w]()
