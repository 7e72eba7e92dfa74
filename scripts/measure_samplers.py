#!/usr/bin/env python3
"""Measures the samplers (issue 12 item 5) with paprsek's own commands and writes
docs/measurements/sampling.md and the images in docs/measurements/sampling/:

  1. relMSE of independent / sobol / zsobol / correlated against a long reference at 16, 64, 256
     and 1024 spp on five scene configurations, and the least-squares log-log slope;
  2. samples/s of each sampler on the Cornell box (512 x 512, 64 spp), median of 3 alternating runs;
  3. the time each sampler needs to reach independent's 1024-spp relMSE, relative to independent;
  4. --light-sampling area / solid-angle / auto on the Cornell box (skipped with a note when the
     binary rejects the flag or when it does not change the image);
  5. 1, 2 and 4 spp of the Cornell box under each sampler, and their error images at 4 spp.

usage: scripts/measure_samplers.py [--quick] [--doc-only | --light-only | --speed-only | --seeds-only]
Renders go to out/measure/samplers/ (not committed); references are cached there and reused.
--quick divides every sample count by 8 (a smoke run; its references are separate files).
--doc-only rewrites the doc from the figures the last run saved (out/measure/samplers/results.json);
--light-only measures section 4 (light sampling) again and rewrites the doc with the rest saved.
Run with the machine as quiet as possible: samples/s and the time ratios depend on it.
"""
import json
import math
import os
import re
import resource
import struct
import shutil
import subprocess
import sys
import time
import zlib

from measure_techniques import progress_figures
from pinhole import Pinhole

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPRSEK = os.environ.get("PAPRSEK", os.path.join(ROOT, "build", "app", "paprsek"))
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
# the issue's suggested resolutions, so that the references and all renders fit the time budget.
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

TIMES = {"references": 0.0, "renders": 0.0}


def spp(n):
    return max(1, n // 8) if QUICK else n


LAST_CPU = [0.0]  # CPU seconds (user + system) of the last paprsek run


def cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(args, kind="renders"):
    t0, c0 = time.time(), cpu_children()
    p = subprocess.run([PAPRSEK] + args, cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"paprsek {' '.join(args)} failed:\n{p.stderr}")
    dt = time.time() - t0
    LAST_CPU[0] = cpu_children() - c0
    TIMES[kind] = TIMES.get(kind, 0.0) + dt
    return p.stdout, p.stderr, dt


def try_run(args):
    p = subprocess.run([PAPRSEK] + args, cwd=ROOT, capture_output=True, text=True)
    return p.returncode, p.stderr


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


def fit(xs, ys):
    """Least-squares line through (log x, log y): (intercept, slope)."""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    b = sum((a - mx) * (c - my) for a, c in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)
    return my - b * mx, b


def fmt(x):
    return f"{x:.3g}"


# ---------------------------------------------------------------------------------------------
# PNG reading and writing (8-bit RGB, non-interlaced: what paprsek writes), for the image strips.

def png_read(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat = 8, b""
    while pos < len(data):
        n, typ = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if typ == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour == 2 and interlace == 0, path
        elif typ == b"IDAT":
            idat += body
    raw, stride, rows, prev, i = zlib.decompress(idat), 3 * w, [], bytearray(3 * w), 0
    for _ in range(h):
        f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - 3] if x >= 3 else 0
            b, c = prev[x], (prev[x - 3] if x >= 3 else 0)
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return w, h, rows


def png_write(path, w, h, rows):
    def chunk(t, b):
        return struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b) & 0xffffffff)
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def png_grid(path, grid, gap=4):
    """grid: rows of PNG paths (equal sizes), written side by side with white gaps."""
    imgs = [[png_read(p) for p in row] for row in grid]
    w, h = imgs[0][0][0], imgs[0][0][1]
    cols = len(grid[0])
    W, H = cols * w + (cols - 1) * gap, len(grid) * h + (len(grid) - 1) * gap
    white = bytearray(b"\xff" * 3 * gap)
    rows = []
    for r, row in enumerate(imgs):
        if r:
            rows += [bytearray(b"\xff" * 3 * W) for _ in range(gap)]
        for y in range(h):
            line = bytearray()
            for c, img in enumerate(row):
                line += (white if c else b"") + img[2][y]
            rows.append(line)
    png_write(path, W, H, rows)


