#!/usr/bin/env python3
"""Renders glTF scenes with paprsek and with Blender's Cycles and compares them.

usage: compare_cycles.py SCENE.glb [SCENE.glb ...] [--spp 64] [--seeds 1 2] [--threads 2]
           [--width W --height H | --size 512] [--env FILE.exr [--env-strength X]]
           [--camera NAME] [--lambert] [--bounces 64] [--ref-spp N [--ref-renderer cycles]]
           [--only cycles|paprsek] [--out-dir DIR] [--md FILE.md] [--json FILE.json]
           [--paprsek build/app/paprsek] [--blender blender] [--reuse]
           [--paprsek-scene SCENE.json] [--paprsek-flags "..."] [--paprsek-spp N]

For every scene and seed (two seeds by default, the same spp for both renderers unless
--paprsek-spp; --paprsek-flags adds paprsek settings, e.g. --guiding sd-tree --survival ears):
  paprsek: build/app/paprsek render SCENE.glb --spp N --seed S --threads T --width W
           --height H --quiet --exr-compression zip -o DIR/<scene>-paprsek-sS.exr
           (its time: the EXR's paprsek.seconds attribute, the render without loading)
  Cycles:  blender -b -noaudio --factory-startup -P scripts/cycles_render.py -- --gltf SCENE
           --out DIR/<scene>-cycles-sS.exr --spp N --seed S --threads T --width W --height H
           (its time: bpy.ops.render.render's wall clock, sync included; sync and sampling
           are reported apart)
The resolution is the same for both: --width/--height, else the first camera's aspectRatio
with the larger side --size (paprsek's rule, rounded half up), square without one; both
are passed explicitly (paprsek's own default size for glTF files is 800).

Measures (all images linear RGB, every pixel and channel counted; r = the reference):
  mean        the image mean per channel and of the luminance (Rec. 709 weights), averaged
              over the seeds; ratio = paprsek / Cycles
  var_relmse  the error of ONE render at N spp, estimated from two independent seeds a, b:
              E[(a - b)^2 / 2] is the per-pixel variance, so
              var_relmse = mean over pixels and channels of ((a - b)^2 / 2) / (r^2 + 0.01)
              (paprsek compare's relMSE normalisation), and var_mse the same without the
              denominator. Both scale as 1/spp.
  diff_relmse the seed-averaged paprsek image against the seed-averaged Cycles image,
              mean of (p - c)^2 / (r^2 + 0.01); noise alone would give
              (var_relmse_p + var_relmse_c) / 2: the excess is a systematic difference.
  time        seconds per render (mean over the seeds)
  time to equal error: with MSE ~ 1/spp, paprsek reaches Cycles' N-spp error in
              t_paprsek * var_relmse_paprsek / var_relmse_cycles seconds;
              efficiency = (t_c var_c) / (t_p var_p) (> 1: paprsek converges faster).
The reference r: with --ref-spp, one render of that many spp by --ref-renderer (default
cycles; seed 0); otherwise the mean of all the renders (both renderers, every seed).

Writes DIR/compare.json (every figure) and DIR/compare.md (a Markdown table), or --json/--md.
--lambert is passed to Cycles only (paprsek has no such switch: use it on scenes whose
materials are Lambertian already, like cornell-box.glb). --env is passed to Cycles as
--env/--env-strength and to paprsek as `--env FILE` (paprsek's flag has no strength: with
--env-strength other than 1 set PAPRSEK_ENV_FLAGS, a template with {file} and {strength}).
Note: paprsek lights a glTF file without any light by its embedded studio map, Cycles
leaves it black: give such files --env (assets/envmaps/studio.exr) so both see the same.
"""
import argparse
import json
import os
import shlex
import struct
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from exr_read import read_exr  # noqa: E402

LUMA = (0.2126, 0.7152, 0.0722)


def gltf_json(path):
    with open(path, "rb") as f:
        if f.read(4) == b"glTF":
            f.read(8)
            n, _ = struct.unpack("<I4s", f.read(8))
            return json.loads(f.read(n))
        f.seek(0)
        return json.loads(f.read())


