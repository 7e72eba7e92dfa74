#!/usr/bin/env python3
"""Writes the many-lights scenes, where the light-selection strategies (all, uniform, power,
heuristic, tree) differ most:

  many-lights.json        64 spherical and 8 quad emitters whose powers span five orders of
                          magnitude, over a diffuse floor and a glossy back wall;
  many-lights-rooms.json  (--rooms) 11,200 emitters in a hall of eight rooms joined by
                          staggered doorways: in every room 1,000 small emissive triangles
                          facing every way and 200 small emissive spheres, their powers over
                          five orders of magnitude, and in the farthest room one large ceiling
                          panel of 1,600 triangles with 37 % of the total power. The camera
                          looks round the first room: almost every light is behind a wall or
                          far away.

usage: make_many_lights_scene.py OUT.json
       make_many_lights_scene.py --rooms OUT.json
"""
import json
import math
import random
import sys


def scene():
    materials = [
        {"name": "floor", "type": "lambert", "albedo": [0.5, 0.5, 0.5]},
        {"name": "wall", "type": "ggx", "specular": [0.6, 0.6, 0.6], "alpha": 0.05},
        {"name": "block", "type": "lambert", "albedo": [0.7, 0.3, 0.2]},
    ]
    shapes = [
        {"type": "quad", "name": "floor", "material": "floor",
         "vertices": [[-12, 0, -12], [-12, 0, 12], [12, 0, 12], [12, 0, -12]]},
        {"type": "quad", "name": "back_wall", "material": "wall",
         "vertices": [[-12, 0, -8], [12, 0, -8], [12, 12, -8], [-12, 12, -8]]},
        {"type": "sphere", "name": "ball", "material": "block", "center": [0, 1.5, 0], "radius": 1.5},
    ]
    # 8 x 8 spheres: power varies over 1e5 through radiance and radius; colours cycle.
    colours = [[1, 0.9, 0.8], [0.8, 0.9, 1], [1, 0.6, 0.3], [0.5, 1, 0.6]]
    for i in range(8):
        for j in range(8):
            k = i * 8 + j
            radius = 0.05 + 0.25 * ((k * 37) % 11) / 10.0
            power_exp = ((k * 13) % 6) - 3  # 1e-3 .. 1e2 (relative)
            radiance = 0.02 * 10.0 ** power_exp / (radius * radius)
            c = colours[k % 4]
            name = f"sphere_light_{k:02d}"
            materials.append({"name": name, "type": "emitter",
                              "emission": [round(radiance * x, 6) for x in c]})
            x = -9 + 18 * j / 7.0
            z = -7 + 12 * i / 7.0
            y = 3.5 + 1.5 * math.sin(0.7 * k)
            shapes.append({"type": "sphere", "name": name, "material": name,
                           "center": [round(x, 4), round(y, 4), round(z, 4)], "radius": round(radius, 4)})
    # 8 quad lights of different sizes on a line high above, facing down.
    for q in range(8):
        size = 0.2 + 0.4 * q
        x0 = -10 + 2.6 * q
        name = f"quad_light_{q}"
        materials.append({"name": name, "type": "emitter",
                          "emission": [round(0.5 / (size * size), 6)] * 3})
        y = 9.0
        shapes.append({"type": "quad", "name": name, "material": name,
                       "vertices": [[x0, y, -1], [x0 + size, y, -1], [x0 + size, y, -1 + size], [x0, y, -1 + size]]})
    return {
        "camera": {"eye": [0, 6, 16], "look_at": [0, 2, 0], "up": [0, 1, 0], "vfov": 45,
                   "width": 640, "height": 400},
        "background": [0.0, 0.0, 0.0],
        "materials": materials,
        "shapes": shapes,
        "render": {"spp": 64, "lights": "power"},
    }


def r3(v):
    return [round(x, 3) for x in v]


