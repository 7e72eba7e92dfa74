"""The samplers' measurement (scripts/measure_samplers.py, which writes the report from these
figures with samplers_doc.py), section by section:

  1. convergence()    relMSE of each sampler against a long reference at four sample counts on
                      six scene configurations, and the log-log slope;
  2. speeds()         samples/s on the Cornell box at 512 x 512, alternating rounds;
  4. light_sampling() --light-sampling area / solid-angle / auto (or the reason it is skipped);
  5. images()         1, 2 and 4 spp images of each sampler, their error images and statistics;
  6. roulette()       where Russian roulette starts, against relMSE and instructions per sample;
  7. over_seeds()     the expected relMSE: the mean over many seeds of one small image.
(Section 3 is computed from 1 and 2 in the report.) Renders go to out/measure/samplers/; the
references are cached there and reused. `--quick` on the command line divides every sample
count by 8 (a smoke run)."""
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

from measure.common import LAST_CPU, PAPRSEK, ROOT, fit, fmt, progress_figures, run, try_run
from measure.png import png_grid, png_read
from pinhole import Pinhole

OUT = os.path.join(ROOT, "out", "measure", "samplers")
DOCS = os.path.join(ROOT, "docs", "measurements")
IMAGES = os.path.join(DOCS, "sampling")
QUICK = "--quick" in sys.argv
THREADS = ["--threads", "2"]
REF_SEED = 7777
SAMPLERS = ["independent", "sobol", "zsobol", "correlated"]
SPPS = [16, 64, 256, 1024]
CORNELL = "assets/scenes/cornell-box.json"

# key, description, scene, width, height, extra flags, reference spp. A quarter of the pixels of
# the suggested resolutions, so that the references and all renders fit the time budget.
CONFIGS = [
    ("cornell", "Cornell box, path tracing", CORNELL, 128, 128, [], 8192),
    ("cornell-rr1", "Cornell box, path tracing, `--rr-start 1` (roulette from the first hit: the "
     "lecture's, and the default before)", CORNELL, 128, 128, ["--rr-start", "1"], 8192),
    ("cornell-direct", "Cornell box, direct only (`--max-depth 1`)", CORNELL, 128, 128,
     ["--max-depth", "1"], 16384),
    ("veach", "Veach MIS (scene defaults)", "assets/scenes/veach-mis.json", 192, 128, [], 8192),
    ("env", "env-courtyard", "assets/scenes/env-courtyard.json", 160, 80, [], 8192),
    ("many", "many-lights", "assets/scenes/many-lights.json", 160, 100, [], 8192),
]


