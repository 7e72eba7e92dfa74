"""Running paprsek from the measurement scripts, and what their reports say about a run: the
machine, the binary, its load; least-squares log-log fits; the relative variance of a render
estimated from two seeds. Standard library only."""
import math
import os
import re
import resource
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PAPRSEK = os.environ.get("PAPRSEK", os.path.join(ROOT, "build", "app", "paprsek"))

# Wall seconds spent per kind of run ("references", "renders", "merges", "compares"), for the
# reports' account of a measurement's time.
TIMES = {"references": 0.0, "renders": 0.0}
LAST_CPU = [0.0]  # CPU seconds (user + system) of the last paprsek run


# The committed scenes at sizes small enough for a few seconds per render to mean something
# (measure_defaults.py, measure_survival.py).
SMALL_SCENES = [
    ("assets/scenes/cornell-box.json", 128, 128),
    ("assets/scenes/veach-mis.json", 192, 128),
    ("assets/scenes/env-courtyard.json", 160, 80),
    ("assets/scenes/many-lights.json", 160, 100),
    ("assets/scenes/many-lights-rooms.json", 160, 100),
    ("assets/scenes/cornell-box.glb", 128, 128),
    ("assets/scenes/interior.glb", 192, 128),
    ("assets/scenes/caustic.json", 160, 120),
]


def cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(args, kind="renders"):
    """`paprsek ARGS` from the repository root: (stdout, stderr, wall seconds); exits naming the
    command and its messages if it fails."""
    t0, c0 = time.time(), cpu_children()
    p = subprocess.run([PAPRSEK] + args, cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"paprsek {' '.join(args)} failed:\n{p.stderr}")
    dt = time.time() - t0
    LAST_CPU[0] = cpu_children() - c0
    TIMES[kind] = TIMES.get(kind, 0.0) + dt
    return p.stdout, p.stderr, dt


def try_run(args):
    """`paprsek ARGS`, failing or not: (exit status, stderr)."""
    p = subprocess.run([PAPRSEK] + args, cwd=ROOT, capture_output=True, text=True)
    return p.returncode, p.stderr


def progress_figures(stderr):
    """(seconds, Msamples/s, Mrays/s) of the last progress line `paprsek render` printed."""
    line = [l for l in stderr.splitlines() if l.startswith("spp ")][-1]
    m = re.search(r"\| ([0-9.]+) Msamples/s \| ([0-9.]+) Mrays/s \| (.*?)( \||$)", line)
    secs = m.group(3).strip()
    if secs.endswith(" s"):
        seconds = float(secs[:-2])
    else:
        mm = re.match(r"(\d+)m (\d+)s", secs)
        seconds = 60 * int(mm.group(1)) + int(mm.group(2))
    return seconds, float(m.group(1)), float(m.group(2))


def two_seed_variance(a, b, ref):
    """The relative variance of one render, estimated from two renders `a` and `b` of different
    seeds (per-pixel values): mean over pixels of ((a - b)^2 / 2) / (ref^2 + 0.01), relMSE's
    weighting (metrics/error_metrics.h), with `ref` a per-pixel mean that neither a reference's
    own noise nor a bias enters."""
    n = len(ref)
    return sum((a[i] - b[i]) ** 2 / (2 * (ref[i] * ref[i] + 0.01)) for i in range(n)) / n


def fit(xs, ys):
    """Least-squares line through (log x, log y): (intercept, slope)."""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    b = sum((a - mx) * (c - my) for a, c in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)
    return my - b * mx, b


def fmt(x):
    return f"{x:.3g}"


def machine():
    model = "unknown CPU"
    try:
        for l in open("/proc/cpuinfo"):
            if l.startswith("model name"):
                model = l.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{os.cpu_count()}-core VM ({model})"


def built_after(mtime):
    """How many commits came after the binary's build time (and the oldest of them)."""
    out = subprocess.run(["git", "log", f"--since={mtime} +0000", "--format=%h"], cwd=ROOT,
                         capture_output=True, text=True).stdout.split()
    return f"{len(out)} (oldest {out[-1]})" if out else "none"


def binary_name(saved=None):
    """The binary as a report names it: `saved` (a saved run's, since partial reruns may use
    another binary), else PAPRSEK relative to the repository."""
    if saved:
        return saved
    rel = os.path.relpath(PAPRSEK, ROOT)
    return f"`{rel}`" if not rel.startswith("..") else "a copy of the build's `paprsek` (`PAPRSEK=`)"


def loadavg():
    return " / ".join(open("/proc/loadavg").read().split()[:3])


def binary_info():
    """(the binary's build time, UTC; the repository's HEAD, short)."""
    t = time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime(os.path.getmtime(PAPRSEK)))
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True).stdout.strip()
    return t, head


def provenance(command, started, load0):
    """The line a report opens with: when (UTC), on what machine and load, with which binary
    and commit, and the command that reruns it."""
    built, head = binary_info()
    return (f"Date: {started} (UTC). Machine: {machine()}, load average {load0} at the start. "
            f"Binary: {binary_name()} built at {built} (UTC; HEAD {head or 'unknown'}). "
            f"Rerun: `{command}`.")