# ---------------------------------------------------------------------------------------------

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
# Set when section 2 was measured again on its own (--speed-only): when, with which binary, load.
SPEED_INFO = None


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
OBSERVED = [
    "What the images show (looked at in full and as 64 x 64 crops of the back wall at 4x):",
    "",
    "- independent, sobol and zsobol: per-pixel speckle at 1, 2 and 4 spp, less of it at each step.",
    "  At the strip's size the three look alike. In the crops, sobol's and zsobol's speckle is a",
    "  little less dense than independent's at 4 spp; zsobol's bright pixels at 1 spp are spread",
    "  a little more evenly than sobol's (fewer adjacent pairs), which the neighbour",
    "  correlation above puts in numbers; the difference is not obvious to the eye at 1:1.",
    "- correlated: no per-pixel noise. The image is built from flat patches with straight, sharp",
    "  edges: bright wedges on the walls and ceiling and dark shadow-like areas, one set per",
    "  sample, because every pixel takes the same light points and bounce directions. At 1 spp the",
    "  edges of the blocks are stair-stepped (the same sub-pixel position in every pixel, no",
    "  anti-aliasing). Its error image is made of the same large sharp-edged areas of high and",
    "  low error; the other three error images are fine-grained.",
]


def doc(conv, spd, light, imgs, started, wall, load0, load1, binary, rstart=None):
    got, med, nspd, cpu = spd
    lines = [
        "# Samplers: independent, sobol, zsobol, correlated (issue 12 item 5)",
        "",
    ]
    if QUICK:
        lines += ["**Smoke run (`--quick`): every sample count divided by 8. Not the measurement.**", ""]
    lines += [
        f"Date: {started} (UTC). Machine: {machine()}, shared with other jobs, "
        f"{'busy' if max(float(load0.split()[0]), float(load1.split()[0])) > 2.5 else 'quiet'}: load average",
        f"(1 / 5 / 15 min) {load0} at the start and {load1} at the end, on 2 cores. Every render uses",
        "`--threads 2`" + ("; with the other jobs running, the renders got part of the 2 cores, and the "
                           "share changed during the run (see the spread of the runs in section 2)."
                           if max(float(load0.split()[0]), float(load1.split()[0])) > 2.5 else "."),
        f"Binary: {binary_name()} built at {binary[0]} (UTC)"
        + ("" if "rebuilt" in binary[0] else ", not rebuilt during the run") + " (`--version`",
        f"gives no commit id). The branch's HEAD at the start of the run was {binary[1]}; commits made after",
        f"the build: {built_after(binary[0].split(' (')[0])}.",
        "",
        "Rerun (from the repository root; references are cached in `out/measure/samplers/` and reused):",
        "",
        "    python3 scripts/measure_samplers.py",
        "",
        f"Total wall time of this run: {wall / 60:.1f} min (references rendered in this run:",
        f"{TIMES['references'] / 60:.1f} min; other renders {TIMES['renders'] / 60:.1f} min; merges and compares",
        f"{(TIMES.get('merges', 0) + TIMES.get('compares', 0)) / 60:.1f} min). The references were rendered once",
        "before (wall seconds, each on the 2 busy cores): " + ref_seconds(conv) + ".",
        "",
        "## 1. relMSE against spp",
        "",
        "relMSE (tev's definition, `paprsek compare`) of the whole image against a reference rendered",
        f"with `paprsek reference SCENE --spp N --sampler sobol --seed {REF_SEED}`; the measured renders use",
        "other seeds (one per scene and sampler). The 16-, 64-, 256- and 1024-spp images of independent,",
        "sobol and correlated are prefixes of one render: the sample ranges [0,16), [16,64), [64,256),",
        "[256,1024) rendered with `--first-sample` and combined with `paprsek merge`, which is exactly the",
        "render of the union. zsobol is rendered once per count with `--sampler-spp` equal to the count.",
        "Slope: least-squares fit of log relMSE against log spp over the four points.",
        "Resolutions are a quarter of the pixels of the issue's suggestion (so that the references",
        "fit the time budget on this machine): Cornell 128 x 128, Veach 192 x 128, env-courtyard",
        "160 x 80, many-lights 160 x 100.",
        "",
    ]
    counts = [spp(n) for n in SPPS]
    lines += ["| scene | sampler | " + " | ".join(f"{n} spp" for n in counts) + " | slope |",
              "|---|---|" + "---|" * len(counts) + "---|"]
    for key, r in conv.items():
        for s in SAMPLERS:
            p = r["per"][s]
            lines.append(f"| {key} | {s} | " + " | ".join(fmt(v) for v in p["rel"]) + f" | {p['fit'][1]:.2f} |")
    lines += ["", "Reference noise: `paprsek compare` estimates the relMSE the reference's own noise adds from",
              "its per-pixel sample variance, as if its samples were independent. For a sobol reference",
              "this overstates its noise (sobol's error falls faster than 1/N). Share of the measured",
              "relMSE of the sobol render at the largest count:", "",
              f"| scene | reference | resolution | reference noise relMSE (compare) | share of sobol {counts[-1]} spp "
              f"| share of independent {counts[-1]} spp | sobol fit at the reference's spp | its share of sobol {counts[-1]} spp |",
              "|---|---|---|---|---|---|---|---|"]
    for key, r in conv.items():
        ns, ni = r["per"]["sobol"]["noise"][-1], r["per"]["independent"]["noise"][-1]
        a, b = r["per"]["sobol"]["fit"]
        ext = math.exp(a + b * math.log(r["nref"]))
        lines.append(f"| {key} | {r['nref']} spp | {r['res'][0]} x {r['res'][1]} | {ns[0]:.3g} | {ns[1]:.1f} % "
                     f"| {ni[1]:.1f} % | {ext:.3g} | {100 * ext / r['per']['sobol']['rel'][-1]:.1f} % |")
    lines += ["", "The last two columns: the relMSE a sobol render of the reference's spp would have by the",
              "sobol fit above (extrapolated), an estimate of the reference's own error that does not assume",
              "independent samples. Both are added to every measured relMSE, so they flatten the measured",
              "slopes at the high counts."]
    nonmono = [f"{key} {s} ({', '.join(fmt(v) for v in r['per'][s]['rel'])})" for key, r in conv.items()
               for s in SAMPLERS if any(b >= a for a, b in zip(r["per"][s]["rel"], r["per"][s]["rel"][1:]))]
    lines += ["", "relMSE not falling at every step: " + ("; ".join(nonmono) if nonmono else "none") + "."]

    lines += ["", f"Ratios of relMSE at {counts[1]} and {counts[-1]} spp:", "",
              f"| scene | sobol / independent ({counts[1]}) | ({counts[-1]}) | zsobol / sobol ({counts[1]}) | ({counts[-1]}) "
              f"| correlated / independent ({counts[1]}) | ({counts[-1]}) |",
              "|---|---|---|---|---|---|---|"]
    ratios = {}
    for key, r in conv.items():
        p = r["per"]
        q = lambda a, b, i: p[a]["rel"][i] / p[b]["rel"][i]
        ratios[key] = {"si": [q("sobol", "independent", i) for i in range(4)],
                       "zs": [q("zsobol", "sobol", i) for i in range(4)],
                       "ci": [q("correlated", "independent", i) for i in range(4)]}
        rr = ratios[key]
        lines.append(f"| {key} | {rr['si'][1]:.3f} | {rr['si'][3]:.3f} | {rr['zs'][1]:.3f} | {rr['zs'][3]:.3f} "
                     f"| {rr['ci'][1]:.3f} | {rr['ci'][3]:.3f} |")

    nr = len(got["independent"])
    runs = " / ".join(str(i + 1) for i in range(nr))
    lines += ["", "## 2. Samples per second", "",
              f"Cornell box at its own 512 x 512, {nspd} spp, `--threads 2`; the four samplers run in turn, {nr}",
              "rounds. Wall clock: Msamples/s from each render's final progress line. CPU: samples over",
              "the process's user + system CPU seconds (scene load included), which the other jobs on",
              f"the machine change less than the wall-clock figure. Medians of the {nr}; the last column is the",
              "median of the rounds' own ratios (a round's renders ran minutes apart at most)."]
    if SPEED_INFO:
        lines += ["", f"Measured again on its own (`--speed-only`) at {SPEED_INFO['started']} (UTC), load average "
                  f"{SPEED_INFO['load0']} before and {SPEED_INFO['load1']} after, with the binary built at "
                  f"{SPEED_INFO['binary'][0]} (UTC; HEAD {SPEED_INFO['binary'][1]}), "
                  + ("the one of the other sections." if SPEED_INFO['binary'][0] == binary[0]
                     else "not the one of the other sections.")]
    lines += ["",
              f"| sampler | wall Msamples/s, runs {runs} | median | / independent "
              f"| Msamples per CPU s, runs {runs} | median | / independent | / independent, per round |",
              "|---|---|---|---|---|---|---|---|"]
    for s in SAMPLERS:
        v = [x[1] for x in got[s]]
        c = [x[2] for x in got[s]]
        per = sorted(a / b for a, b in zip(c, [x[2] for x in got["independent"]]))
        lines.append(f"| {s} | {' / '.join(f'{x:.2f}' for x in v)} | {med[s]:.3f} | {med[s] / med['independent']:.3f} "
                     f"| {' / '.join(f'{x:.3f}' for x in c)} | {cpu[s]:.3f} | {cpu[s] / cpu['independent']:.3f} "
                     f"| {per[len(per) // 2]:.3f} |")

    lines += ["", "## 3. Time to independent's error", "",
              f"From each sampler's fit in section 1: the spp at which it reaches the relMSE of independent's fit",
              f"at {counts[-1]} spp, and that spp divided by its samples/s, relative to independent. Samples/s:",
              "for the Cornell box rows, the medians of section 2 (512 x 512, per CPU second and wall clock) and the",
              "speed of the convergence renders themselves (all their samples over all their seconds, one run",
              "each, on the busy machine); for the other scenes the latter only. spp outside",
              f"[{counts[0]}, {counts[-1]}] are extrapolated along the fit (marked *).", "",
              "| scene | speeds from | " + " | ".join(f"{s}: spp, time ratio" for s in SAMPLERS) + " |",
              "|---|---|" + "---|" * len(SAMPLERS)]
    tte = {}
    for key, r in conv.items():
        p = r["per"]
        ai, bi = p["independent"]["fit"]
        target = ai + bi * math.log(counts[-1])
        need = {s: math.exp((target - p[s]["fit"][0]) / p[s]["fit"][1]) for s in SAMPLERS}
        sources = [("convergence renders", {s: p[s]["speed"] for s in SAMPLERS})]
        if key.startswith("cornell"):
            sources[:0] = [("section 2, CPU", cpu), ("section 2, wall", med)]
        for name, sp in sources:
            tr = {s: (need[s] / sp[s]) / (need["independent"] / sp["independent"]) for s in SAMPLERS}
            tte.setdefault(key, tr)
            cells = []
            for s in SAMPLERS:
                mark = "*" if need[s] < counts[0] * 0.999 or need[s] > counts[-1] * 1.001 else ""
                cells.append(f"{need[s]:.0f}{mark}, {tr[s]:.3f}")
            lines.append(f"| {key} | {name} | " + " | ".join(cells) + " |")

    lines += ["", "## 4. Light sampling (`--light-sampling area|solid-angle|auto`)", ""]
    if "skip" in light:
        lines += ["Skipped: " + light["skip"]]
    else:
        w, h = light["res"]
        px = light["pix"]
        if "binary" in light:
            lines += [f"Measured with the binary built at {light['binary'][0]} (HEAD {light['binary'][1]}), "
                      "after the rest of this page.", ""]
        lines += [f"Cornell box {w} x {h}, {light['n']} spp, against the section-1 references (area sampling;",
                  "the three modes are unbiased, so they share the reference). Ceiling region: the image box",
                  f"{light['box']} (fractions; pixels x {px[0]}..{px[2]}, y {px[1]}..{px[3]}): the ceiling from 100 units",
                  "in front of the light to the back wall and 100 units either side of it, and the top 100",
                  "units of the back wall. It is where points are nearest the light, where area and",
                  "solid-angle sampling differ most. The ceiling is in the light's plane, so it gets no direct",
                  "light; in the direct-only rows the box's error comes from the back wall and the light.", "",
                  "| paths | sampler | light sampling | relMSE whole image | relMSE ceiling | Msamples/s |",
                  "|---|---|---|---|---|---|"]
        for row in light["rows"]:
            if row[0] == "large-emitter":
                continue
            lines.append(f"| {'direct only' if row[0] == 'cornell-direct' else 'full'} | {row[1]} | {row[2]} | "
                         f"{fmt(row[3])} | {fmt(row[4])} | {row[5]:.2f} |")
        large = [r for r in light["rows"] if r[0] == "large-emitter"]
        if large:
            lw, lh, ln = light["large"]
            lines += ["", f"A large emitter close to a surface (`out/measure/samplers/large-emitter.json`, written by",
                      "this script): a 1 x 1 emitting square 0.1 above a diffuse floor, seen from above at an",
                      f"angle, direct light only, {lw} x {lh}, {light['n']} spp, against a {ln}-spp sobol reference:", "",
                      "| sampler | light sampling | relMSE whole image | Msamples/s |", "|---|---|---|---|"]
            for row in large:
                lines.append(f"| {row[1]} | {row[2]} | {fmt(row[3])} | {row[5]:.2f} |")

    lines += ["", "## 5. Images", "",
              "Cornell box 256 x 256 at 1, 2 and 4 spp (rows, top to bottom); columns left to right:",
              "independent, sobol, zsobol (`--sampler-spp` = the spp), correlated. Seed 5.", "",
              "![1, 2, 4 spp per sampler](sampling/cornell-1-2-4spp.png)", ""]
    if imgs["error_png"]:
        lines += [f"Relative squared error at 4 spp against a {imgs['ref_n']}-spp reference at 256 x 256",
                  "(`paprsek compare --error-png`, log10 from -6 to 0), same column order; relMSE of",
                  "the 4-spp images: " + ", ".join(f"{s} {fmt(imgs['err4'][s])}" for s in SAMPLERS) + ".", "",
                  "![relative squared error at 4 spp](sampling/cornell-error-4spp.png)", ""]
    st = imgs["structure"]
    lines += ["Error structure, from the 8-bit PNGs: for each sampler and spp a second render with seed 6;",
              "of the luminance difference of the two (which has the error's spatial structure, without",
              "the reference and without the tone curve's bias): the correlation of horizontal and",
              "vertical neighbours, and the variance of its 4 x 4-pixel block means times 16 over its",
              "variance. Independent pixels give 0 and 1; blue noise gives below 0 and below 1; clumped",
              "error above. (8-bit values clip at 255, which caps bright outliers equally for all.)", "",
              "| sampler | neighbour correlation 1 spp | 2 spp | 4 spp | 4 x 4 block variance ratio 1 spp | 2 spp | 4 spp |",
              "|---|---|---|---|---|---|---|"]
    for s in SAMPLERS:
        v = [st[f"{s} {n}"] for n in [1, 2, 4]]
        lines.append(f"| {s} | " + " | ".join(f"{x[0]:.3f}" for x in v) + " | "
                     + " | ".join(f"{x[1]:.3f}" for x in v) + " |")
    lines += [""] + OBSERVED

    if rstart:
        lines += ["", "## 6. Where Russian roulette starts (`--rr-start`)", "",
                  f"The default sampler (sobol), albedo roulette, {rstart['n']} spp, mean relMSE of two seeds against the",
                  "section-1 references (roulette is unbiased wherever it starts: one reference serves",
                  "all), and the work per sample in instructions of the render workers (callgrind, 1",
                  "thread, 4 spp: the machine's other jobs do not change it). Efficiency 1 / (relMSE x",
                  "instructions per sample), relative to `--rr-start 1`, the lecture's (roulette from the",
                  "first hit).", "",
                  "| scene | rr-start | relMSE | instructions per sample | efficiency / rr-start 1 |",
                  "|---|---|---|---|---|"]
        base = {}
        for key, st, rel, ins in rstart["rows"]:
            if st == 1:
                base[key] = rel * ins if ins else None
            eff = f"{base[key] / (rel * ins):.2f}" if ins and base.get(key) else "n/a (no valgrind)"
            lines.append(f"| {key} | {st} | {fmt(rel)} | {ins:.0f} | {eff} |" if ins else
                         f"| {key} | {st} | {fmt(rel)} | n/a | {eff} |")
        lines += ["", "With albedo roulette from the first hit, a quarter to a third of the paths on the",
                  "Cornell box end at their first bounce, and the survivors carry the indirect light of",
                  "the others. Starting at the third vertex costs more rays per sample but removes that",
                  "noise where indirect light matters; on Veach's scene, lit almost only directly, the",
                  "extra bounces cost more than they return. `render`, `view`, `reference` and `converge`",
                  "start at 3 (`cli::kDefaultRrStart`); `--rr-start 1` is the lecture's setting."]
    seeds = (rstart or {}).get("seeds")
    if seeds:
        g = {k: tuple(v) for k, v in seeds["got"].items()}
        lines += ["", "## 7. Expected relMSE: the mean over seeds", "",
                  f"One image's relMSE is one draw; with `correlated` (one error shared by all pixels) and",
                  f"`zsobol` (neighbours' errors anti-correlated) it scatters widely between seeds. The mean",
                  f"over {seeds['n']} seeds of the Cornell box at {seeds['res'][0]} x {seeds['res'][1]}, "
                  f"path tracing, {seeds['spp']} spp, the defaults otherwise",
                  "(`--seed 1000...`), against a 16384-spp sobol reference, with the standard error of the mean:", "",
                  "| sampler | mean relMSE | standard error |", "|---|---|---|"]
        for smp in SAMPLERS:
            lines.append(f"| {smp} | {fmt(g[smp][0])} | {fmt(g[smp][1])} |")
        zs, zse = ratio_se(g["zsobol"], g["sobol"])
        ci, cse = ratio_se(g["correlated"], g["independent"])
        si, sse = ratio_se(g["sobol"], g["independent"])
        lines += ["", f"zsobol / sobol {zs:.3f} +- {zse:.3f}; correlated / independent {ci:.3f} +- {cse:.3f}; "
                      f"sobol / independent {si:.3f} +- {sse:.3f}."]

    lines += ["", "## Goals", ""]
    cd, cf = ratios["cornell-direct"], ratios["cornell"]
    p = conv["cornell-direct"]["per"]["sobol"]
    end_slope = math.log(p["rel"][3] / p["rel"][0]) / math.log(counts[3] / counts[0])

    def goal(text, ok, detail):
        lines.append(f"- {text}: {'met' if ok else 'not met'}. {detail}")

    goal(f"sobol relMSE >= 10x lower than independent, Cornell direct only, {counts[1]} spp", 1 / cd["si"][1] >= 10,
         f"Factor {1 / cd['si'][1]:.2f}" + ("." if 1 / cd["si"][1] >= 10 else f", {10 - 1 / cd['si'][1]:.2f} short of 10."))
    goal(f"sobol relMSE >= 3x lower than independent, Cornell path tracing, {counts[1]} spp", 1 / cf["si"][1] >= 3,
         f"Factor {1 / cf['si'][1]:.2f}" + ("." if 1 / cf["si"][1] >= 3 else f", {3 - 1 / cf['si'][1]:.2f} short of 3."))
    if "cornell-rr1" in conv:
        old_default = conv["cornell-rr1"]["per"]["independent"]["rel"][1]
        new_default = conv["cornell"]["per"]["sobol"]["rel"][1]
        f_def = old_default / new_default
        lines.append(f"- The same, but the product's defaults against its defaults before (sobol with "
                     f"roulette from the third vertex against independent with roulette from the first "
                     f"hit, the lecture's estimator): factor {f_def:.2f} ({fmt(old_default)} -> "
                     f"{fmt(new_default)}). Sampler against sampler with roulette from the first hit "
                     f"(`cornell-rr1`): {1 / ratios['cornell-rr1']['si'][1]:.2f}.")
    sl = p["fit"][1]
    goal(f"sobol slope steeper than -1.3, Cornell direct only, {counts[0]} to {counts[-1]} spp", sl < -1.3,
         f"Least-squares slope {sl:.2f}, endpoint slope {end_slope:.2f}.")
    worst = max(((k, i, r["zs"][i]) for k, r in ratios.items() for i in range(4)), key=lambda t: abs(t[2] - 1))
    at64 = [(k, r["zs"][1]) for k, r in ratios.items()]
    lines.append("- zsobol / sobol in the single images of section 1 (one draw each, not the expected error; "
                 "the goal's measurement is section 7, below): "
                 f"at {counts[1]} spp " + ", ".join(f"{k} {v:.3f}" for k, v in at64)
         + f"; furthest from 1 over all scenes and counts: {worst[0]} at {counts[worst[1]]} spp, {worst[2]:.3f}.")
    worst = max(((k, i, r["ci"][i]) for k, r in ratios.items() for i in range(4)), key=lambda t: abs(t[2] - 1))
    at64 = [(k, r["ci"][1]) for k, r in ratios.items()]
    lines.append("- correlated / independent in the single images of section 1 (one draw each): "
                 f"at {counts[1]} spp " + ", ".join(f"{k} {v:.3f}" for k, v in at64)
         + f"; furthest from 1: {worst[0]} at {counts[worst[1]]} spp, {worst[2]:.3f}.")
    seeds = (rstart or {}).get("seeds")
    if seeds:
        g = {k: tuple(v) for k, v in seeds["got"].items()}
        for text, a, b in [("zsobol within 10 % of sobol", "zsobol", "sobol"),
                           ("correlated within 10 % of independent", "correlated", "independent")]:
            r, se = ratio_se(g[a], g[b])
            goal(f"{text}, expected relMSE (section 7, mean of {seeds['n']} seeds)", abs(r - 1) <= 0.10,
                 f"{a} / {b} {r:.3f} +- {se:.3f}.")
    for name, sp in [("per CPU second", cpu)]:  # wall clock: section 2 (it follows the machine's load)
        rs = sp["sobol"] / sp["independent"]
        goal(f"sobol samples/s >= 95 % of independent (Cornell 512 x 512, {name})", rs >= 0.95,
             f"{100 * rs:.1f} %" + ("." if rs >= 0.95 else f", {100 * (0.95 - rs):.1f} points short."))
    lines += ["", "Reading the goals:", "",
              "- Each relMSE above is one image, one realisation. With `correlated` every pixel shares",
              "  one error, and with `zsobol` neighbours' errors are anti-correlated, so one image's",
              "  relMSE scatters far more between seeds than an `independent` or `sobol` image's does: their",
              "  single-image ratios above say little about the expected error.",
              "  In expectation the per-pixel error is the same by construction: correlated draws the",
              "  independent stream of pixel 0 in every pixel, and zsobol gives every pixel an aligned",
              "  block of an Owen-scrambled (0,2)-sequence, as sobol does. `tests/sampler_test.cpp` checks",
              "  both: over 20000 seeds correlated's mean squared error equals independent's within 5 %",
              "  (`CorrelatedPixelsHaveTheSameMeanSquaredErrorAsIndependentOnes`), and over 4096 pixels",
              "  zsobol's and sobol's are both 8-20x below independent's (`LowDiscrepancyEstimatesAre",
              "  UnbiasedAndMoreAccurate`). Section 7 measures the 10 % goals on the Cornell box: the",
              "  mean relMSE over 256 seeds.",
              "- Path tracing: the pairs (the direction leaving a vertex with the next vertex's light",
              "  sample, one 4D point) stratify each bounce's direct light jointly, but a path of k",
              "  vertices draws k pairs padded against each other, and the light a bounce brings back",
              "  from further vertices converges near the independent rate: the sampler alone gains",
              "  about 2x on the full Cornell box, against 10x and more with direct light only. The",
              "  rest of the gap to a production renderer on this scene was the roulette (section 6).",
              "  [sampling-depth.md](sampling-depth.md) (`scripts/measure_depths.py`) splits the gain by",
              "  path depth and roulette start: 14x with direct light only, 2.2x on the one-bounce",
              "  indirect light (a discontinuous 4D integrand), 2.6x on full paths at 64 x 64."]
    os.makedirs(DOCS, exist_ok=True)
    with open(os.path.join(DOCS, "sampling.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote docs/measurements/sampling.md")


def ref_seconds(conv):
    refs = [(k, r["ref"]) for k, r in conv.items()] + [("cornell 256 x 256", ref_path("cornell", 256, 256, spp(1024)))]
    got = []
    for k, path in refs:
        try:
            got.append(f"{k} {open(path[:-4] + '.seconds').read().strip()} s")
        except OSError:
            got.append(f"{k} (not recorded)")
    return ", ".join(got)


def machine():
    model = "unknown CPU"
    try:
        for l in open("/proc/cpuinfo"):
            if l.startswith("model name"):
                model = l.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{os.cpu_count()}-core VM ({model})"


def built_after(mtime):
    out = subprocess.run(["git", "log", f"--since={mtime} +0000", "--format=%h"], cwd=ROOT,
                         capture_output=True, text=True).stdout.split()
    return f"{len(out)} (oldest {out[-1]})" if out else "none"


BINARY_NAME = None  # the saved run's (partial reruns may use another binary)


def binary_name():
    if BINARY_NAME:
        return BINARY_NAME
    rel = os.path.relpath(PAPRSEK, ROOT)
    return f"`{rel}`" if not rel.startswith("..") else "a copy of the build's `paprsek` (`PAPRSEK=`)"


def loadavg():
    return " / ".join(open("/proc/loadavg").read().split()[:3])


def binary_info():
    t = time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime(os.path.getmtime(PAPRSEK)))
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True).stdout.strip()
    return t, head


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    saved = os.path.join(OUT, "results-quick.json" if QUICK else "results.json")
    def remeasure_speed(r):
        info = {"started": time.strftime("%Y-%m-%d %H:%M", time.gmtime()), "load0": loadavg(),
                "binary": binary_info()}
        r["spd"] = speeds()
        info["load1"] = loadavg()
        r["speed_info"] = info

    def remeasure_light(r):
        r["light"] = light_sampling(r["conv"])
        r["light"]["binary"] = binary_info()

    # Partial runs: one section again with this binary (or none), the rest from the last run.
    partial = {"--doc-only": None,  # rewrite the doc from the last run's figures, no rendering
               "--seeds-only": lambda r: r.setdefault("rr", {}).update(seeds=over_seeds()),  # section 7
               "--speed-only": remeasure_speed,  # section 2
               "--light-only": remeasure_light}  # section 4
    for flag, update in partial.items():
        if flag not in sys.argv:
            continue
        r = json.load(open(saved))
        TIMES.update(r["times"])
        BINARY_NAME = r.get("binary_name")
        if update:
            update(r)
            json.dump(r, open(saved, "w"), indent=1)
        SPEED_INFO = r.get("speed_info")
        doc(r["conv"], r["spd"], r["light"], r["imgs"], r["started"], r["wall"], r["load0"], r["load1"],
            r["binary"], r.get("rr"))
        sys.exit(0)
    t_start = time.time()
    started = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    load0, binary = loadavg(), binary_info()
    conv = convergence()
    spd = speeds()
    print("samples/s", {s: round(v, 3) for s, v in spd[1].items()}, flush=True)
    light = light_sampling(conv)
    print("light sampling:", light.get("skip", "measured"), flush=True)
    imgs = images()
    rr = roulette(conv)
    seeds = over_seeds()
    rr["seeds"] = seeds
    if binary_info()[0] != binary[0]:
        print("warning: the binary changed during the run", file=sys.stderr)
        binary = (binary[0] + " (rebuilt during the run, to " + binary_info()[0] + ")", binary[1])
    wall, load1 = time.time() - t_start, loadavg()
    json.dump({"conv": conv, "spd": spd, "light": light, "imgs": imgs, "started": started, "wall": wall,
               "load0": load0, "load1": load1, "binary": binary, "binary_name": binary_name(),
               "times": TIMES, "rr": rr},
              open(saved, "w"), indent=1)
    doc(conv, spd, light, imgs, started, wall, load0, load1, binary, rr)
    print(f"total {(time.time() - t_start) / 60:.1f} min", flush=True)
