"""docs/measurements/sampling.md (and sampling/relmse.md, section 1's full table) from the figures
of measure/samplers.py (a run's, or the ones scripts/measure_samplers.py saved): the results
first, the goals and then each section's tables, then each section's method."""
import math
import os

from measure.common import TIMES, binary_name, built_after, fmt, machine
from measure.samplers import DOCS, IMAGES, QUICK, REF_SEED, SAMPLERS, SPPS, ratio_se, ref_path, spp


SECTIONS = range(1, 8)
TITLES = {1: "1. relMSE against spp", 2: "2. Samples per second", 3: "3. Time to independent's error",
          4: "4. Light sampling (`--light-sampling area|solid-angle|auto`)", 5: "5. Images",
          6: "6. Where Russian roulette starts (`--rr-start`)", 7: "7. Expected relMSE: the mean over seeds"}
METHOD_TITLES = {1: "Section 1: relMSE against spp", 2: "Section 2: samples per second",
                 3: "Section 3: time to independent's error", 4: "Section 4: light sampling",
                 5: "Section 5: the images' error structure", 6: "Section 6: where roulette starts",
                 7: "Section 7: the mean over seeds"}
HEAD_RESULTS = ("Each section's method (what its tables hold and how they were measured) is under "
                "[Method](#method), by the same number; the full relMSE table of section 1 is in "
                "[sampling/relmse.md](sampling/relmse.md).")
# docs/measurements/sampling/relmse.md: section 1's table of every configuration and sampler.
TABLE1_HEAD = ["# Samplers: relMSE against spp, every configuration and sampler", "",
               "The full table of section 1 of [sampling.md](../sampling.md) (its date, machine, binary "
               "and method are there): relMSE of the whole image against the reference, and the "
               "least-squares slope of log relMSE against log spp.", ""]


# Written after looking at the images (they do not depend on --quick: 1, 2 and 4 spp, seed 5).
OBSERVED = [
    "What the images show (looked at in full and as 64 x 64 crops of the back wall at 4x):",
    "",
    "- independent, sobol and zsobol: per-pixel speckle at 1, 2 and 4 spp, less of it at each step.",
    "  At the strip's size the three look alike. In the crops, sobol's and zsobol's speckle is a",
    "  little less dense than independent's at 4 spp; zsobol's bright pixels at 1 spp are spread",
    "  a little more evenly than sobol's (fewer adjacent pairs), which the neighbour",
    "  correlation above puts in numbers; the difference is not obvious to the eye at 1:1.",
    "- correlated: no per-pixel noise. The image is built from flat patches with straight, sharp",
    "  edges: bright wedges on the walls and ceiling and dark shadow-like areas, one set per",
    "  sample, because every pixel takes the same light points and bounce directions. At 1 spp the",
    "  edges of the blocks are stair-stepped (the same sub-pixel position in every pixel, no",
    "  anti-aliasing). Its error image is made of the same large sharp-edged areas of high and",
    "  low error; the other three error images are fine-grained.",
]


