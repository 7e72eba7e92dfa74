#!/usr/bin/env python3
"""Generates a large glTF for load-time and peak-memory measurements (not committed).

usage: make_big_gltf.py OUT_DIR [--triangles 2000000] [--meshes 300] [--textures 300]
                        [--tex-size 128] [--instances 3] [--gltf]

Writes OUT_DIR/big.glb (or, with --gltf, OUT_DIR/big.gltf + big.bin + textures/*.png):
`--meshes` distinct meshes (bumpy spheres, each its own vertices and indices, together at
least `--triangles` triangles), each with its own material and, while there are textures, its
own texture (`--textures` distinct procedural PNGs of tex-size x tex-size, RGB); every mesh is
placed by `--instances` nodes on a ground grid; a directional light (3 W/m^2: 2049 lux) and a
perspective camera. Standard library only; deterministic (same bytes every run).

Prints the decoded size the file implies, the way a loader that keeps everything holds it:
positions, normals (3 floats), UVs (2 floats) per vertex, triangles as 3 uint32, and textures
as width x height x 4 bytes (RGBA8), as a table and as a JSON line `BIG_GLTF_JSON {...}`,
to set against paprsek's peak RSS (/usr/bin/time -v paprsek render OUT_DIR/big.glb ...).
"""
import argparse
import json
import math
import os
import random
import sys
import time
from array import array

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gltf_writer import Gltf, png_bytes, quat_look  # noqa: E402


def sphere_grid(segments, rings):
    """Indices of a (segments + 1) x (rings + 1) vertex grid closed into a sphere (the pole
    rows' degenerate triangles left out), and the vertex count."""
    idx = array("I")
    w = segments + 1
    for j in range(rings):
        for i in range(segments):
            a = j * w + i
            b, c, d = a + 1, a + w + 1, a + w
            if j > 0:
                idx.extend((a, b, c))
            if j < rings - 1:
                idx.extend((a, c, d))
    return idx, w * (rings + 1)


def bumpy_sphere(k, segments, rings, radius=0.8):
    """A sphere with a mesh-specific bump pattern: r(theta, phi) = R (1 + a sin(m theta)
    sin(n phi)); normals from the parametric derivatives."""
    rnd = random.Random(1000 + k)
    amp = 0.05 + 0.1 * rnd.random()
    m, n = rnd.randint(2, 9), rnd.randint(2, 9)
    pos, nrm, uv = array("f"), array("f"), array("f")
    for j in range(rings + 1):
        th = math.pi * j / rings                 # 0 at the bottom pole
        st, ct = math.sin(th), -math.cos(th)
        for i in range(segments + 1):
            ph = 2 * math.pi * i / segments
            sp, cp = math.sin(ph), math.cos(ph)
            bump = amp * math.sin(m * th) * math.sin(n * ph)
            r = radius * (1 + bump)
            # d r / d theta, d r / d phi
            drt = radius * amp * m * math.cos(m * th) * math.sin(n * ph)
            drp = radius * amp * n * math.sin(m * th) * math.cos(n * ph)
            x, y, z = r * st * cp, r * ct, -r * st * sp
            pos.extend((x, y, z))
            # the outward normal: the radial direction tilted by the slopes
            er = (st * cp, ct, -st * sp)
            et = (ct * cp, st, -ct * sp)       # d er / d theta
            ep = (-sp, 0.0, -cp)               # d er / d phi / sin(theta)
            gt = drt / r
            gp = drp / (r * st) if st > 1e-9 else 0.0
            nx = er[0] - gt * et[0] - gp * ep[0]
            ny = er[1] - gt * et[1] - gp * ep[1]
            nz = er[2] - gt * et[2] - gp * ep[2]
            ln = math.sqrt(nx * nx + ny * ny + nz * nz)
            nrm.extend((nx / ln, ny / ln, nz / ln))
            uv.extend((2.0 * i / segments, 1.0 - j / rings))
    return pos, nrm, uv