def rooms_scene():
    rng = random.Random(15)
    cells, cell_len, width, height = 8, 10.0, 10.0, 4.0
    x0 = -cells * cell_len / 2
    materials = [
        {"name": "floor", "type": "lambert", "albedo": [0.5, 0.5, 0.5]},
        {"name": "wall", "type": "lambert", "albedo": [0.7, 0.7, 0.65]},
        {"name": "ceiling", "type": "lambert", "albedo": [0.6, 0.6, 0.6]},
        {"name": "metal", "type": "ggx", "specular": [0.8, 0.7, 0.5], "alpha": 0.15},
    ]
    x1, z0, z1 = -x0, -width / 2, width / 2

    def quad(name, mat, a, b, c, d):
        return {"type": "quad", "name": name, "material": mat, "vertices": [a, b, c, d]}

    shapes = [
        quad("floor", "floor", [x0, 0, z0], [x0, 0, z1], [x1, 0, z1], [x1, 0, z0]),
        quad("ceiling", "ceiling", [x0, height, z0], [x1, height, z0], [x1, height, z1], [x0, height, z1]),
        quad("wall_north", "wall", [x0, 0, z0], [x1, 0, z0], [x1, height, z0], [x0, height, z0]),
        quad("wall_south", "wall", [x0, 0, z1], [x0, height, z1], [x1, height, z1], [x1, 0, z1]),
        quad("wall_west", "wall", [x0, 0, z0], [x0, height, z0], [x0, height, z1], [x0, 0, z1]),
        quad("wall_east", "wall", [x1, 0, z0], [x1, 0, z1], [x1, height, z1], [x1, height, z0]),
        {"type": "sphere", "name": "ball", "material": "metal", "center": [x0 + 6, 0.8, -1.5], "radius": 0.8},
    ]
    # Partitions with a doorway (2 m wide, 2.5 m high), alternately near the south and the north
    # wall, so no line of sight runs through more than two rooms.
    door_w, door_h = 2.0, 2.5
    for c in range(1, cells):
        x = x0 + c * cell_len
        dz = 2.5 if c % 2 else -2.5
        a, b = dz - door_w / 2, dz + door_w / 2
        shapes += [
            quad(f"partition_{c}_a", "wall", [x, 0, z0], [x, 0, a], [x, height, a], [x, height, z0]),
            quad(f"partition_{c}_b", "wall", [x, 0, b], [x, 0, z1], [x, height, z1], [x, height, b]),
            quad(f"partition_{c}_lintel", "wall", [x, door_h, a], [x, door_h, b], [x, height, b], [x, height, a]),
        ]
    # Five emission levels, 1 to 1e4; the dimmer the more common.
    levels = [10.0 ** k for k in range(5)]
    weights = [16, 8, 4, 2, 1]
    colours = [[1, 0.85, 0.7], [0.7, 0.85, 1], [1, 0.6, 0.35], [0.6, 1, 0.7], [1, 1, 1]]
    base = 0.01
    for k, lv in enumerate(levels):
        materials.append({"name": f"glow_{k}", "type": "emitter",
                          "emission": [round(base * lv * x, 4) for x in colours[k]]})
    for c in range(cells):
        cx = x0 + (c + 0.5) * cell_len
        # Small triangles, one mesh per emission level, facing every way.
        tris = [([], []) for _ in levels]
        for _ in range(1000):
            k = rng.choices(range(len(levels)), weights)[0]
            p = [cx + rng.uniform(-4.5, 4.5), rng.uniform(0.3, 3.8), rng.uniform(-4.5, 4.5)]
            size = rng.uniform(0.03, 0.12)
            verts, faces = tris[k]
            n = len(verts)
            for _ in range(3):
                verts.append(r3([p[i] + size * rng.uniform(-1, 1) for i in range(3)]))
            faces.append([n, n + 1, n + 2])
        for k, (verts, faces) in enumerate(tris):
            if faces:
                shapes.append({"type": "mesh", "name": f"room_{c}_triangles_{k}", "material": f"glow_{k}",
                               "vertices": verts, "triangles": faces})
        for i in range(200):
            k = rng.choices(range(len(levels)), weights)[0]
            shapes.append({"type": "sphere", "material": f"glow_{k}",
                           "center": r3([cx + rng.uniform(-4.5, 4.5), rng.uniform(0.3, 3.8), rng.uniform(-4.5, 4.5)]),
                           "radius": round(rng.uniform(0.01, 0.04), 4)})
    # The large panel in the farthest room: 40 x 20 quads facing down, 37 % of the power.
    px, pz, nx, nz = x1 - 9, -4, 40, 20
    verts, faces = [], []
    for i in range(nx + 1):
        for j in range(nz + 1):
            verts.append(r3([px + 8 * i / nx, height - 0.05, pz + 8 * j / nz]))
    for i in range(nx):
        for j in range(nz):
            a, b = i * (nz + 1) + j, (i + 1) * (nz + 1) + j
            faces += [[a, b, b + 1], [a, b + 1, a + 1]]
    materials.append({"name": "panel", "type": "emitter", "emission": [1.5, 1.5, 1.4]})
    shapes.append({"type": "mesh", "name": "panel", "material": "panel", "vertices": verts, "triangles": faces})
    return {
        "camera": {"eye": [x0 + 0.8, 1.7, 3.8], "look_at": [x0 + 9, 1.2, -1.5], "up": [0, 1, 0], "vfov": 60,
                   "width": 480, "height": 300},
        "background": [0.0, 0.0, 0.0],
        "materials": materials,
        "shapes": shapes,
        "render": {"spp": 64, "lights": "tree"},
    }


if __name__ == "__main__":
    args = sys.argv[1:]
    rooms = "--rooms" in args
    args = [a for a in args if a != "--rooms"]
    if len(args) != 1:
        raise SystemExit(__doc__)
    with open(args[0], "w") as f:
        if rooms:
            json.dump(rooms_scene(), f, separators=(",", ":"))
        else:
            json.dump(scene(), f, indent=1)
        f.write("\n")
