#!/usr/bin/env python3
"""Writes assets/scenes/cornell-box.glb: the Cornell box of cornell-box.json as glTF 2.0.

Exactly the JSON's numbers: the same vertices and triangles (millimetres, as the JSON has them,
rounded to float32 as glTF stores them, i.e. within 3e-5 mm of the JSON's doubles;
glTF's unit is the metre, which changes nothing here: the scene has no punctual light and
radiance does not depend on scale), one mesh and one node per JSON shape, flat shading (no
NORMAL attribute: glTF then asks for the triangles' own normals, as the JSON's meshes without
`normals` have).

- Camera: a perspective camera node at the JSON's eye looking at its look_at with its up (the
  node's rotation takes the camera's -Z to look_at - eye), yfov = the JSON's vfov in radians,
  aspectRatio = width / height = 1.
- Walls and blocks: pure Lambertian glTF materials, baseColorFactor = albedo, metallic 0,
  roughness 1, and KHR_materials_specular with specularFactor 0 (the spec's dielectric layer
  is then absent: f0 = f90 = 0). Blender's importer (3.4) ignores specularFactor and sets the
  Principled BSDF's Specular from specularColorFactor alone (its luminance x f0(ior) / 0.08),
  so specularColorFactor is [0, 0, 0] as well: both the spec and Blender then have no
  specular layer. doubleSided: true, as the JSON's triangles reflect from both sides.
- Light: black base colour, the same absent specular layer, emission = the JSON's radiance
  as emissiveFactor x KHR_materials_emissive_strength, the strength being the smallest power
  of two at least the radiance's largest component (32 for (17, 12, 4)): the factors (17/32,
  12/32, 4/32) are then exact binary fractions and factor x strength is the JSON's radiance
  exactly, in float and in double (Blender puts them in the Principled BSDF's Emission colour
  and Emission Strength; Cycles' mesh emission of colour x strength is the radiance). The JSON's emitter is one-sided (no `two_sided`): its triangles' front,
  the side their winding (v1 - v0) x (v2 - v0) points to, is -y, down into the box. So
  doubleSided is false (paprsek: a doubleSided=false emitter emits from its front face only).
  Cycles' mesh emission is two-sided, but the light's upper face looks out of the hole in the
  ceiling into the black background: both give the same image.
- No zfar (an infinite projection; Blender's importer then sets clip_end 1e12), znear 1 mm.
- Not the same BSDF in Cycles: Blender's Principled BSDF (what its importer makes of any glTF
  material) has a Disney diffuse lobe whose retro-reflection grows with roughness, so
  roughness 1 is not Lambert there; scripts/cycles_render.py --lambert swaps in a Diffuse
  BSDF (Lambert) for the exact comparison.

usage: make_cornell_gltf.py [SCENE.json] OUT.glb
       (SCENE.json defaults to assets/scenes/cornell-box.json beside this script)
"""
import json
import math
import os
import sys
from array import array

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gltf_writer import Gltf, quat_look  # noqa: E402

NO_SPECULAR = {"KHR_materials_specular": {"specularFactor": 0.0, "specularColorFactor": [0.0, 0.0, 0.0]}}


def build(scene, out):
    g = Gltf("paprsek scripts/make_cornell_gltf.py")
    mats = {}
    for m in scene["materials"]:
        if m["type"] == "lambert":
            mat = {"name": m["name"], "doubleSided": True,
                   "pbrMetallicRoughness": {"baseColorFactor": m["albedo"] + [1.0],
                                            "metallicFactor": 0.0, "roughnessFactor": 1.0},
                   "extensions": json.loads(json.dumps(NO_SPECULAR))}
        elif m["type"] == "emitter":
            e = m["emission"]
            strength = 2.0 ** math.ceil(math.log2(max(e)))
            mat = {"name": m["name"], "doubleSided": bool(m.get("two_sided", False)),
                   "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0],
                                            "metallicFactor": 0.0, "roughnessFactor": 1.0},
                   "emissiveFactor": [c / strength for c in e],
                   "extensions": dict(json.loads(json.dumps(NO_SPECULAR)),
                                      KHR_materials_emissive_strength={"emissiveStrength": strength})}
        else:
            raise SystemExit(f"material {m['name']}: type {m['type']} has no glTF equivalent here")
        mats[m["name"]] = g.material(mat)

    for s in scene["shapes"]:
        if s["type"] != "mesh" or "normals" in s:
            raise SystemExit(f"shape {s.get('name')}: only flat meshes are converted")
        pos = array("f", [c for v in s["vertices"] for c in v])
        idx = array("I", [i for t in s["triangles"] for i in t])
        a_pos = g.positions(pos, name=s["name"] + "/POSITION")
        a_idx = g.indices(idx, len(s["vertices"]), name=s["name"] + "/indices")
        mesh = g.mesh(s["name"], [g.primitive({"POSITION": a_pos}, a_idx, mats[s["material"]])])
        g.node({"name": s["name"], "mesh": mesh}, root=True)

    cam = scene["camera"]
    eye, at, up = cam["eye"], cam["look_at"], cam["up"]
    forward = [a - b for a, b in zip(at, eye)]
    c = g.camera_perspective("camera", math.radians(cam["vfov"]), cam["width"] / cam["height"],
                             znear=1.0)
    g.node({"name": "camera", "camera": c, "translation": eye, "rotation": quat_look(forward, up)},
           root=True)
    size = g.write_glb(out)
    print(f"wrote {out}: {len(scene['shapes'])} meshes, {g.counts['triangles']} triangles, "
          f"{g.counts['vertices']} vertices, {len(scene['materials'])} materials, {size} bytes")


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) == 1:
        args.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "assets",
                                    "scenes", "cornell-box.json"))
    if len(args) != 2:
        raise SystemExit(__doc__)
    with open(args[0]) as f:
        build(json.load(f), args[1])
