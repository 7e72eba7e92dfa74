#!/usr/bin/env python3
"""Rewrites a glTF file with its materials made Lambertian, for the convention-free check of
paprsek against Cycles `--lambert` on third-party models (textures, geometry, cameras,
environment and units compared without the two renderers' BSDF models).

usage: gltf_lambertian.py IN.glb|IN.gltf OUT.glb|OUT.gltf [--no-normal-maps]

Every material gets KHR_materials_specular {specularFactor 0, specularColorFactor [0, 0, 0]}
(glTF: no specular lobe, so metallic 0 is exactly Lambert with the base colour; Blender 3.4
reads only specularColorFactor, hence both), metallicFactor 0 (its texture dropped), no
KHR_materials_transmission / _volume / _clearcoat / _sheen, and alphaMode OPAQUE, as Cycles'
`--lambert` (cycles_render.py's lambertise: Diffuse BSDF + Emission, blend method Opaque)
renders them; KHR_materials_specular is added to extensionsUsed. --no-normal-maps also drops
every normalTexture (to measure what the normal maps change). Everything else is left as it is: a .glb's binary chunk is copied, a .gltf's
relative buffer and image URIs are rewritten relative to OUT's folder (tinygltf, and so
paprsek, resolves no absolute paths).
Standard library only.
"""
import json
import os
import struct
import sys


def read(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == b"glTF":
        n, kind = struct.unpack_from("<I4s", data, 12)
        assert kind == b"JSON"
        doc = json.loads(data[20:20 + n])
        return doc, data[20 + n:]  # the remaining chunks (BIN), as they are
    return json.loads(data), None


def write(path, doc, rest):
    js = json.dumps(doc, separators=(",", ":")).encode()
    if rest is not None:
        js += b" " * (-len(js) % 4)
        body = struct.pack("<I4s", len(js), b"JSON") + js + rest
        with open(path, "wb") as f:
            f.write(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
    else:
        with open(path, "w") as f:
            json.dump(doc, f, indent=1)


def main():
    args = [a for a in sys.argv[1:] if a != "--no-normal-maps"]
    no_normal_maps = len(args) != len(sys.argv) - 1
    src, dst = args
    doc, rest = read(src)
    base = os.path.dirname(os.path.abspath(src))
    out_dir = os.path.dirname(os.path.abspath(dst))
    for m in doc.get("materials", []):
        m.setdefault("pbrMetallicRoughness", {})["metallicFactor"] = 0.0
        m["pbrMetallicRoughness"].pop("metallicRoughnessTexture", None)
        m.setdefault("extensions", {})["KHR_materials_specular"] = {
            "specularFactor": 0.0, "specularColorFactor": [0.0, 0.0, 0.0]}
        for ext in ("KHR_materials_transmission", "KHR_materials_volume",
                    "KHR_materials_clearcoat", "KHR_materials_sheen"):
            m["extensions"].pop(ext, None)
        m.pop("alphaMode", None)
        if no_normal_maps:
            m.pop("normalTexture", None)
        m.pop("alphaCutoff", None)
    used = doc.setdefault("extensionsUsed", [])
    if "KHR_materials_specular" not in used:
        used.append("KHR_materials_specular")
    if rest is None:
        for key in ("buffers", "images"):
            for item in doc.get(key, []):
                uri = item.get("uri")
                if uri and not uri.startswith("data:") and not os.path.isabs(uri):
                    item["uri"] = os.path.relpath(os.path.join(base, uri), out_dir)
    write(dst, doc, rest)
    print(f"{dst}: {len(doc.get('materials', []))} materials made Lambertian")


if __name__ == "__main__":
    main()
