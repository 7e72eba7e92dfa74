#!/usr/bin/env python3
"""Writes assets/scenes/env-{studio,courtyard,city}.json: the lecture's figures 5-8 set-up, a
diffuse sphere and three glossy (GGX) spheres of decreasing roughness on a diffuse ground
plane, lit only by an environment map.

usage: make_env_scenes.py OUT_DIR
"""
import json
import os
import sys

MAPS = {"studio": 0.0, "courtyard": 0.0, "city": 170.0}  # rotation about +Y, degrees


def scene(name, rotation):
    materials = [
        {"name": "ground", "type": "lambert", "albedo": [0.5, 0.5, 0.5]},
        {"name": "diffuse", "type": "lambert", "albedo": [0.8, 0.8, 0.8]},
        {"name": "glossy_rough", "type": "ggx", "specular": [0.8, 0.8, 0.8], "alpha": 0.3},
        {"name": "glossy_medium", "type": "ggx", "specular": [0.8, 0.8, 0.8], "alpha": 0.1},
        {"name": "glossy_sharp", "type": "ggx", "specular": [0.8, 0.8, 0.8], "alpha": 0.02},
    ]
    shapes = [{"type": "quad", "name": "ground", "material": "ground",
               "vertices": [[-20, 0, -20], [-20, 0, 20], [20, 0, 20], [20, 0, -20]]}]
    for i, m in enumerate(["diffuse", "glossy_rough", "glossy_medium", "glossy_sharp"]):
        shapes.append({"type": "sphere", "name": m, "material": m,
                       "center": [-3.3 + 2.2 * i, 1.0, 0.0], "radius": 1.0})
    return {
        "camera": {"eye": [0, 2.4, 9.5], "look_at": [0, 0.8, 0], "up": [0, 1, 0], "vfov": 30,
                   "width": 640, "height": 320},
        "environment": {"file": f"../envmaps/{name}.exr", "scale": 1.0, "rotation": rotation},
        "materials": materials,
        "shapes": shapes,
        "render": {"spp": 300},
    }


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    for name, rot in MAPS.items():
        with open(os.path.join(sys.argv[1], f"env-{name}.json"), "w") as f:
            json.dump(scene(name, rot), f, indent=1)
            f.write("\n")