def first_camera(doc, name=None):
    nodes = doc.get("nodes", [])
    scenes = doc.get("scenes", [])
    roots = scenes[doc.get("scene", 0)].get("nodes", []) if scenes else list(range(len(nodes)))
    found = []

    def visit(i):
        if "camera" in nodes[i]:
            found.append((nodes[i].get("name"), doc["cameras"][nodes[i]["camera"]]))
        for c in nodes[i].get("children", []):
            visit(c)

    for r in roots:
        visit(r)
    if name is not None:
        found = [f for f in found if f[0] == name] or found
    return found[0][1] if found else None


def resolution(scene, args):
    if args.width:
        return args.width, args.height
    cam = first_camera(gltf_json(scene), args.camera)
    aspect = cam.get("perspective", {}).get("aspectRatio") if cam else None
    if not aspect:
        return args.size, args.size
    if aspect >= 1:
        return args.size, max(1, int(args.size / aspect + 0.5))
    return max(1, int(args.size * aspect + 0.5)), args.size


def blender_env():
    """The environment for Blender: without pyenv's directories on PATH (a Debian Blender
    finds its Python by the first python3 on PATH, and a pyenv one has no numpy)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYENV")}
    env["PATH"] = os.pathsep.join(d for d in env.get("PATH", "").split(os.pathsep)
                                  if "/.pyenv/" not in d)
    return env


def run(cmd, log, env=None):
    t0 = time.perf_counter()
    with open(log, "w") as f:
        p = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, env=env)
    wall = time.perf_counter() - t0
    if p.returncode:
        with open(log) as f:
            tail = f.read()[-3000:]
        raise SystemExit(f"failed ({p.returncode}): {' '.join(map(shlex.quote, cmd))}\n{tail}")
    return wall


def render_cycles(scene, out, spp, seed, w, h, args):
    if not (args.reuse and os.path.exists(out)):
        cmd = [args.blender, "-b", "-noaudio", "--factory-startup", "-P",
               os.path.join(HERE, "cycles_render.py"), "--", "--gltf", scene, "--out", out,
               "--spp", str(spp), "--seed", str(seed), "--threads", str(args.threads),
               "--width", str(w), "--height", str(h), "--bounces", str(args.bounces)]
        if args.env:
            cmd += ["--env", args.env, "--env-strength", str(args.env_strength)]
        if args.camera:
            cmd += ["--camera", args.camera]
        if args.lambert:
            cmd += ["--lambert"]
        wall = run(cmd, os.path.splitext(out)[0] + ".cycles.log", env=blender_env())
    else:
        wall = None
    with open(os.path.splitext(out)[0] + ".json") as f:
        info = json.load(f)
    return {"seconds": info["render_seconds"], "sync_seconds": info["sync_seconds"],
            "sample_seconds": info["sample_seconds"], "import_seconds": info["import_seconds"],
            "process_seconds": wall}


def render_paprsek(scene, out, spp, seed, w, h, args):
    wall = None
    if not (args.reuse and os.path.exists(out)):
        cmd = [args.paprsek, "render", args.paprsek_scene or scene, "--spp", str(spp), "--seed", str(seed),
               "--threads", str(args.threads), "--width", str(w), "--height", str(h),
               "--max-depth", str(args.bounces), "--quiet", "--exr-compression", "zip",
               "-o", out]
        if args.env:
            flags = os.environ.get("PAPRSEK_ENV_FLAGS")
            if flags is None:
                if args.env_strength != 1.0:
                    raise SystemExit("paprsek's --env has no strength: set PAPRSEK_ENV_FLAGS "
                                     "or use --env-strength 1")
                flags = "--env {file}"
            cmd += shlex.split(flags.format(file=shlex.quote(args.env), strength=args.env_strength))
        if args.camera:
            cmd += ["--camera", args.camera]
        cmd += shlex.split(args.paprsek_flags)
        wall = run(cmd, os.path.splitext(out)[0] + ".paprsek.log")
    attrs = read_exr(out).attributes
    seconds = float(attrs.get("paprsek.seconds", attrs.get("seconds", "nan")))
    return {"seconds": seconds, "process_seconds": wall}


def load_rgb(path, w, h):
    img = read_exr(path)
    if (img.width, img.height) != (w, h):
        raise SystemExit(f"{path}: {img.width} x {img.height}, expected {w} x {h}")
    return img.rgb()


def means(rgb):
    n = len(rgb[0])
    m = [sum(c) / n for c in rgb]
    return {"R": m[0], "G": m[1], "B": m[2], "Y": sum(k * v for k, v in zip(LUMA, m))}


def var_metrics(a, b, ref):
    """(var_mse, var_relmse) of one render from two independent ones."""
    s_abs = s_rel = 0.0
    n = 0
    for ca, cb, cr in zip(a, b, ref):
        for x, y, r in zip(ca, cb, cr):
            d2 = (x - y) * (x - y) / 2
            s_abs += d2
            s_rel += d2 / (r * r + 0.01)
            n += 1
    return s_abs / n, s_rel / n


def rel_mse(img, ref):
    s, n = 0.0, 0
    for ci, cr in zip(img, ref):
        for x, r in zip(ci, cr):
            s += (x - r) * (x - r) / (r * r + 0.01)
            n += 1
    return s / n


def average(images):
    k = len(images)
    return tuple([sum(v) / k for v in zip(*(img[c] for img in images))] for c in range(3))


def compare_scene(scene, args):
    stem = os.path.splitext(os.path.basename(scene))[0]
    w, h = resolution(scene, args)
    os.makedirs(args.out_dir, exist_ok=True)
    renderers = {"paprsek": render_paprsek, "cycles": render_cycles}
    if args.only:
        renderers = {args.only: renderers[args.only]}
    res = {"scene": scene, "paprsek_scene": args.paprsek_scene or scene,
           "paprsek_flags": args.paprsek_flags, "width": w, "height": h, "spp": args.spp,
           "seeds": args.seeds,
           "threads": args.threads, "bounces": args.bounces, "env": args.env,
           "lambert": args.lambert, "renderers": {}}
    images = {}
    for name, fn in renderers.items():
        runs, imgs = [], []
        for seed in args.seeds:
            out = os.path.join(args.out_dir, f"{stem}-{name}-s{seed}.exr")
            spp = args.paprsek_spp if name == "paprsek" and args.paprsek_spp else args.spp
            print(f"[{stem}] {name} seed {seed} ({spp} spp, {w} x {h}) ...", flush=True)
            info = fn(scene, out, spp, seed, w, h, args)
            info["exr"] = out
            runs.append(info)
            imgs.append(load_rgb(out, w, h))
        images[name] = imgs
        res["renderers"][name] = {"runs": runs, "spp": spp,
                                  "seconds": sum(r["seconds"] for r in runs) / len(runs)}
    if args.ref_spp:
        out = os.path.join(args.out_dir, f"{stem}-{args.ref_renderer}-ref{args.ref_spp}.exr")
        print(f"[{stem}] reference: {args.ref_renderer} {args.ref_spp} spp ...", flush=True)
        fn = {"paprsek": render_paprsek, "cycles": render_cycles}[args.ref_renderer]
        res["reference"] = {"renderer": args.ref_renderer, "spp": args.ref_spp, "exr": out,
                            **fn(scene, out, args.ref_spp, 0, w, h, args)}
        ref = load_rgb(out, w, h)
    else:
        res["reference"] = "mean of all renders"
        ref = average([i for imgs in images.values() for i in imgs])
    res["reference_mean"] = means(ref)
    seed_means = {}
    for name, imgs in images.items():
        r = res["renderers"][name]
        seed_means[name] = average(imgs)
        r["mean"] = means(seed_means[name])
        r["mean_per_seed"] = [means(i) for i in imgs]
        if len(imgs) >= 2:
            r["var_mse"], r["var_relmse"] = var_metrics(imgs[0], imgs[1], ref)
        r["relmse_vs_reference"] = [rel_mse(i, ref) for i in imgs]
    if len(images) == 2:
        p, c = res["renderers"]["paprsek"], res["renderers"]["cycles"]
        res["ratio_paprsek_over_cycles"] = {k: p["mean"][k] / c["mean"][k] if c["mean"][k] else None
                                            for k in p["mean"]}
        res["diff_relmse"] = rel_mse(seed_means["paprsek"], seed_means["cycles"])
        if "var_relmse" in p:
            res["diff_relmse_noise"] = (p["var_relmse"] + c["var_relmse"]) / 2
            res["paprsek_time_to_cycles_error"] = p["seconds"] * p["var_relmse"] / c["var_relmse"]
            res["efficiency_paprsek_over_cycles"] = (c["seconds"] * c["var_relmse"]) / (
                p["seconds"] * p["var_relmse"])
    return res


def fmt(x, spec=".4g"):
    return "–" if x is None else format(x, spec)


def markdown(results):
    rows = ["| scene | spp | size | renderer | mean R G B | mean Y | ratio Y p/c | var relMSE | "
            "time s | diff relMSE (noise) | p time to c error s | efficiency p/c |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for res in results:
        for name, r in res["renderers"].items():
            m = r["mean"]
            both = len(res["renderers"]) == 2
            rows.append(
                f"| {os.path.basename(res['scene'])}{' (lambert)' if res['lambert'] else ''}"
                f"{' env' if res['env'] else ''} | {r.get('spp', res['spp'])} | {res['width']}x{res['height']} | "
                f"{name}{' ' + res['paprsek_flags'] if name == 'paprsek' and res.get('paprsek_flags') else ''} | {m['R']:.4f} {m['G']:.4f} {m['B']:.4f} | {m['Y']:.4f} | "
                f"{fmt(res['ratio_paprsek_over_cycles']['Y'], '.4f') if both else '–'} | "
                f"{fmt(r.get('var_relmse'), '.3e')} | {r['seconds']:.2f} | "
                + (f"{fmt(res.get('diff_relmse'), '.3e')} ({fmt(res.get('diff_relmse_noise'), '.3e')}) | "
                   f"{fmt(res.get('paprsek_time_to_cycles_error'), '.2f')} | "
                   f"{fmt(res.get('efficiency_paprsek_over_cycles'), '.3f')} |" if both and name == "paprsek"
                   else "– | – | – |"))
    return "\n".join(rows) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenes", nargs="+")
    p.add_argument("--spp", type=int, default=64)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--width", type=int)
    p.add_argument("--height", type=int)
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--env")
    p.add_argument("--env-strength", type=float, default=1.0)
    p.add_argument("--camera")
    p.add_argument("--lambert", action="store_true")
    p.add_argument("--bounces", type=int, default=64)
    p.add_argument("--ref-spp", type=int)
    p.add_argument("--ref-renderer", choices=["cycles", "paprsek"], default="cycles")
    p.add_argument("--only", choices=["cycles", "paprsek"])
    p.add_argument("--out-dir", default="cycles-comparison")
    p.add_argument("--md")
    p.add_argument("--json")
    p.add_argument("--paprsek", default=os.path.join(HERE, "..", "build", "app", "paprsek"))
    p.add_argument("--blender", default="blender")
    p.add_argument("--reuse", action="store_true", help="keep renders already in --out-dir")
    p.add_argument("--paprsek-flags", default="",
                   help="more of paprsek's flags, e.g. '--guiding sd-tree --survival ears'")
    p.add_argument("--paprsek-spp", type=int,
                   help="paprsek's samples per pixel (default --spp): near the spp where its "
                   "error meets Cycles', so that the time to Cycles' error is measured, not "
                   "extrapolated (a learning render's error is not ~ 1/spp)")
    p.add_argument("--paprsek-scene", help="render this file with paprsek instead of SCENE (one "
                   "scene only; e.g. cornell-box.json beside cornell-box.glb)")
    args = p.parse_args()
    if (args.width is None) != (args.height is None):
        p.error("give --width and --height together")
    if args.paprsek_scene and len(args.scenes) != 1:
        p.error("--paprsek-scene goes with one SCENE")
    if args.ref_spp and args.only and args.ref_renderer != args.only:
        args.ref_renderer = args.only
    results = [compare_scene(s, args) for s in args.scenes]
    js = args.json or os.path.join(args.out_dir, "compare.json")
    md = args.md or os.path.join(args.out_dir, "compare.md")
    with open(js, "w") as f:
        json.dump(results, f, indent=1)
        f.write("\n")
    table = markdown(results)
    with open(md, "w") as f:
        f.write(table)
    print(table)
    print(f"wrote {js} and {md}")


if __name__ == "__main__":
    main()