def doc(conv, spd, light, imgs, started, wall, load0, load1, binary, rstart=None, speed_info=None,
        saved_binary_name=None):
    """Writes docs/measurements/sampling.md. `speed_info`: when section 2 was measured again on its
    own (`--speed-only`), its time, load and binary; `saved_binary_name`: the binary as the saved
    run named it (partial reruns may use another)."""
    got, med, nspd, cpu = spd
    # The report's blocks: the head (when, where, which binary, the command), then the results
    # of each section and the goals, then each section's method; assembled at the end.
    res = {k: [] for k in SECTIONS}
    met = {k: [] for k in SECTIONS}
    lines = head = [
        "# Samplers: independent, sobol, zsobol, correlated (issue 12 item 5)",
        "",
    ]
    if QUICK:
        lines += ["**Smoke run (`--quick`): every sample count divided by 8. Not the measurement.**", ""]
    lines += [
        f"Date: {started} (UTC). Machine: {machine()}, shared with other jobs, "
        f"{'busy' if max(float(load0.split()[0]), float(load1.split()[0])) > 2.5 else 'quiet'}: load average",
        f"(1 / 5 / 15 min) {load0} at the start and {load1} at the end, on 2 cores. Every render uses",
        "`--threads 2`" + ("; with the other jobs running, the renders got part of the 2 cores, and the "
                           "share changed during the run (see the spread of the runs in section 2)."
                           if max(float(load0.split()[0]), float(load1.split()[0])) > 2.5 else "."),
        f"Binary: {binary_name(saved_binary_name)} built at {binary[0]} (UTC)"
        + ("" if "rebuilt" in binary[0] else ", not rebuilt during the run") + " (`--version`",
        f"gives no commit id). The branch's HEAD at the start of the run was {binary[1]}; commits made after",
        f"the build: {built_after(binary[0].split(' (')[0])}.",
        "",
        "Rerun (from the repository root; references are cached in `out/measure/samplers/` and reused):",
        "",
        "    python3 scripts/measure_samplers.py",
        "",
        f"Total wall time of this run: {wall / 60:.1f} min (references rendered in this run:",
        f"{TIMES['references'] / 60:.1f} min; other renders {TIMES['renders'] / 60:.1f} min; merges and compares",
        f"{(TIMES.get('merges', 0) + TIMES.get('compares', 0)) / 60:.1f} min). The references were rendered once",
        "before (wall seconds, each on the 2 busy cores): " + ref_seconds(conv) + ".",
    ]
    lines = met[1]
    lines += [
        "relMSE (tev's definition, `paprsek compare`) of the whole image against a reference rendered",
        f"with `paprsek reference SCENE --spp N --sampler sobol --seed {REF_SEED}`; the measured renders use",
        "other seeds (one per scene and sampler). The 16-, 64-, 256- and 1024-spp images of independent,",
        "sobol and correlated are prefixes of one render: the sample ranges [0,16), [16,64), [64,256),",
        "[256,1024) rendered with `--first-sample` and combined with `paprsek merge`, which is exactly the",
        "render of the union. zsobol is rendered once per count with `--sampler-spp` equal to the count.",
        "Slope: least-squares fit of log relMSE against log spp over the four points.",
        "Resolutions are a quarter of the pixels of the issue's suggestion (so that the references",
        "fit the time budget on this machine): Cornell 128 x 128, Veach 192 x 128, env-courtyard",
        "160 x 80, many-lights 160 x 100.",
    ]
    counts = [spp(n) for n in SPPS]
    lines = table1 = list(TABLE1_HEAD)
    lines += ["| scene | sampler | " + " | ".join(f"{n} spp" for n in counts) + " | slope |",
              "|---|---|" + "---|" * len(counts) + "---|"]
    for key, r in conv.items():
        for s in SAMPLERS:
            p = r["per"][s]
            lines.append(f"| {key} | {s} | " + " | ".join(fmt(v) for v in p["rel"]) + f" | {p['fit'][1]:.2f} |")
    lines = met[1]
    lines += ["", "Reference noise: `paprsek compare` estimates the relMSE the reference's own noise adds from",
              "its per-pixel sample variance, as if its samples were independent. For a sobol reference",
              "this overstates its noise (sobol's error falls faster than 1/N). Share of the measured",
              "relMSE of the sobol render at the largest count:", "",
              f"| scene | reference | resolution | reference noise relMSE (compare) | share of sobol {counts[-1]} spp "
              f"| share of independent {counts[-1]} spp | sobol fit at the reference's spp | its share of sobol {counts[-1]} spp |",
              "|---|---|---|---|---|---|---|---|"]
    for key, r in conv.items():
        ns, ni = r["per"]["sobol"]["noise"][-1], r["per"]["independent"]["noise"][-1]
        a, b = r["per"]["sobol"]["fit"]
        ext = math.exp(a + b * math.log(r["nref"]))
        lines.append(f"| {key} | {r['nref']} spp | {r['res'][0]} x {r['res'][1]} | {ns[0]:.3g} | {ns[1]:.1f} % "
                     f"| {ni[1]:.1f} % | {ext:.3g} | {100 * ext / r['per']['sobol']['rel'][-1]:.1f} % |")
    lines += ["", "The last two columns: the relMSE a sobol render of the reference's spp would have by the",
              "sobol fit above (extrapolated), an estimate of the reference's own error that does not assume",
              "independent samples. Both are added to every measured relMSE, so they flatten the measured",
              "slopes at the high counts."]
    nonmono = [f"{key} {s} ({', '.join(fmt(v) for v in r['per'][s]['rel'])})" for key, r in conv.items()
               for s in SAMPLERS if any(b >= a for a, b in zip(r["per"][s]["rel"], r["per"][s]["rel"][1:]))]
    lines = res[1]
    lines += [f"Ratios of relMSE at {counts[1]} and {counts[-1]} spp:", "",
              f"| scene | sobol / independent ({counts[1]}) | ({counts[-1]}) | zsobol / sobol ({counts[1]}) | ({counts[-1]}) "
              f"| correlated / independent ({counts[1]}) | ({counts[-1]}) |",
              "|---|---|---|---|---|---|---|"]
    ratios = {}
    for key, r in conv.items():
        p = r["per"]
        q = lambda a, b, i: p[a]["rel"][i] / p[b]["rel"][i]
        ratios[key] = {"si": [q("sobol", "independent", i) for i in range(4)],
                       "zs": [q("zsobol", "sobol", i) for i in range(4)],
                       "ci": [q("correlated", "independent", i) for i in range(4)]}
        rr = ratios[key]
        lines.append(f"| {key} | {rr['si'][1]:.3f} | {rr['si'][3]:.3f} | {rr['zs'][1]:.3f} | {rr['zs'][3]:.3f} "
                     f"| {rr['ci'][1]:.3f} | {rr['ci'][3]:.3f} |")
    lines += ["", "relMSE not falling at every step: " + ("; ".join(nonmono) if nonmono else "none") + "."]

    nr = len(got["independent"])
    runs = " / ".join(str(i + 1) for i in range(nr))
    lines = met[2]
    lines += [f"Cornell box at its own 512 x 512, {nspd} spp, `--threads 2`; the four samplers run in turn, {nr}",
              "rounds. Wall clock: Msamples/s from each render's final progress line. CPU: samples over",
              "the process's user + system CPU seconds (scene load included), which the other jobs on",
              f"the machine change less than the wall-clock figure. Medians of the {nr}; the last column is the",
              "median of the rounds' own ratios (a round's renders ran minutes apart at most)."]
    lines = res[2]
    if speed_info:
        lines += ["", f"Measured again on its own (`--speed-only`) at {speed_info['started']} (UTC), load average "
                  f"{speed_info['load0']} before and {speed_info['load1']} after, with the binary built at "
                  f"{speed_info['binary'][0]} (UTC; HEAD {speed_info['binary'][1]}), "
                  + ("the one of the other sections." if speed_info['binary'][0] == binary[0]
                     else "not the one of the other sections.")]
    lines += ["",
              f"| sampler | wall Msamples/s, runs {runs} | median | / independent "
              f"| Msamples per CPU s, runs {runs} | median | / independent | / independent, per round |",
              "|---|---|---|---|---|---|---|---|"]
    for s in SAMPLERS:
        v = [x[1] for x in got[s]]
        c = [x[2] for x in got[s]]
        per = sorted(a / b for a, b in zip(c, [x[2] for x in got["independent"]]))
        lines.append(f"| {s} | {' / '.join(f'{x:.2f}' for x in v)} | {med[s]:.3f} | {med[s] / med['independent']:.3f} "
                     f"| {' / '.join(f'{x:.3f}' for x in c)} | {cpu[s]:.3f} | {cpu[s] / cpu['independent']:.3f} "
                     f"| {per[len(per) // 2]:.3f} |")

    lines = met[3]
    lines += [f"From each sampler's fit in section 1: the spp at which it reaches the relMSE of independent's fit",
              f"at {counts[-1]} spp, and that spp divided by its samples/s, relative to independent. Samples/s:",
              "for the Cornell box rows, the medians of section 2 (512 x 512, per CPU second and wall clock) and the",
              "speed of the convergence renders themselves (all their samples over all their seconds, one run",
              "each, on the busy machine); for the other scenes the latter only. spp outside",
              f"[{counts[0]}, {counts[-1]}] are extrapolated along the fit (marked *)."]
    lines = res[3]
    lines += ["| scene | speeds from | " + " | ".join(f"{s}: spp, time ratio" for s in SAMPLERS) + " |",
              "|---|---|" + "---|" * len(SAMPLERS)]
    tte = {}
    for key, r in conv.items():
        p = r["per"]
        ai, bi = p["independent"]["fit"]
        target = ai + bi * math.log(counts[-1])
        need = {s: math.exp((target - p[s]["fit"][0]) / p[s]["fit"][1]) for s in SAMPLERS}
        sources = [("convergence renders", {s: p[s]["speed"] for s in SAMPLERS})]
        if key.startswith("cornell"):
            sources[:0] = [("section 2, CPU", cpu), ("section 2, wall", med)]
        for name, sp in sources:
            tr = {s: (need[s] / sp[s]) / (need["independent"] / sp["independent"]) for s in SAMPLERS}
            tte.setdefault(key, tr)
            cells = []
            for s in SAMPLERS:
                mark = "*" if need[s] < counts[0] * 0.999 or need[s] > counts[-1] * 1.001 else ""
                cells.append(f"{need[s]:.0f}{mark}, {tr[s]:.3f}")
            lines.append(f"| {key} | {name} | " + " | ".join(cells) + " |")

    lines = res[4]
    if "skip" in light:
        lines += ["Skipped: " + light["skip"]]
    else:
        w, h = light["res"]
        px = light["pix"]
        if "binary" in light:
            lines += [f"Measured with the binary built at {light['binary'][0]} (HEAD {light['binary'][1]}), "
                      "after the rest of this page."]
        met[4] += [f"Cornell box {w} x {h}, {light['n']} spp, against the section-1 references (area sampling;",
                  "the three modes are unbiased, so they share the reference). Ceiling region: the image box",
                  f"{light['box']} (fractions; pixels x {px[0]}..{px[2]}, y {px[1]}..{px[3]}): the ceiling from 100 units",
                  "in front of the light to the back wall and 100 units either side of it, and the top 100",
                  "units of the back wall. It is where points are nearest the light, where area and",
                  "solid-angle sampling differ most. The ceiling is in the light's plane, so it gets no direct",
                  "light; in the direct-only rows the box's error comes from the back wall and the light."]
        lines += ["", "| paths | sampler | light sampling | relMSE whole image | relMSE ceiling | Msamples/s |",
                  "|---|---|---|---|---|---|"]
        for row in light["rows"]:
            if row[0] == "large-emitter":
                continue
            lines.append(f"| {'direct only' if row[0] == 'cornell-direct' else 'full'} | {row[1]} | {row[2]} | "
                         f"{fmt(row[3])} | {fmt(row[4])} | {row[5]:.2f} |")
        large = [r for r in light["rows"] if r[0] == "large-emitter"]
        if large:
            lw, lh, ln = light["large"]
            lines += ["", f"A large emitter close to a surface (`out/measure/samplers/large-emitter.json`, written by",
                      "this script): a 1 x 1 emitting square 0.1 above a diffuse floor, seen from above at an",
                      f"angle, direct light only, {lw} x {lh}, {light['n']} spp, against a {ln}-spp sobol reference:", "",
                      "| sampler | light sampling | relMSE whole image | Msamples/s |", "|---|---|---|---|"]
            for row in large:
                lines.append(f"| {row[1]} | {row[2]} | {fmt(row[3])} | {row[5]:.2f} |")

    lines = res[5]
    lines += ["Cornell box 256 x 256 at 1, 2 and 4 spp (rows, top to bottom); columns left to right:",
              "independent, sobol, zsobol (`--sampler-spp` = the spp), correlated. Seed 5.", "",
              "![1, 2, 4 spp per sampler](sampling/cornell-1-2-4spp.png)", ""]
    if imgs["error_png"]:
        lines += [f"Relative squared error at 4 spp against a {imgs['ref_n']}-spp reference at 256 x 256",
                  "(`paprsek compare --error-png`, log10 from -6 to 0), same column order; relMSE of",
                  "the 4-spp images: " + ", ".join(f"{s} {fmt(imgs['err4'][s])}" for s in SAMPLERS) + ".", "",
                  "![relative squared error at 4 spp](sampling/cornell-error-4spp.png)", ""]
    st = imgs["structure"]
    met[5] += ["Error structure, from the 8-bit PNGs: for each sampler and spp a second render with seed 6;",
              "of the luminance difference of the two (which has the error's spatial structure, without",
              "the reference and without the tone curve's bias): the correlation of horizontal and",
              "vertical neighbours, and the variance of its 4 x 4-pixel block means times 16 over its",
              "variance. Independent pixels give 0 and 1; blue noise gives below 0 and below 1; clumped",
              "error above. (8-bit values clip at 255, which caps bright outliers equally for all.)"]
    lines += ["| sampler | neighbour correlation 1 spp | 2 spp | 4 spp | 4 x 4 block variance ratio 1 spp | 2 spp | 4 spp |",
              "|---|---|---|---|---|---|---|"]
    for s in SAMPLERS:
        v = [st[f"{s} {n}"] for n in [1, 2, 4]]
        lines.append(f"| {s} | " + " | ".join(f"{x[0]:.3f}" for x in v) + " | "
                     + " | ".join(f"{x[1]:.3f}" for x in v) + " |")
    lines += [""] + OBSERVED

    if rstart:
        met[6] += [f"The default sampler (sobol), albedo roulette, {rstart['n']} spp, mean relMSE of two seeds against the",
                  "section-1 references (roulette is unbiased wherever it starts: one reference serves",
                  "all), and the work per sample in instructions of the render workers (callgrind, 1",
                  "thread, 4 spp: the machine's other jobs do not change it). Efficiency 1 / (relMSE x",
                  "instructions per sample), relative to `--rr-start 1`, the lecture's (roulette from the",
                  "first hit)."]
        lines = res[6]
        lines += ["| scene | rr-start | relMSE | instructions per sample | efficiency / rr-start 1 |",
                  "|---|---|---|---|---|"]
        base = {}
        for key, st, rel, ins in rstart["rows"]:
            if st == 1:
                base[key] = rel * ins if ins else None
            eff = f"{base[key] / (rel * ins):.2f}" if ins and base.get(key) else "n/a (no valgrind)"
            lines.append(f"| {key} | {st} | {fmt(rel)} | {ins:.0f} | {eff} |" if ins else
                         f"| {key} | {st} | {fmt(rel)} | n/a | {eff} |")
        lines += ["", "With albedo roulette from the first hit, a quarter to a third of the paths on the",
                  "Cornell box end at their first bounce, and the survivors carry the indirect light of",
                  "the others. Starting at the third vertex costs more rays per sample but removes that",
                  "noise where indirect light matters; on Veach's scene, lit almost only directly, the",
                  "extra bounces cost more than they return. `render`, `view`, `reference` and `converge`",
                  "start at 3 (`cli::kDefaultRrStart`); `--rr-start 1` is the lecture's setting."]
    seeds = (rstart or {}).get("seeds")
    if seeds:
        g = {k: tuple(v) for k, v in seeds["got"].items()}
        met[7] += [f"One image's relMSE is one draw; with `correlated` (one error shared by all pixels) and",
                  f"`zsobol` (neighbours' errors anti-correlated) it scatters widely between seeds. The mean",
                  f"over {seeds['n']} seeds of the Cornell box at {seeds['res'][0]} x {seeds['res'][1]}, "
                  f"path tracing, {seeds['spp']} spp, the defaults otherwise",
                  "(`--seed 1000...`), against a 16384-spp sobol reference, with the standard error of the mean:"]
        lines = res[7]
        lines += ["| sampler | mean relMSE | standard error |", "|---|---|---|"]
        for smp in SAMPLERS:
            lines.append(f"| {smp} | {fmt(g[smp][0])} | {fmt(g[smp][1])} |")
        zs, zse = ratio_se(g["zsobol"], g["sobol"])
        ci, cse = ratio_se(g["correlated"], g["independent"])
        si, sse = ratio_se(g["sobol"], g["independent"])
        lines += ["", f"zsobol / sobol {zs:.3f} +- {zse:.3f}; correlated / independent {ci:.3f} +- {cse:.3f}; "
                      f"sobol / independent {si:.3f} +- {sse:.3f}."]

    lines = goals = []
    cd, cf = ratios["cornell-direct"], ratios["cornell"]
    p = conv["cornell-direct"]["per"]["sobol"]
    end_slope = math.log(p["rel"][3] / p["rel"][0]) / math.log(counts[3] / counts[0])

    def goal(text, ok, detail):
        lines.append(f"- {text}: {'met' if ok else 'not met'}. {detail}")

    goal(f"sobol relMSE >= 10x lower than independent, Cornell direct only, {counts[1]} spp", 1 / cd["si"][1] >= 10,
         f"Factor {1 / cd['si'][1]:.2f}" + ("." if 1 / cd["si"][1] >= 10 else f", {10 - 1 / cd['si'][1]:.2f} short of 10."))
    goal(f"sobol relMSE >= 3x lower than independent, Cornell path tracing, {counts[1]} spp", 1 / cf["si"][1] >= 3,
         f"Factor {1 / cf['si'][1]:.2f}" + ("." if 1 / cf["si"][1] >= 3 else f", {3 - 1 / cf['si'][1]:.2f} short of 3."))
    if "cornell-rr1" in conv:
        old_default = conv["cornell-rr1"]["per"]["independent"]["rel"][1]
        new_default = conv["cornell"]["per"]["sobol"]["rel"][1]
        f_def = old_default / new_default
        lines.append(f"- The same, but the product's defaults against its defaults before (sobol with "
                     f"roulette from the third vertex against independent with roulette from the first "
                     f"hit, the lecture's estimator): factor {f_def:.2f} ({fmt(old_default)} -> "
                     f"{fmt(new_default)}). Sampler against sampler with roulette from the first hit "
                     f"(`cornell-rr1`): {1 / ratios['cornell-rr1']['si'][1]:.2f}.")
    sl = p["fit"][1]
    goal(f"sobol slope steeper than -1.3, Cornell direct only, {counts[0]} to {counts[-1]} spp", sl < -1.3,
         f"Least-squares slope {sl:.2f}, endpoint slope {end_slope:.2f}.")
    worst = max(((k, i, r["zs"][i]) for k, r in ratios.items() for i in range(4)), key=lambda t: abs(t[2] - 1))
    at64 = [(k, r["zs"][1]) for k, r in ratios.items()]
    lines.append("- zsobol / sobol in the single images of section 1 (one draw each, not the expected error; "
                 "the goal's measurement is section 7, below): "
                 f"at {counts[1]} spp " + ", ".join(f"{k} {v:.3f}" for k, v in at64)
         + f"; furthest from 1 over all scenes and counts: {worst[0]} at {counts[worst[1]]} spp, {worst[2]:.3f}.")
    worst = max(((k, i, r["ci"][i]) for k, r in ratios.items() for i in range(4)), key=lambda t: abs(t[2] - 1))
    at64 = [(k, r["ci"][1]) for k, r in ratios.items()]
    lines.append("- correlated / independent in the single images of section 1 (one draw each): "
                 f"at {counts[1]} spp " + ", ".join(f"{k} {v:.3f}" for k, v in at64)
         + f"; furthest from 1: {worst[0]} at {counts[worst[1]]} spp, {worst[2]:.3f}.")
    seeds = (rstart or {}).get("seeds")
    if seeds:
        g = {k: tuple(v) for k, v in seeds["got"].items()}
        for text, a, b in [("zsobol within 10 % of sobol", "zsobol", "sobol"),
                           ("correlated within 10 % of independent", "correlated", "independent")]:
            r, se = ratio_se(g[a], g[b])
            goal(f"{text}, expected relMSE (section 7, mean of {seeds['n']} seeds)", abs(r - 1) <= 0.10,
                 f"{a} / {b} {r:.3f} +- {se:.3f}.")
    for name, sp in [("per CPU second", cpu)]:  # wall clock: section 2 (it follows the machine's load)
        rs = sp["sobol"] / sp["independent"]
        goal(f"sobol samples/s >= 95 % of independent (Cornell 512 x 512, {name})", rs >= 0.95,
             f"{100 * rs:.1f} %" + ("." if rs >= 0.95 else f", {100 * (0.95 - rs):.1f} points short."))
    lines += ["", "Reading the goals:", "",
              "- Each relMSE above is one image, one realisation. With `correlated` every pixel shares",
              "  one error, and with `zsobol` neighbours' errors are anti-correlated, so one image's",
              "  relMSE scatters far more between seeds than an `independent` or `sobol` image's does: their",
              "  single-image ratios above say little about the expected error.",
              "  In expectation the per-pixel error is the same by construction: correlated draws the",
              "  independent stream of pixel 0 in every pixel, and zsobol gives every pixel an aligned",
              "  block of an Owen-scrambled (0,2)-sequence, as sobol does. `tests/sampler_test.cpp` checks",
              "  both: over 20000 seeds correlated's mean squared error equals independent's within 5 %",
              "  (`CorrelatedPixelsHaveTheSameMeanSquaredErrorAsIndependentOnes`), and over 4096 pixels",
              "  zsobol's and sobol's are both 8-20x below independent's (`LowDiscrepancyEstimatesAre",
              "  UnbiasedAndMoreAccurate`). Section 7 measures the 10 % goals on the Cornell box: the",
              "  mean relMSE over 256 seeds.",
              "- Path tracing: the pairs (the direction leaving a vertex with the next vertex's light",
              "  sample, one 4D point) stratify each bounce's direct light jointly, but a path of k",
              "  vertices draws k pairs padded against each other, and the light a bounce brings back",
              "  from further vertices converges near the independent rate: the sampler alone gains",
              "  about 2x on the full Cornell box, against 10x and more with direct light only. The",
              "  rest of the gap to a production renderer on this scene was the roulette (section 6).",
              "  [sampling-depth.md](sampling-depth.md) (`scripts/measure_depths.py`) splits the gain by",
              "  path depth and roulette start: 14x with direct light only, 2.2x on the one-bounce",
              "  indirect light (a discontinuous 4D integrand), 2.6x on full paths at 64 x 64."]
    # Results first (the goals, then each section's tables), then each section's method.
    out = head + ["", HEAD_RESULTS, "", "## Results", "", "### Goals", ""] + goals + [""]
    for k in SECTIONS:
        if strip(res[k]):
            out += ["### " + TITLES[k], ""] + strip(res[k]) + [""]
    out += ["## Method", ""]
    for k in SECTIONS:
        if strip(met[k]):
            out += ["### " + METHOD_TITLES[k], ""] + strip(met[k]) + [""]
    os.makedirs(IMAGES, exist_ok=True)
    with open(os.path.join(DOCS, "sampling.md"), "w") as f:
        f.write("\n".join(out[:-1]) + "\n")
    with open(os.path.join(IMAGES, "relmse.md"), "w") as f:
        f.write("\n".join(table1) + "\n")
    print("wrote docs/measurements/sampling.md and sampling/relmse.md")


def strip(block):
    """A block without its leading and trailing empty lines."""
    a, b = 0, len(block)
    while a < b and block[a] == "":
        a += 1
    while b > a and block[b - 1] == "":
        b -= 1
    return block[a:b]


def ref_seconds(conv):
    refs = [(k, r["ref"]) for k, r in conv.items()] + [("cornell 256 x 256", ref_path("cornell", 256, 256, spp(1024)))]
    got = []
    for k, path in refs:
        try:
            got.append(f"{k} {open(path[:-4] + '.seconds').read().strip()} s")
        except OSError:
            got.append(f"{k} (not recorded)")
    return ", ".join(got)
