#!/usr/bin/env python3
"""Writes assets/scenes/many-lights.json: 64 spherical and 8 quad emitters whose powers span
five orders of magnitude, over a diffuse floor and a glossy back wall. It is the scene where the
light-selection strategies (all, uniform, power, heuristic) differ most.

usage: make_many_lights_scene.py OUT.json
"""
import json
import math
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


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    with open(sys.argv[1], "w") as f:
        json.dump(scene(), f, indent=1)
        f.write("\n")