def texture_pixels(k, size):
    """A distinct RGB texture: a checker of mesh-specific colours and cell size with noise
    in the low 5 bits (so that it does not compress to nothing)."""
    rnd = random.Random(5000 + k)
    c0 = bytes(rnd.randint(40, 220) for _ in range(3))
    c1 = bytes(rnd.randint(40, 220) for _ in range(3))
    cell = rnd.choice((4, 8, 16, 32))
    reps = size // (2 * cell) + 1
    row_a = ((c0 * cell + c1 * cell) * reps)[:3 * size]
    row_b = ((c1 * cell + c0 * cell) * reps)[:3 * size]
    rows = [row_a if (y // cell) % 2 == 0 else row_b for y in range(size)]
    img = b"".join(rows)
    noise = rnd.randbytes(len(img))
    mask = int.from_bytes(b"\x1f" * len(img), "big")
    mixed = int.from_bytes(img, "big") ^ (int.from_bytes(noise, "big") & mask)
    return mixed.to_bytes(len(img), "big")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out_dir")
    p.add_argument("--triangles", type=int, default=2_000_000)
    p.add_argument("--meshes", type=int, default=300)
    p.add_argument("--textures", type=int, default=300)
    p.add_argument("--tex-size", type=int, default=128)
    p.add_argument("--instances", type=int, default=3)
    p.add_argument("--gltf", action="store_true", help="a .gltf with a .bin and PNG files")
    a = p.parse_args()
    os.makedirs(a.out_dir, exist_ok=True)
    t0 = time.perf_counter()

    # the grid size per mesh: segments = 2 rings, enough triangles in total
    per_mesh = -(-a.triangles // a.meshes)
    rings = 2
    while True:
        idx, nverts = sphere_grid(2 * rings, rings)
        if len(idx) // 3 >= per_mesh:
            break
        rings += 1
    segments = 2 * rings
    if nverts > 65535:
        print(f"note: {nverts} vertices per mesh: 32-bit indices", file=sys.stderr)

    g = Gltf("paprsek scripts/make_big_gltf.py", tmp_dir=a.out_dir)
    sampler = g.sampler()
    textures = []
    image_files = []
    for k in range(a.textures):
        png = png_bytes(a.tex_size, a.tex_size, 3, texture_pixels(k, a.tex_size), level=6)
        if a.gltf:
            rel = f"textures/tex_{k:04d}.png"
            os.makedirs(os.path.join(a.out_dir, "textures"), exist_ok=True)
            with open(os.path.join(a.out_dir, rel), "wb") as f:
                f.write(png)
            image_files.append(len(png))
            img = g._append("images", {"name": f"tex_{k:04d}", "uri": rel})
            g.counts["images"] += 1
            g.counts["image_bytes"] += len(png)
            g.decoded["texels"] += a.tex_size * a.tex_size * 4
        else:
            img = g.image_png(png, f"tex_{k:04d}")
        textures.append(g.texture(img, sampler))

    meshes = []
    for k in range(a.meshes):
        rnd = random.Random(9000 + k)
        mat = {"name": f"mat_{k:04d}", "pbrMetallicRoughness": {
            "metallicFactor": 1.0 if k % 7 == 0 else 0.0,
            "roughnessFactor": round(0.25 + 0.7 * rnd.random(), 3)}}
        if textures:
            mat["pbrMetallicRoughness"]["baseColorTexture"] = {"index": textures[k % len(textures)]}
        else:
            mat["pbrMetallicRoughness"]["baseColorFactor"] = [0.6, 0.6, 0.6, 1.0]
        mi = g.material(mat)
        pos, nrm, uv = bumpy_sphere(k, segments, rings)
        attrs = {"POSITION": g.positions(pos),
                 "NORMAL": g.normals(nrm, check_every=97),
                 "TEXCOORD_0": g.uvs(uv)}
        ind = g.indices(idx, nverts)
        meshes.append(g.mesh(f"blob_{k:04d}", [g.primitive(attrs, ind, mi)]))

    # ground and placement: a square grid of instances, 2 m apart
    n_inst = a.meshes * a.instances
    side = math.ceil(math.sqrt(n_inst))
    ground_half = side + 1.0
    gp = array("f", [-ground_half, 0, ground_half, ground_half, 0, ground_half,
                     ground_half, 0, -ground_half, -ground_half, 0, -ground_half])
    gn = array("f", [0, 1, 0] * 4)
    gu = array("f", [0, 0, 1, 0, 1, 1, 0, 1])
    gm = g.material({"name": "ground", "pbrMetallicRoughness": {
        "baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.9}})
    ground = g.mesh("ground", [g.primitive({"POSITION": g.positions(gp), "NORMAL": g.normals(gn),
                                            "TEXCOORD_0": g.uvs(gu)},
                                           g.indices(array("I", [0, 1, 2, 0, 2, 3]), 4), gm)])
    g.node({"name": "ground", "mesh": ground}, root=True)
    rendered = 2
    for n in range(n_inst):
        k = n % a.meshes
        x = (n % side - (side - 1) / 2) * 2.0
        z = (n // side - (side - 1) / 2) * 2.0
        rnd = random.Random(20000 + n)
        s = 0.7 + 0.5 * rnd.random()
        ang = 2 * math.pi * rnd.random()
        g.node({"name": f"blob_{k:04d}_{n // a.meshes}", "mesh": meshes[k],
                "translation": [x, 0.8 * s, z], "scale": [s, s, s],
                "rotation": [0.0, math.sin(ang / 2), 0.0, math.cos(ang / 2)]}, root=True)
        rendered += len(idx) // 3
    light = g.light({"name": "sun", "type": "directional", "intensity": 2049.0})
    d = (-0.4, -1.0, -0.3)  # the direction the light travels; the node's -Z
    ln = math.sqrt(sum(c * c for c in d))
    g.node({"name": "sun", "rotation": quat_look([c / ln for c in d], (0.0, 0.0, -1.0)),
            "extensions": {"KHR_lights_punctual": {"light": light}}}, root=True)
    cam = g.camera_perspective("camera", math.radians(50.0), 16 / 9, znear=0.1)
    eye = (0.0, side * 0.9, side * 1.3)
    g.node({"name": "camera", "camera": cam, "translation": list(eye),
            "rotation": quat_look([-c for c in eye])}, root=True)

    if a.gltf:
        path = os.path.join(a.out_dir, "big.gltf")
        size = write_gltf_external(g, path)
    else:
        path = os.path.join(a.out_dir, "big.glb")
        size = g.write_glb(path)
    secs = time.perf_counter() - t0
    dec = dict(g.decoded)
    total = sum(dec.values())
    info = {"file": path, "file_bytes": size, "meshes": a.meshes, "mesh_nodes": n_inst + 1,
            "triangles": g.counts["triangles"], "rendered_triangles": rendered,
            "vertices": g.counts["vertices"], "textures": a.textures,
            "texture_size": a.tex_size, "png_bytes": g.counts["image_bytes"],
            "decoded_bytes": dec, "decoded_total_bytes": total, "seconds": round(secs, 2)}
    mib = 1 / (1 << 20)
    print(f"wrote {path}: {size * mib:.1f} MiB in {secs:.1f} s")
    print(f"  {a.meshes} meshes x {len(idx) // 3} triangles = {g.counts['triangles']} triangles, "
          f"{g.counts['vertices']} vertices; {n_inst} instances: {rendered} triangles rendered")
    print(f"  {a.textures} textures {a.tex_size} x {a.tex_size} ({g.counts['image_bytes'] * mib:.1f} MiB of PNG)")
    print("  decoded (positions/normals/uvs float, indices 3 x uint32, texels RGBA8):")
    for key in ("positions", "normals", "uvs", "indices", "texels"):
        print(f"    {key:10s} {dec[key] * mib:9.1f} MiB")
    print(f"    {'total':10s} {total * mib:9.1f} MiB  ({total} bytes)")
    print("BIG_GLTF_JSON " + json.dumps(info))


def write_gltf_external(g, path):
    """The document as .gltf JSON with the binary chunk as a .bin beside it."""
    import shutil
    pad = (-g._bin_len) % 4
    if pad:
        g._bin.write(b"\x00" * pad)
        g._bin_len += pad
    bin_name = os.path.splitext(os.path.basename(path))[0] + ".bin"
    g.doc["buffers"] = [{"byteLength": g._bin_len, "uri": bin_name}]
    g.validate()
    with open(os.path.join(os.path.dirname(path), bin_name), "wb") as f:
        g._bin.seek(0)
        shutil.copyfileobj(g._bin, f, 1 << 22)
    g._bin.close()
    js = json.dumps(g.doc, separators=(",", ":"), allow_nan=False)
    with open(path, "w") as f:
        f.write(js)
    return len(js) + g._bin_len


if __name__ == "__main__":
    main()