def spp(n):
    return max(1, n // 8) if QUICK else n


def render(scene, out, flags):
    """Returns (seconds, Msamples/s) from the render's final progress line."""
    _, err, _ = run(["render", scene, "-o", out] + THREADS + flags)
    seconds, msps, _ = progress_figures(err)
    return seconds, msps


def reference(scene, out, n, flags):
    """A sobol reference, rendered once: written under a temporary name, renamed when done."""
    part = out[:-4] + "-partial.exr"
    t0 = time.time()
    # Another run rendering this reference (its checkpoints keep the file fresh): wait for it.
    while not os.path.exists(out) and os.path.exists(part) and time.time() - os.path.getmtime(part) < 900:
        time.sleep(5)
    if os.path.exists(out):
        return False
    run(["reference", scene, "--spp", str(n), "--sampler", "sobol", "--seed", str(REF_SEED),
         "--checkpoint", str(max(1, n // 4)), "--quiet", "-o", part] + THREADS + flags, "references")
    os.replace(part, out)
    with open(out[:-4] + ".seconds", "w") as f:  # its wall time, for the doc
        f.write(f"{time.time() - t0:.0f}\n")
    if os.path.exists(part[:-4] + ".png"):
        os.replace(part[:-4] + ".png", out[:-4] + ".png")
    return True


def compare(img, ref, extra=()):
    """relMSE, the reference-noise relMSE and its share (%), and region relMSEs."""
    out, _, _ = run(["compare", img, ref] + list(extra), "compares")
    rel = float(re.search(r"^relMSE\s+([0-9.eE+-]+)", out, re.M).group(1))
    mse = float(re.search(r"^MSE\s+([0-9.eE+-]+)", out, re.M).group(1))
    m = re.search(r"reference noise: relMSE ([0-9.eE+-]+) \(([0-9.]+)% of the measured[;)]", out)
    noise = (float(m.group(1)), float(m.group(2))) if m else (float("nan"), float("nan"))
    regions = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 5 and parts[0] in REGION_NAMES:
            regions[parts[0]] = float(parts[3])
    return {"relmse": rel, "mse": mse, "noise": noise, "regions": regions}


REGION_NAMES = set()


def merge(parts, out):
    run(["merge"] + parts + ["-o", out], "merges")


REF_KEY = {"cornell-rr1": "cornell"}  # the same expectation: one reference


def ref_path(key, w, h, n):
    return os.path.join(OUT, f"ref-{REF_KEY.get(key, key)}-{w}x{h}-{n}.exr")



def convergence():
    """Section 1: relMSE per sampler x spp per configuration; seconds and Msamples/s per sampler."""
    results = {}
    for ci, (key, desc, scene, w, h, flags, nref) in enumerate(CONFIGS):
        res = ["--width", str(w), "--height", str(h)] + flags
        ref = ref_path(key, w, h, spp(nref))
        t0 = time.time()
        fresh = reference(scene, ref, spp(nref), res)
        ref_secs = time.time() - t0 if fresh else None
        counts = [spp(n) for n in SPPS]
        per = {}
        for si, s in enumerate(SAMPLERS):
            seed = ["--seed", str(100 + 10 * ci + si)]
            imgs, secs = [], 0.0
            if s == "zsobol":
                # zsobol lays its pattern out for --sampler-spp: one render per count.
                for n in counts:
                    img = os.path.join(OUT, f"{key}-{s}-{n}.exr")
                    t, _ = render(scene, img, res + seed + ["--sampler", s, "--spp", str(n),
                                                            "--sampler-spp", str(n)])
                    imgs.append(img)
                    secs_last, n_last = t, n
                speed = w * h * n_last / secs_last / 1e6
            else:
                # Disjoint sample ranges [0,16) [16,64) [64,256) [256,1024) merged into each
                # prefix: exactly the 16-, 64-, 256- and 1024-spp renders of this seed.
                parts, first = [], 0
                for n in counts:
                    part = os.path.join(OUT, f"{key}-{s}-part{first}-{n}.exr")
                    t, _ = render(scene, part, res + seed + ["--sampler", s, "--spp", str(n - first),
                                                             "--first-sample", str(first)])
                    secs += t
                    parts.append(part)
                    first = n
                    img = os.path.join(OUT, f"{key}-{s}-{n}.exr")
                    if len(parts) == 1:
                        img = part
                    else:
                        merge(parts, img)
                    imgs.append(img)
                speed = w * h * counts[-1] / secs / 1e6
            cmp = [compare(img, ref) for img in imgs]
            rel = [c["relmse"] for c in cmp]
            a, b = fit(counts, rel)
            per[s] = {"rel": rel, "fit": (a, b), "speed": speed, "noise": [c["noise"] for c in cmp]}
            print(f"{key:15s} {s:12s} " + " ".join(fmt(r) for r in rel) + f"  slope {b:.2f}"
                  f"  {speed:.2f} Ms/s", flush=True)
        results[key] = {"per": per, "ref": ref, "ref_secs": ref_secs, "nref": spp(nref), "desc": desc,
                        "res": (w, h)}
    return results


SPEED_ROUNDS = 5


def speeds():
    """Section 2: Msamples/s on the Cornell box at its own 512 x 512, median of 5 alternating runs."""
    n = spp(64)
    got = {s: [] for s in SAMPLERS}
    for r in range(SPEED_ROUNDS):
        for s in SAMPLERS:
            img = os.path.join(OUT, f"speed-{s}-{r}.exr")
            flags = ["--sampler", s, "--spp", str(n), "--seed", str(r + 1)]
            if s == "zsobol":
                flags += ["--sampler-spp", str(n)]
            t, msps = render(CORNELL, img, flags)
            # Samples per CPU second (the whole process: scene load included), which the other
            # jobs on the machine affect less than the wall-clock figure.
            got[s].append((t, msps, 512 * 512 * n / LAST_CPU[0] / 1e6))
    mid = len(got[SAMPLERS[0]]) // 2
    med = {s: sorted(v[1] for v in got[s])[mid] for s in SAMPLERS}
    cpu = {s: sorted(v[2] for v in got[s])[mid] for s in SAMPLERS}
    return got, med, n, cpu


ROULETTE_SCENES = [("cornell", CORNELL), ("veach", "assets/scenes/veach-mis.json"),
                   ("env", "assets/scenes/env-courtyard.json"), ("many", "assets/scenes/many-lights.json")]


def instructions_per_sample(scene, w, h, flags):
    """Instructions of the render workers per sample (callgrind, 1 thread, 4 spp), or None."""
    if not shutil.which("valgrind"):
        return None
    out = os.path.join(OUT, "callgrind.out")
    p = subprocess.run(["valgrind", "--tool=callgrind", "--toggle-collect=*workerLoop*",
                        f"--callgrind-out-file={out}", PAPRSEK, "render", scene, "--width", str(w),
                        "--height", str(h), "--spp", "4", "--threads", "1", "--quiet", "--seed", "5",
                        "-o", os.path.join(OUT, "callgrind.exr")] + flags,
                       cwd=ROOT, capture_output=True, text=True)
    m = re.search(r"Collected : ([0-9]+)", p.stderr)
    return int(m.group(1)) / (w * h * 4) if m else None


def roulette(conv):
    """Section 6: where Russian roulette starts (--rr-start 1 to 5) against relMSE and cost."""
    rows = []
    for key, scene in ROULETTE_SCENES:
        w, h = conv[key]["res"]
        for st in [1, 2, 3, 4, 5]:
            flags = ["--width", str(w), "--height", str(h), "--rr-start", str(st)]
            rel = []
            for seed in [21, 22]:
                img = os.path.join(OUT, f"rr-{key}-{st}-{seed}.exr")
                render(scene, img, flags + ["--spp", str(spp(64)), "--seed", str(seed)])
                rel.append(compare(img, conv[key]["ref"])["relmse"])
            ins = instructions_per_sample(scene, w, h, flags)
            rows.append((key, st, sum(rel) / len(rel), ins))
            print(f"roulette {key} rr-start {st}: relMSE {fmt(rows[-1][2])} instructions/sample {ins}",
                  flush=True)
    return {"rows": rows, "n": spp(64)}


SEEDS_RES, SEEDS_N = (32, 32), 256


SEEDS_RES, SEEDS_N = (32, 32), 256


def over_seeds():
    """Section 7: the expected relMSE of each sampler, the mean over many seeds of one small image
    (Cornell box path tracing at 64 spp), with its standard error."""
    w, h = SEEDS_RES
    res = ["--width", str(w), "--height", str(h)]
    ref = ref_path("cornell", w, h, spp(16384))
    reference(CORNELL, ref, spp(16384), res)
    n = SEEDS_N if not QUICK else 16
    got = {}
    for s in SAMPLERS:
        rel = []
        for k in range(n):
            img = os.path.join(OUT, f"seeds-{s}.exr")
            flags = res + ["--sampler", s, "--spp", str(spp(64)), "--seed", str(1000 + k)]
            if s == "zsobol":
                flags += ["--sampler-spp", str(spp(64))]
            render(CORNELL, img, flags)
            rel.append(compare(img, ref)["relmse"])
        mean = sum(rel) / n
        se = math.sqrt(sum((r - mean) ** 2 for r in rel) / (n - 1) / n)
        got[s] = (mean, se)
        print(f"over {n} seeds: {s} relMSE {fmt(mean)} +- {fmt(se)}", flush=True)
    return {"got": got, "n": n, "res": SEEDS_RES, "spp": spp(64), "ref": ref}


def ratio_se(a, b):
    """a / b and its standard error (independent estimates, first order)."""
    (ma, sa), (mb, sb) = a, b
    r = ma / mb
    return r, r * math.sqrt((sa / ma) ** 2 + (sb / mb) ** 2)


def ceiling_region(w, h):
    """The image box around the light: the ceiling from 100 units in front of the light to the
    back wall, 100 units either side of the light, and the top 100 units of the back wall."""
    cam = Pinhole([278.0, 273.0, -800.0], [278.0, 273.0, -799.0], 39.30764811610662, w, h)
    pts = [cam.project(p) for p in ([113.0, 548.8, 127.0], [443.0, 548.8, 127.0],
                                    [113.0, 448.8, 559.2], [443.0, 448.8, 559.2])]
    x0, x1 = min(p[0] for p in pts), max(p[0] for p in pts)
    y0, y1 = min(p[1] for p in pts), max(p[1] for p in pts)
    box = [round(x0, 4), round(y0, 4), round(x1, 4), round(y1, 4)]
    path = os.path.join(OUT, "cornell-ceiling-region.json")
    json.dump({"regions": [{"name": "ceiling", "box": box}]}, open(path, "w"), indent=1)
    REGION_NAMES.add("ceiling")
    pix = [int(round(box[0] * w)), int(round(box[1] * h)), int(round(box[2] * w)), int(round(box[3] * h))]
    return path, box, pix


def light_sampling(conv):
    """Section 4, or the reason it is skipped."""
    probe = os.path.join(OUT, "light-probe-solid-angle.exr")
    rc, err = try_run(["render", CORNELL, "--width", "64", "--height", "64", "--spp", "4", "--seed", "1",
                       "--light-sampling", "solid-angle", "--quiet", "-o", probe] + THREADS)
    if rc != 0:
        return {"skip": "`paprsek render --light-sampling solid-angle` failed in this binary: "
                        + (err.strip().splitlines() or ["(no message)"])[-1]}
    area = os.path.join(OUT, "light-probe-area.exr")
    run(["render", CORNELL, "--width", "64", "--height", "64", "--spp", "4", "--seed", "1",
         "--light-sampling", "area", "--quiet", "-o", area] + THREADS)
    if compare(probe, area)["mse"] == 0.0:
        return {"skip": "`--light-sampling` is accepted by this binary, but a 64 x 64, 4 spp render "
                        "with `solid-angle` is identical to one with `area` (same seed: MSE 0 "
                        "between them); the integrator does not use the setting yet, so there is "
                        "nothing to measure."}
    w, h = CONFIGS[0][3], CONFIGS[0][4]
    regions, box, pix = ceiling_region(w, h)
    n = spp(64)
    rows = []
    for key in ["cornell-direct", "cornell"]:
        flags = ["--width", str(w), "--height", str(h)] + (["--max-depth", "1"] if key == "cornell-direct" else [])
        for s in ["sobol", "independent"]:
            for li, ls in enumerate(["area", "solid-angle", "auto"]):
                img = os.path.join(OUT, f"light-{key}-{s}-{ls}.exr")
                t, msps = render(CORNELL, img, flags + ["--sampler", s, "--spp", str(n), "--seed",
                                                        str(300 + li), "--light-sampling", ls])
                c = compare(img, conv[key]["ref"], ["--regions", regions])
                rows.append((key, s, ls, c["relmse"], c["regions"]["ceiling"], msps))
    # A large emitter close to a surface: a 1 x 1 emitting square 0.1 above a diffuse floor,
    # seen from above at an angle; direct light only, where solid-angle sampling matters most.
    scene = large_emitter_scene()
    ref = os.path.join(OUT, "large-emitter-ref.exr")
    lw, lh, ln = 128, 96, spp(8192)
    reference(scene, ref, ln, ["--width", str(lw), "--height", str(lh), "--max-depth", "1"])
    for s in ["sobol", "independent"]:
        for li, ls in enumerate(["area", "solid-angle", "auto"]):
            img = os.path.join(OUT, f"light-large-{s}-{ls}.exr")
            t, msps = render(scene, img, ["--width", str(lw), "--height", str(lh), "--max-depth", "1",
                                          "--sampler", s, "--spp", str(n), "--seed", str(400 + li),
                                          "--light-sampling", ls])
            c = compare(img, ref)
            rows.append(("large-emitter", s, ls, c["relmse"], None, msps))
    return {"rows": rows, "box": box, "pix": pix, "n": n, "res": (w, h), "large": (lw, lh, ln)}


def large_emitter_scene():
    path = os.path.join(OUT, "large-emitter.json")
    scene = {
        "camera": {"eye": [0.0, 2.2, -2.6], "look_at": [0.0, 0.0, 0.0], "up": [0.0, 1.0, 0.0],
                   "vfov": 40.0, "width": 128, "height": 96},
        "background": [0.0, 0.0, 0.0],
        "materials": [{"name": "white", "type": "lambert", "albedo": [0.8, 0.8, 0.8]},
                      {"name": "lamp", "type": "emitter", "emission": [4.0, 4.0, 4.0]}],
        "shapes": [
            {"type": "quad", "material": "white",
             "vertices": [[-3, 0, -3], [-3, 0, 3], [3, 0, 3], [3, 0, -3]]},
            # Wound so that its front (the emitting side) faces down, towards the floor.
            {"type": "quad", "material": "lamp",
             "vertices": [[-0.5, 0.1, -0.5], [0.5, 0.1, -0.5], [0.5, 0.1, 0.5], [-0.5, 0.1, 0.5]]},
        ],
    }
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
    return path


def images():
    """Section 5: 1, 2, 4 spp at 256 x 256 per sampler, and error images at 4 spp."""
    os.makedirs(IMAGES, exist_ok=True)
    res = ["--width", "256", "--height", "256"]
    ref = ref_path("cornell", 256, 256, spp(1024))
    reference(CORNELL, ref, spp(1024), res)
    grid, errs, err4, structure = [], [], {}, {}
    have_error_png = "--error-png" in open(os.path.join(ROOT, "app", "cli", "compare_command.cpp")).read()
    for n in [1, 2, 4]:
        row = []
        for s in SAMPLERS:
            img = os.path.join(OUT, f"img-{s}-{n}spp.exr")
            flags = ["--sampler", s, "--spp", str(n), "--seed", "5"]
            if s == "zsobol":
                flags += ["--sampler-spp", str(n)]
            render(CORNELL, img, res + flags)
            row.append(img[:-4] + ".png")
            # A second seed: the difference of the two has the error's spatial structure (twice
            # its variance) without the reference and without the PNG tone curve's bias.
            img2 = os.path.join(OUT, f"img-{s}-{n}spp-seed6.exr")
            render(CORNELL, img2, res + [f if f != "5" else "6" for f in flags])
            structure[(s, n)] = error_structure(img[:-4] + ".png", img2[:-4] + ".png")
            if n == 4:
                epng = os.path.join(OUT, f"err-{s}-4spp.png")
                extra = ["--error-png", epng] if have_error_png else []
                err4[s] = compare(img, ref, extra)["relmse"]
                if have_error_png:
                    errs.append(epng)
        grid.append(row)
    png_grid(os.path.join(IMAGES, "cornell-1-2-4spp.png"), grid)
    if errs:
        png_grid(os.path.join(IMAGES, "cornell-error-4spp.png"), [errs])
    return {"err4": err4, "error_png": bool(errs), "ref_n": spp(1024),
            "structure": {f"{s} {n}": v for (s, n), v in structure.items()}}


def error_structure(png_a, png_b, block=4):
    """Of the luminance difference of two 8-bit PNGs: the correlation between horizontal and
    vertical neighbours, and the variance of its means over block x block pixels times
    block^2 over its variance (both 0 and 1 for independent pixels; below: blue noise; above:
    clumps)."""
    def lum(path):
        w, h, rows = png_read(path)
        return w, h, [[0.2126 * r[3 * x] + 0.7152 * r[3 * x + 1] + 0.0722 * r[3 * x + 2] for x in range(w)]
                      for r in rows]
    w, h, a = lum(png_a)
    _, _, b = lum(png_b)
    e = [[a[y][x] - b[y][x] for x in range(w)] for y in range(h)]
    mu = sum(map(sum, e)) / (w * h)
    e = [[v - mu for v in r] for r in e]
    var = sum(v * v for r in e for v in r) / (w * h)
    pairs = (sum(e[y][x] * e[y][x + 1] for y in range(h) for x in range(w - 1))
             + sum(e[y][x] * e[y + 1][x] for y in range(h - 1) for x in range(w)))
    corr = pairs / ((h * (w - 1) + (h - 1) * w) * var)
    means = [sum(e[y][x] for y in range(by, by + block) for x in range(bx, bx + block)) / block ** 2
             for by in range(0, h - block + 1, block) for bx in range(0, w - block + 1, block)]
    return corr, block ** 2 * sum(v * v for v in means) / len(means) / var


# Written after looking at the images (they do not depend on --quick: 1, 2 and 4 spp, seed 5).
