#!/usr/bin/env python3
"""Path guiding (`--guiding sd-tree`) against unguided rendering at equal time, and its learning
curve (docs/measurements/guiding.md). Efficiency: each configuration renders a scene twice
(seeds 1 and 2) for the same time; its error is the relative variance of one render from the
pair, mean over pixels of ((a - b)^2 / 2) / (ref^2 + 0.01), `ref` the mean of every render of
the scene (neither a reference's noise nor a bias enters); efficiency = 1 / (variance x CPU
seconds), as a ratio to unguided rendering. Also per render: rays per camera sample, CPU
nanoseconds per ray, and the guide's spatial nodes and bytes (EXR metadata).
Learning curve (--curve SCENE): guided and unguided at 1, 3, 7, ... spp (the ends of the
guide's iterations), two seeds each.
Default: issue 34's goal form, 10 s per render at each scene's own resolution. Standard
library only.

usage: measure_guiding.py [--time S] [--scenes a.json,b.glb] [--curve SCENE] [--out FILE.md]
"""
import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from measure_survival import efficiency_table, learning_curve  # noqa: E402

# (scene, width, height): the scenes' own resolutions (the glTF Cornell box renders the JSON
# one's image: measured once, as JSON).
SCENES = [
    ("assets/scenes/cornell-box.json", 512, 512),
    ("assets/scenes/veach-mis.json", 768, 512),
    ("assets/scenes/env-courtyard.json", 640, 320),
    ("assets/scenes/many-lights.json", 640, 400),
    ("assets/scenes/many-lights-rooms.json", 480, 300),
    ("assets/scenes/caustic.json", 320, 240),
    ("assets/scenes/interior.glb", 800, 533),
]
CONFIGS = [
    ("unguided", "--estimator best"),
    ("guided (learned mix)", "--estimator best --guiding sd-tree"),
    ("guided (fixed 0.5)", "--estimator best --guiding sd-tree --guide-mix fixed"),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time", type=float, default=10.0, help="seconds per render")
    ap.add_argument("--scenes", default="", help="comma-separated subset of the scenes")
    ap.add_argument("--curve", default="assets/scenes/caustic.json",
                    help="scene of the learning curve ('' for none)")
    ap.add_argument("--out", default="", help="also write the tables here (Markdown)")
    a = ap.parse_args()
    scenes = SCENES
    if a.scenes:
        keep = a.scenes.split(",")
        scenes = [s for s in SCENES if any(s[0].endswith(k) for k in keep)]
    tmp = tempfile.mkdtemp(prefix="guiding-")
    start = time.time()
    lines = [f"Equal time: {a.time:g} s per render, 2 threads, seeds 1 and 2; efficiency "
             "against unguided rendering.", ""] + efficiency_table(scenes, a.time, tmp, CONFIGS)
    if a.curve:
        w, h = next(((sw, sh) for s, sw, sh in SCENES if s.endswith(a.curve)), (160, 120))
        lines += [""] + learning_curve(a.curve, w, h, tmp, base=CONFIGS[0], other=CONFIGS[1])
    lines += ["", f"({time.time() - start:.0f} s)"]
    print("\n".join(lines))
    if a.out:
        with open(a.out, "w") as f:
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
