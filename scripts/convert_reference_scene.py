#!/usr/bin/env python3
"""Converts a reference scene description (the shared `scenes/*.json` data: camera, materials,
meshes, spheres) into paprsek's scene format, number for number.

usage: convert_reference_scene.py REFERENCE.json OUT.json [--spp N]
"""
import json
import sys


def convert(ref, spp):
    cam = ref["camera"]
    out = {
        "camera": {
            "eye": cam["eye"],
            "look_at": cam["look_at"],
            "up": cam["up"],
            "vfov": cam["vfov_deg"],
            "width": cam["width"],
            "height": cam["height"],
        },
        "background": ref.get("background_radiance", [0.0, 0.0, 0.0]),
        "materials": [],
        "shapes": [],
    }
    for name, m in ref["materials"].items():
        t = m["type"]
        if t == "lambert":
            out["materials"].append({"name": name, "type": "lambert", "albedo": m["albedo"]})
        elif t == "emitter":
            out["materials"].append({"name": name, "type": "emitter", "emission": m["radiance"]})
        elif t == "ggx_reflection":
            out["materials"].append({"name": name, "type": "ggx",
                                     "specular": m["specular_color"], "alpha": m["alpha"]})
        else:
            raise SystemExit(f"unknown material type {t}")
    for mesh in ref.get("meshes", []):
        out["shapes"].append({"type": "mesh", "name": mesh["name"], "material": mesh["material"],
                              "vertices": mesh["vertices"], "triangles": mesh["triangles"]})
    for s in ref.get("spheres", []):
        out["shapes"].append({"type": "sphere", "name": s["name"], "material": s["material"],
                              "center": s["center"], "radius": s["radius"]})
    out["render"] = {"spp": spp}
    return out


def dump(obj, indent=0):
    """JSON with short numeric arrays on one line, so meshes stay readable."""
    pad = "  " * indent
    if isinstance(obj, dict):
        items = [f'{pad}  {json.dumps(k)}: {dump(v, indent + 1).lstrip()}' for k, v in obj.items()]
        return pad + "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(obj, list):
        if all(not isinstance(x, (dict, list)) for x in obj):
            return pad + json.dumps(obj)
        if all(isinstance(x, list) and all(not isinstance(y, (dict, list)) for y in x) for x in obj):
            return pad + "[\n" + ",\n".join(pad + "  " + json.dumps(x) for x in obj) + "\n" + pad + "]"
        return pad + "[\n" + ",\n".join(dump(x, indent + 1) for x in obj) + "\n" + pad + "]"
    return pad + json.dumps(obj)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    spp = int(sys.argv[sys.argv.index("--spp") + 1]) if "--spp" in sys.argv else 256
    with open(sys.argv[1]) as f:
        ref = json.load(f)
    with open(sys.argv[2], "w") as f:
        f.write(dump(convert(ref, spp)) + "\n")
