#!/usr/bin/env python3
"""Writes assets/scenes/interior.glb: a furnished room, the kind of scene a user brings.

A 6 x 2.8 x 5 m room (metres, +y up, glTF's conventions) with a window opening in the back
wall (black outside unless the renderer adds an environment), a tiled floor (base colour,
normal and metallic-roughness textures), a rug (a checker through KHR_texture_transform), a
wooden table (wood texture) on steel legs with four chairs (one mesh, four nodes), a shelf
unit with books (a few meshes, many nodes), a chrome sphere, a brass bowl, a clear glass sphere
(transmission 1, ior 1.5, roughness 0), a frosted glass vase (roughness 0.1), a floor lamp
with an emissive shade around a point light, three emissive ceiling panels, a plant whose leaves
are alpha-masked (alphaMode MASK), and a perspective camera.

Brightness: the three panels' radiance is 4, the shade's 3, the point light 600 cd (0.88 W/sr);
lit walls come out around 0.1 to 0.5, so the image has no extreme dynamic range.

Every number is computed here (no randomness but a fixed integer hash): the same bytes every
run (for a given zlib). Standard library only.

usage: make_interior_gltf.py [OUT.glb]   (default: assets/scenes/interior.glb)
"""
import math
import os
import sys
from array import array

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gltf_shapes as S  # noqa: E402
from gltf_writer import (CLAMP_TO_EDGE, Gltf, png_bytes, quat_axis_angle,  # noqa: E402
                         quat_look, quat_mul)

ROOM_X, ROOM_Y, ROOM_Z = 3.0, 2.8, 2.5  # half width, height, half depth


def hash32(*v):
    """A fixed integer hash (deterministic, platform-independent) to [0, 1)."""
    h = 2166136261
    for x in v:
        h = ((h ^ (x & 0xFFFFFFFF)) * 16777619) & 0xFFFFFFFF
        h ^= h >> 13
        h = (h * 0x5bd1e995) & 0xFFFFFFFF
        h ^= h >> 15
    return h / 4294967296.0


def value_noise(x, y, period, seed):
    """Smooth 2-D value noise in [0, 1), periodic with `period` lattice cells."""
    x0, y0 = math.floor(x), math.floor(y)
    fx, fy = x - x0, y - y0
    fx, fy = fx * fx * (3 - 2 * fx), fy * fy * (3 - 2 * fy)

    def v(i, j):
        return hash32(seed, int(i) % period, int(j) % period)

    a = v(x0, y0) + (v(x0 + 1, y0) - v(x0, y0)) * fx
    b = v(x0, y0 + 1) + (v(x0 + 1, y0 + 1) - v(x0, y0 + 1)) * fx
    return a + (b - a) * fy


def clamp8(x):
    return 0 if x < 0 else 255 if x > 255 else int(x + 0.5)


# ---- textures --------------------------------------------------------------------------------
TILE_N, TILE_PX, GROUT = 4, 64, 3  # a 256 px texture of 4 x 4 tiles; 1 m of floor per repeat


def tile_field(x, y):
    """(tile column, tile row, distance in px to the nearest grout line centre)."""
    tx, ty = x // TILE_PX, y // TILE_PX
    lx, ly = x % TILE_PX + 0.5, y % TILE_PX + 0.5
    d = min(lx, TILE_PX - lx, ly, TILE_PX - ly)
    return tx, ty, d


