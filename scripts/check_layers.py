"""The folders of renderer/ are layers: a file may include headers of its own folder and of the
folders below it in LAYERS, never of a folder above it (so there are no cycles between them).
Checks every `#include "folder/..."` under the given renderer/ folder; prints each violation
as file:line and the include, and exits 1 if there is any.

The order, lowest first, and what each folder is:
  core        math, settings, random numbers, ray offsets: used everywhere, uses nothing
  io          files as bytes and images: errors, atomic writes, EXR, PNG, Radiance HDR
  sampling    warps, distributions, spherical triangles, the samplers
  textures    decoded images, glTF samplers and texture lookups
  materials   the material description and the BSDFs
  lights      emitters as data, the environment map, the light tree
  scene       the scene description, its loader and the render-ready Scene (Embree)
  learning    caches learned from the render: the spatial tree, learned roulette and splitting
  integrator  the path tracer, light selection and light sampling (they read the Scene)
  film        the accumulated image and its merge
  metrics     error metrics, convergence, image regions
  session     rendering a scene into a film over threads, convergence runs
  snapshot    saved renders: snapshot EXRs with their metadata, merging them, comparability

Usage: check_layers.py RENDERER_DIR"""
import os
import re
import sys

LAYERS = ["core", "io", "sampling", "textures", "materials", "lights", "scene", "learning",
          "integrator", "film", "metrics", "session", "snapshot"]

INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"/]+)/[^"]*"')


def main(argv):
    if len(argv) != 2:
        print(__doc__.splitlines()[-1], file=sys.stderr)
        return 2
    root = argv[1]
    rank = {name: i for i, name in enumerate(LAYERS)}
    problems = []
    for folder in sorted(os.listdir(root)):
        path = os.path.join(root, folder)
        if not os.path.isdir(path):
            continue
        if folder not in rank:
            problems.append(f"{path}: folder not in LAYERS (scripts/check_layers.py)")
            continue
        for dirpath, _, files in sorted(os.walk(path)):
            for name in sorted(files):
                if not name.endswith((".h", ".cpp")):
                    continue
                file = os.path.join(dirpath, name)
                with open(file, encoding="utf-8") as f:
                    for lineno, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        target = m.group(1)
                        if target not in rank:
                            problems.append(f"{file}:{lineno}: {line.strip()}: "
                                            f"folder {target}/ not in LAYERS")
                        elif rank[target] > rank[folder]:
                            problems.append(f"{file}:{lineno}: {line.strip()}: "
                                            f"{folder}/ includes {target}/, which is above it")
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} include(s) break the layer order "
              f"{' < '.join(LAYERS)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
