#!/usr/bin/env python3
"""Writes the 16 plate x light regions of Veach's MIS scene as fractions of the image
(assets/regions/veach-mis.json, for `paprsek compare --regions`): for plate p and light j, the
box inside plate p's image trapezoid over the quarter of the plate (world x from -4 + 2j to
-2 + 2j) under which light j (x = -3.75, -1.25, 1.25, 3.75) is reflected, shrunk by 0.5 %.

usage: make_veach_regions.py REFERENCE_SCENE.json OUT.json
"""
import json
import sys

from pinhole import Pinhole


def main(src, dst):
    ref = json.load(open(src))
    c = ref["camera"]
    proj = Pinhole(c["eye"], c["look_at"], c["vfov_deg"], c["width"], c["height"]).project

    regions = []
    for m in (m for m in ref["meshes"] if m["name"].startswith("plate")):
        v = m["vertices"]  # v0 (x = 4, near edge), v1 (x = 4, far edge), v2, v3 (x = -4)
        near, far = (v[0][1], v[0][2]), (v[1][1], v[1][2])
        for j, light in enumerate(["light1", "light2", "light3", "light4"]):
            xa, xb = -4 + 2 * j, -2 + 2 * j
            pa_f, pa_n = proj([xa, *far]), proj([xa, *near])
            pb_f, pb_n = proj([xb, *far]), proj([xb, *near])
            box = [max(pa_f[0], pa_n[0]) + 0.005, max(pa_f[1], pb_f[1]) + 0.005,
                   min(pb_f[0], pb_n[0]) - 0.005, min(pa_n[1], pb_n[1]) - 0.005]
            regions.append({"name": f"{m['name']}/{light}", "box": [round(x, 4) for x in box]})
    with open(dst, "w") as out:
        json.dump({"regions": regions}, out, indent=1)
        out.write("\n")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    main(sys.argv[1], sys.argv[2])