def tiles_textures():
    n = TILE_N * TILE_PX
    base, normal, mr = bytearray(), bytearray(), bytearray()
    for y in range(n):
        for x in range(n):
            tx, ty, d = tile_field(x, y)
            if d < GROUT:
                base += bytes((118, 112, 104))
                rough = 0.85
            else:
                t = hash32(1, tx, ty)
                grain = (value_noise(x / 8.0, y / 8.0, n // 8, 7) - 0.5) * 14
                # warm off-white to light grey stone tiles
                r, g, b = 205 + 30 * t + grain, 198 + 26 * t + grain, 186 + 18 * t + grain
                base += bytes((clamp8(r), clamp8(g), clamp8(b)))
                rough = 0.25 + 0.1 * value_noise(x / 16.0, y / 16.0, n // 16, 3)
            # normal map: the tile edges round off into the grout (a bevel of 5 px)
            lx, ly = x % TILE_PX + 0.5, y % TILE_PX + 0.5
            nx = ny = 0.0
            bevel = GROUT + 5
            if lx < bevel:
                nx -= 0.6 * (1 - (lx - GROUT) / 5) if lx >= GROUT else 0.0
            elif TILE_PX - lx < bevel:
                nx += 0.6 * (1 - (TILE_PX - lx - GROUT) / 5) if TILE_PX - lx >= GROUT else 0.0
            if ly < bevel:
                ny += 0.6 * (1 - (ly - GROUT) / 5) if ly >= GROUT else 0.0
            elif TILE_PX - ly < bevel:
                ny -= 0.6 * (1 - (TILE_PX - ly - GROUT) / 5) if TILE_PX - ly >= GROUT else 0.0
            # image rows go down while v (glTF: from the top) grows: tangent-space +y is up
            # the image, so a tile's top edge (small ly) tilts towards +y
            nz = math.sqrt(max(0.0, 1 - nx * nx - ny * ny))
            normal += bytes((clamp8((nx * 0.5 + 0.5) * 255), clamp8((ny * 0.5 + 0.5) * 255),
                             clamp8((nz * 0.5 + 0.5) * 255)))
            # metallic-roughness: G roughness, B metallic (0: stone), R unused (occlusion)
            mr += bytes((255, clamp8(rough * 255), 0))
    return n, base, normal, mr


def wood_texture(n=256):
    out = bytearray()
    for y in range(n):
        for x in range(n):
            u, v = x / n, y / n
            # planks along u: rings from a distorted distance, periodic in both directions
            w = value_noise(u * 8, v * 2, 8, 11) * 1.5 + value_noise(u * 32, v * 4, 32, 12) * 0.3
            rings = 0.5 + 0.5 * math.sin(2 * math.pi * (v * 12 + w))
            plank = hash32(5, int(v * 4))
            k = 0.78 + 0.22 * rings - 0.12 * plank
            if int(v * n) % (n // 4) == 0:  # plank joints
                k *= 0.55
            out += bytes((clamp8(150 * k), clamp8(96 * k), clamp8(56 * k)))
    return n, out


def checker_texture(n=64, cells=8):
    out = bytearray()
    a, b = (170, 40, 40), (225, 205, 160)
    for y in range(n):
        for x in range(n):
            out += bytes(a if ((x * cells // n) + (y * cells // n)) % 2 else b)
    return n, out


def leaf_texture(n=128):
    """RGBA: a leaf shape (alpha 255 inside, 0 outside) with a lighter midrib."""
    out = bytearray()
    for y in range(n):
        for x in range(n):
            u = (x + 0.5) / n * 2 - 1  # across
            v = (y + 0.5) / n          # along, 0 at the top (tip) to 1 at the stem
            half_width = 0.9 * math.sin(math.pi * min(v, 0.98)) ** 0.8
            inside = abs(u) < half_width and v > 0.02
            vein = abs(u) < 0.04
            g = 150 + 40 * value_noise(x / 10.0, y / 10.0, 13, 21)
            col = (70, clamp8(g + 40), 60) if vein else (40, clamp8(g), 35)
            out += bytes(col + ((255,) if inside else (0,)))
    return n, out


# ---- scene -------------------------------------------------------------------------------
def main(out):
    g = Gltf("paprsek scripts/make_interior_gltf.py")

    def tex_png(name, n, pixels, channels=3, sampler=None):
        img = g.image_png(png_bytes(n, n, channels, pixels), name)
        return g.texture(img, g.sampler() if sampler is None else sampler)

    n, tb, tn, tmr = tiles_textures()
    t_tiles = tex_png("tiles_basecolor", n, tb)
    t_tiles_n = tex_png("tiles_normal", n, tn)
    t_tiles_mr = tex_png("tiles_metallic_roughness", n, tmr)
    n, wd = wood_texture()
    t_wood = tex_png("wood_basecolor", n, wd)
    n, ck = checker_texture()
    t_check = tex_png("rug_checker", n, ck)
    n, lf = leaf_texture()
    t_leaf = tex_png("leaf_rgba", n, lf, channels=4, sampler=g.sampler(CLAMP_TO_EDGE, CLAMP_TO_EDGE))

    def pbr(name, base, metallic, roughness, **extra):
        m = {"name": name, "pbrMetallicRoughness": {"baseColorFactor": list(base) + [1.0],
                                                     "metallicFactor": metallic,
                                                     "roughnessFactor": roughness}}
        m.update(extra)
        return g.material(m)

    M = {}
    M["wall"] = pbr("wall_paint", (0.72, 0.69, 0.63), 0.0, 0.85, doubleSided=True)
    M["ceiling"] = pbr("ceiling_paint", (0.80, 0.80, 0.78), 0.0, 0.9, doubleSided=True)
    M["floor"] = g.material({
        "name": "floor_tiles",
        "pbrMetallicRoughness": {"baseColorTexture": {"index": t_tiles},
                                 "metallicFactor": 1.0, "roughnessFactor": 1.0,
                                 "metallicRoughnessTexture": {"index": t_tiles_mr}},
        "normalTexture": {"index": t_tiles_n, "scale": 1.0}})
    M["wood"] = g.material({
        "name": "oak", "pbrMetallicRoughness": {"baseColorTexture": {"index": t_wood},
                                                "metallicFactor": 0.0, "roughnessFactor": 0.55}})
    M["rug"] = g.material({
        "name": "rug", "pbrMetallicRoughness": {
            "baseColorTexture": {"index": t_check, "extensions": {"KHR_texture_transform": {
                "offset": [0.25, 0.0], "scale": [3.0, 2.0]}}},
            "metallicFactor": 0.0, "roughnessFactor": 1.0}})
    M["chrome"] = pbr("chrome", (0.95, 0.93, 0.88), 1.0, 0.2)
    M["brass"] = pbr("brass", (0.95, 0.76, 0.42), 1.0, 0.35)
    M["steel"] = pbr("brushed_steel", (0.62, 0.62, 0.64), 1.0, 0.3)
    glass = {"KHR_materials_transmission": {"transmissionFactor": 1.0},
             "KHR_materials_ior": {"ior": 1.5}}
    M["glass"] = pbr("clear_glass", (1.0, 1.0, 1.0), 0.0, 0.0, extensions=dict(glass))
    M["frosted"] = pbr("frosted_glass", (0.9, 0.95, 1.0), 0.0, 0.1, extensions=dict(glass))
    M["panel"] = pbr("ceiling_panel", (0.8, 0.8, 0.8), 0.0, 0.9,
                     emissiveFactor=[1.0, 0.96, 0.88],
                     extensions={"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}})
    M["shade"] = pbr("lamp_shade", (0.85, 0.8, 0.7), 0.0, 1.0, doubleSided=True,
                     emissiveFactor=[1.0, 0.82, 0.6],
                     extensions={"KHR_materials_emissive_strength": {"emissiveStrength": 3.0}})
    M["fabric"] = pbr("fabric_blue", (0.18, 0.26, 0.42), 0.0, 1.0)
    M["ceramic"] = pbr("terracotta", (0.62, 0.30, 0.20), 0.0, 0.45)
    M["leaf"] = g.material({
        "name": "leaf", "doubleSided": True, "alphaMode": "MASK", "alphaCutoff": 0.5,
        "pbrMetallicRoughness": {"baseColorTexture": {"index": t_leaf},
                                 "metallicFactor": 0.0, "roughnessFactor": 0.6}})
    books = [pbr(f"book_{i}", c, 0.0, 0.6) for i, c in enumerate(
        [(0.55, 0.12, 0.10), (0.12, 0.25, 0.50), (0.15, 0.40, 0.20), (0.70, 0.55, 0.20),
         (0.30, 0.30, 0.32)])]

    meshes = {}

    def add_mesh(name, mesh, material):
        S.check(mesh, name)
        pos = g.positions(mesh.pos, name=name + "/POSITION")
        nrm = g.normals(mesh.nrm, name=name + "/NORMAL")
        uv = g.uvs(mesh.uv, name=name + "/TEXCOORD_0")
        idx = g.indices(mesh.idx, mesh.vertex_count, name=name + "/indices")
        meshes[name] = g.mesh(name, [g.primitive(
            {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv}, idx, material)])
        return meshes[name]

    def node(name, mesh, translation=None, rotation=None, scale=None, parent=None):
        n = {"name": name}
        if mesh is not None:
            n["mesh"] = mesh
        if translation is not None:
            n["translation"] = [float(c) for c in translation]
        if rotation is not None:
            n["rotation"] = rotation
        if scale is not None:
            n["scale"] = [float(c) for c in scale]
        i = g.node(n, root=parent is None)
        if parent is not None:
            g.add_child(parent, i)
        return i

    X, Y, Z = ROOM_X, ROOM_Y, ROOM_Z
    # room: inward-facing surfaces; the floor tessellated so the normal map has geometry under it
    floor = S.grid((-X, 0, Z), (2 * X, 0, 0), (0, 0, -2 * Z), 12, 10)
    node("floor", add_mesh("floor", floor, M["floor"]))
    node("ceiling", add_mesh("ceiling", S.grid((-X, Y, -Z), (2 * X, 0, 0), (0, 0, 2 * Z)),
                             M["ceiling"]))
    # back wall (z = -Z, facing +z) with a window opening x in [-1.9, -0.3], y in [0.9, 2.1]
    wx0, wx1, wy0, wy1 = -1.9, -0.3, 0.9, 2.1
    back = S.merge(
        S.grid((-X, 0, -Z), (wx0 + X, 0, 0), (0, Y, 0)),
        S.grid((wx1, 0, -Z), (X - wx1, 0, 0), (0, Y, 0)),
        S.grid((wx0, 0, -Z), (wx1 - wx0, 0, 0), (0, wy0, 0)),
        S.grid((wx0, wy1, -Z), (wx1 - wx0, 0, 0), (0, Y - wy1, 0)))
    # the reveal: the opening's sides through a 0.2 m thick wall
    t = 0.2
    reveal = S.merge(
        S.grid((wx0, wy0, -Z), (0, 0, -t), (0, wy1 - wy0, 0)),       # left side, facing +x
        S.grid((wx1, wy0, -Z - t), (0, 0, t), (0, wy1 - wy0, 0)),    # right side, facing -x
        S.grid((wx0, wy0, -Z), (wx1 - wx0, 0, 0), (0, 0, -t)),       # sill, facing +y
        S.grid((wx0, wy1, -Z - t), (wx1 - wx0, 0, 0), (0, 0, t)))    # lintel, facing -y
    walls = S.merge(
        back, reveal,
        S.grid((X, 0, -Z), (0, 0, 2 * Z), (0, Y, 0)),     # right wall x = +X, facing -x
        S.grid((-X, 0, Z), (0, 0, -2 * Z), (0, Y, 0)),    # left wall x = -X, facing +x
        S.grid((X, 0, Z), (-2 * X, 0, 0), (0, Y, 0)))     # front wall z = +Z, facing -z
    node("walls", add_mesh("walls", walls, M["wall"]))
    # window frame (steel) around the opening
    frame = S.merge(*(S.box(s, c) for s, c in [
        ((wx1 - wx0, 0.04, 0.06), ((wx0 + wx1) / 2, wy0 + 0.02, -Z - 0.1)),
        ((wx1 - wx0, 0.04, 0.06), ((wx0 + wx1) / 2, wy1 - 0.02, -Z - 0.1)),
        ((0.04, wy1 - wy0, 0.06), (wx0 + 0.02, (wy0 + wy1) / 2, -Z - 0.1)),
        ((0.04, wy1 - wy0, 0.06), (wx1 - 0.02, (wy0 + wy1) / 2, -Z - 0.1)),
        ((0.03, wy1 - wy0, 0.05), ((wx0 + wx1) / 2, (wy0 + wy1) / 2, -Z - 0.1))]))
    node("window_frame", add_mesh("window_frame", frame, M["steel"]))

    # ceiling panels: thin boxes whose faces all emit (the visible one faces down), 5 mm
    # below the ceiling (no coplanar faces)
    panel = add_mesh("ceiling_panel", S.box((1.4, 0.03, 0.7)), M["panel"])
    node("ceiling_panel_0", panel, (-1.3, Y - 0.02, -0.6))
    node("ceiling_panel_1", panel, (1.0, Y - 0.02, -0.6))
    node("ceiling_panel_2", panel, (-0.2, Y - 0.02, 1.3))

    # rug
    node("rug", add_mesh("rug", S.grid((-1.9, 0.004, 0.5), (2.8, 0, 0), (0, 0, -2.0),
                                       uv_size=(1.0, 1.0)), M["rug"]))
    # table: a wooden top on steel legs, at (-0.5, 0, -0.5)
    top = S.box((1.6, 0.05, 0.9), (0, 0.725, 0))
    legs = S.merge(*(S.cylinder(0.025, 0.7, 24, (sx * 0.72, 0, sz * 0.38))
                     for sx in (-1, 1) for sz in (-1, 1)))
    table = node("table", None, (-0.5, 0.0, -0.5))
    node("table_top", add_mesh("table_top", top, M["wood"]), parent=table)
    node("table_legs", add_mesh("table_legs", legs, M["steel"]), parent=table)
    # chair: wooden seat and back, steel legs; one mesh per material, instanced four times
    seat = S.merge(S.box((0.45, 0.04, 0.45), (0, 0.45, 0)),
                   S.box((0.45, 0.4, 0.03), (0, 0.74, -0.21)))
    chair_legs = S.merge(*(S.cylinder(0.015, 0.43, 16, (sx * 0.2, 0, sz * 0.2))
                           for sx in (-1, 1) for sz in (-1, 1)),
                         *(S.cylinder(0.012, 0.52, 16, (sx * 0.2, 0.45, -0.21)) for sx in (-1, 1)))
    m_seat = add_mesh("chair_seat", seat, M["wood"])
    m_chair_legs = add_mesh("chair_legs", chair_legs, M["steel"])
    for i, (x, z, ang) in enumerate([(-0.9, -1.15, 0.0), (-0.1, -1.15, 0.0),
                                     (-0.9, 0.15, math.pi), (-0.05, 0.2, math.pi + 0.25)]):
        c = node(f"chair_{i}", None, (x, 0.0, z), quat_axis_angle((0, 1, 0), ang))
        node(f"chair_{i}_seat", m_seat, parent=c)
        node(f"chair_{i}_legs", m_chair_legs, parent=c)

    # shelf unit against the back wall, right of the window
    shelf_x, shelf_z = 1.6, -Z + 0.18
    boards = S.merge(*(S.box((1.4, 0.03, 0.32), (0, 0.15 + 0.45 * k, 0)) for k in range(5)),
                     *(S.box((0.03, 1.98, 0.32), (sx * 0.7, 0.99, 0)) for sx in (-1, 1)))
    shelf = node("shelf", None, (shelf_x, 0.0, shelf_z))
    node("shelf_boards", add_mesh("shelf_boards", boards, M["wood"]), parent=shelf)
    book_meshes = [add_mesh(f"book_{i}", S.box((0.035, 0.24, 0.2), (0, 0.12, 0)), books[i])
                   for i in range(len(books))]
    k = 0
    for row in range(4):
        x = -0.64
        y = 0.165 + 0.45 * row
        while True:
            h = hash32(9, row, k)
            thick = 0.8 + 0.9 * hash32(10, row, k)
            height = 0.75 + 0.4 * hash32(11, row, k)
            w = 0.035 * thick
            if x + w > 0.55 + 0.1 * (row % 2):
                break
            lean = (hash32(12, row, k) - 0.5) * 0.06
            node(f"book_{row}_{k}", book_meshes[int(h * len(books))],
                 (x + w / 2, y, 0.0), quat_axis_angle((0, 0, 1), lean), (thick, height, 1.0),
                 parent=shelf)
            x += w + 0.004
            k += 1
    # vases on the top shelf: a frosted glass vase (closed solid), a brass bowl on the table
    vase_profile = [(0.06 + 0.035 * math.sin(math.pi * s / 20) ** 2 - 0.03 * (s / 20) ** 3,
                     0.26 * s / 20) for s in range(21)]
    vase = S.lathe(vase_profile, 64, close_top=True, close_bottom=True)  # flat bottom and top
    node("frosted_vase", add_mesh("frosted_vase", vase, M["frosted"]),
         (shelf_x + 0.35, 0.15 + 0.45 * 4 + 0.015, shelf_z))
    # bowl: outer surface, flat rim, inner surface (a closed solid of revolution, hard edges
    # at the rim)
    outer = [(0.0, 0.0)] + [(0.16 * math.sin(0.5 * math.pi * s / 16), 0.09 * (1 - math.cos(
        0.5 * math.pi * s / 16))) for s in range(1, 17)]
    inner = [(0.15 * math.sin(0.5 * math.pi * s / 16), 0.01 + 0.08 * (1 - math.cos(
        0.5 * math.pi * s / 16))) for s in range(16, 0, -1)] + [(0.0, 0.01)]
    bowl = S.merge(S.lathe(outer, 64), S.lathe([outer[-1], inner[0]], 64), S.lathe(inner, 64))
    node("brass_bowl", add_mesh("brass_bowl", bowl, M["brass"]), (-0.85, 0.75, -0.55))
    node("chrome_sphere", add_mesh("chrome_sphere", S.sphere(0.11, 64, 32), M["chrome"]),
         (-0.1, 0.75 + 0.11, -0.35))
    node("glass_sphere", add_mesh("glass_sphere", S.sphere(0.12, 64, 32), M["glass"]),
         (-0.45, 0.75 + 0.12, -0.75))
    node("glass_sphere_floor", meshes["glass_sphere"], (1.2, 0.12 * 1.4, 0.9), scale=(1.4, 1.4, 1.4))
    node("chrome_sphere_shelf", meshes["chrome_sphere"],
         (shelf_x - 0.45, 0.15 + 0.45 * 4 + 0.015 + 0.07, shelf_z), scale=(0.6, 0.6, 0.6))

    # floor lamp in the left back corner: brass base and pole, emissive open shade, point light
    lamp_x, lamp_z = -2.4, -1.7
    pole = S.merge(S.cylinder(0.16, 0.025, 48), S.cylinder(0.015, 1.5, 24, (0, 0.025, 0)))
    shade_profile = [(0.23, 1.35), (0.15, 1.65)]  # a frustum, open top and bottom
    shade = S.lathe(shade_profile, 64)  # one surface: the material is double-sided
    lamp = node("floor_lamp", None, (lamp_x, 0.0, lamp_z))
    node("lamp_pole", add_mesh("lamp_pole", pole, M["brass"]), parent=lamp)
    node("lamp_shade", add_mesh("lamp_shade", shade, M["shade"]), parent=lamp)
    light = g.light({"name": "lamp_bulb", "type": "point", "color": [1.0, 0.85, 0.65],
                     "intensity": 600.0})
    node("lamp_bulb", None, (0.0, 1.5, 0.0), parent=lamp)
    g.doc["nodes"][-1]["extensions"] = {"KHR_lights_punctual": {"light": light}}

    # sofa against the right wall: fabric boxes
    sofa = S.merge(S.box((0.9, 0.42, 2.0), (0, 0.21, 0)), S.box((0.2, 0.45, 2.0), (0.35, 0.63, 0)),
                   S.box((0.9, 0.25, 0.2), (0, 0.545, 0.9)), S.box((0.9, 0.25, 0.2), (0, 0.545, -0.9)))
    node("sofa", add_mesh("sofa", sofa, M["fabric"]), (X - 0.5, 0.0, 0.6))

    # plant near the window: terracotta pot and alpha-masked leaves (one quad mesh, many nodes)
    pot = S.lathe([(0.0, 0.0), (0.13, 0.0), (0.17, 0.32), (0.15, 0.32), (0.0, 0.3)], 48,
                  smooth=False)  # flat bottom, conical side, rim, soil: each its own normals
    plant = node("plant", None, (-2.5, 0.0, -2.0))
    node("plant_pot", add_mesh("plant_pot", pot, M["ceramic"]), parent=plant)
    leaf = S.grid((-0.08, 0.0, 0.0), (0.16, 0.0, 0.0), (0.0, 0.45, 0.0), 2, 4,
                  uv_size=(1.0, -1.0))
    for i in range(leaf.vertex_count):  # v from 1 at the stem to 0 at the tip, bent forward
        yv = leaf.pos[3 * i + 1]
        leaf.uv[2 * i + 1] += 1.0
        leaf.pos[3 * i + 2] = 0.35 * yv * yv
    # the bend changed the surface: recompute the normals from the grid's rows
    for i in range(leaf.vertex_count):
        yv = leaf.pos[3 * i + 1]
        dz = 0.7 * yv  # d z / d y
        ln = math.sqrt(1 + dz * dz)
        leaf.nrm[3 * i:3 * i + 3] = array("f", [0.0, -dz / ln, 1.0 / ln])
    m_leaf = add_mesh("leaf", leaf, M["leaf"])
    for i in range(14):
        yaw = 2 * math.pi * i / 14 + 0.3 * hash32(20, i)
        tilt = -0.25 - 0.35 * hash32(21, i)
        q = quat_axis_angle((0, 1, 0), yaw)
        q = quat_mul(q, quat_axis_angle((1, 0, 0), tilt))
        s = 0.8 + 0.4 * hash32(22, i)
        node(f"leaf_{i}", m_leaf, (0.0, 0.3, 0.0), q, (s, s, s), parent=plant)

    # camera: from the front right corner towards the table and the window
    eye = (2.3, 1.55, 2.15)
    at = (-0.7, 0.85, -0.9)
    cam = g.camera_perspective("camera", math.radians(58.0), 1.5, znear=0.05)
    node("camera", None, eye, quat_look([a - e for a, e in zip(at, eye)]))
    g.doc["nodes"][-1]["camera"] = cam

    size = g.write_glb(out)
    nodes = len(g.doc["nodes"])
    inst = sum(1 for nd in g.doc["nodes"] if "mesh" in nd)
    print(f"wrote {out}: {size} bytes; {len(g.doc['meshes'])} meshes, {inst} mesh nodes, "
          f"{nodes} nodes, {g.counts['triangles']} triangles in the meshes, "
          f"{instanced_triangles(g)} rendered; {len(g.doc['materials'])} materials, "
          f"{g.counts['images']} images ({g.counts['image_bytes']} bytes of PNG)")


def instanced_triangles(g):
    tri = {}
    for i, m in enumerate(g.doc["meshes"]):
        tri[i] = sum(g.doc["accessors"][p["indices"]]["count"] // 3 for p in m["primitives"])
    return sum(tri[n["mesh"]] for n in g.doc["nodes"] if "mesh" in n)


if __name__ == "__main__":
    if len(sys.argv) > 2:
        raise SystemExit(__doc__)
    here = os.path.dirname(os.path.abspath(__file__))
    main(sys.argv[1] if len(sys.argv) == 2 else
         os.path.join(here, "..", "assets", "scenes", "interior.glb"))
