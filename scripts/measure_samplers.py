#!/usr/bin/env python3
"""Measures the samplers (issue 12 item 5) with paprsek's own commands and writes
docs/measurements/sampling.md (results first, then each section's method) and, in
docs/measurements/sampling/, the images and section 1's full table (relmse.md):

  1. relMSE of independent / sobol / zsobol / correlated against a long reference at 16, 64, 256
     and 1024 spp on six scene configurations, and the least-squares log-log slope;
  2. samples/s of each sampler on the Cornell box (512 x 512, 64 spp), median of 5 alternating rounds;
  3. the time each sampler needs to reach independent's 1024-spp relMSE, relative to independent;
  4. --light-sampling area / solid-angle / auto on the Cornell box (skipped with a note when the
     binary rejects the flag or when it does not change the image);
  5. 1, 2 and 4 spp of the Cornell box under each sampler, and their error images at 4 spp;
  6. where Russian roulette starts (--rr-start 1 to 5) against relMSE and instructions per sample;
  7. the expected relMSE of each sampler: the mean over 256 seeds of a 32 x 32 image.

usage: scripts/measure_samplers.py [--quick] [--doc-only | --light-only | --speed-only | --seeds-only]
Renders go to out/measure/samplers/ (not committed); references are cached there and reused.
--quick divides every sample count by 8 (a smoke run; its references are separate files).
--doc-only rewrites the doc from the figures the last run saved (out/measure/samplers/results.json);
--light-only measures section 4 (light sampling) again and rewrites the doc with the rest saved;
--speed-only and --seeds-only do the same for sections 2 and 7.
Run with the machine as quiet as possible: samples/s and the time ratios depend on it.
The measurement itself is in scripts/measure/ (samplers.py; the doc: samplers_doc.py).
"""
import json
import os
import sys
import time

from measure.common import TIMES, binary_info, binary_name, loadavg
from measure.samplers import (OUT, QUICK, convergence, images, light_sampling, over_seeds, roulette,
                              speeds)
from measure.samplers_doc import doc


def main():
    os.makedirs(OUT, exist_ok=True)
    saved = os.path.join(OUT, "results-quick.json" if QUICK else "results.json")

    def remeasure_speed(r):
        info = {"started": time.strftime("%Y-%m-%d %H:%M", time.gmtime()), "load0": loadavg(),
                "binary": binary_info()}
        r["spd"] = speeds()
        info["load1"] = loadavg()
        r["speed_info"] = info

    def remeasure_light(r):
        r["light"] = light_sampling(r["conv"])
        r["light"]["binary"] = binary_info()

    # Partial runs: one section again with this binary (or none), the rest from the last run.
    partial = {"--doc-only": None,  # rewrite the doc from the last run's figures, no rendering
               "--seeds-only": lambda r: r.setdefault("rr", {}).update(seeds=over_seeds()),  # section 7
               "--speed-only": remeasure_speed,  # section 2
               "--light-only": remeasure_light}  # section 4
    for flag, update in partial.items():
        if flag not in sys.argv:
            continue
        r = json.load(open(saved))
        TIMES.update(r["times"])
        if update:
            update(r)
            json.dump(r, open(saved, "w"), indent=1)
        doc(r["conv"], r["spd"], r["light"], r["imgs"], r["started"], r["wall"], r["load0"], r["load1"],
            r["binary"], r.get("rr"), speed_info=r.get("speed_info"),
            saved_binary_name=r.get("binary_name"))
        return
    t_start = time.time()
    started = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    load0, binary = loadavg(), binary_info()
    conv = convergence()
    spd = speeds()
    print("samples/s", {s: round(v, 3) for s, v in spd[1].items()}, flush=True)
    light = light_sampling(conv)
    print("light sampling:", light.get("skip", "measured"), flush=True)
    imgs = images()
    rr = roulette(conv)
    seeds = over_seeds()
    rr["seeds"] = seeds
    if binary_info()[0] != binary[0]:
        print("warning: the binary changed during the run", file=sys.stderr)
        binary = (binary[0] + " (rebuilt during the run, to " + binary_info()[0] + ")", binary[1])
    wall, load1 = time.time() - t_start, loadavg()
    json.dump({"conv": conv, "spd": spd, "light": light, "imgs": imgs, "started": started, "wall": wall,
               "load0": load0, "load1": load1, "binary": binary, "binary_name": binary_name(),
               "times": TIMES, "rr": rr},
              open(saved, "w"), indent=1)
    doc(conv, spd, light, imgs, started, wall, load0, load1, binary, rr)
    print(f"total {(time.time() - t_start) / 60:.1f} min", flush=True)


if __name__ == "__main__":
    main()
