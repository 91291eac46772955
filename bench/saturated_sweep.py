"""Summary of bench/saturated_sweep.sh runs: q and u at 2 % and 5 % axial strain, the shearing
loop's wall time and step cost, the fluid's largest kinetic energy.  usage: python
bench/saturated_sweep.py DIR [DIR ...] (each DIR holds sweep.txt and log.sweep)."""
import pathlib
import re
import sys

import numpy as np


def at(a, e):
    if a[-1, 1] < e - 5e-4:
        return None
    i = int(np.argmin(np.abs(a[:, 1] - e)))
    return a[i, 3] / 1e3, a[i, 5] / 1e3


for d in map(pathlib.Path, sys.argv[1:]):
    a = np.loadtxt(d / "sweep.txt")
    log = (d / "log.sweep").read_text()
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", log)
    t, n = float(loops[-1][0]), int(loops[-1][1])
    scr = (d / "screen.txt").read_text() if (d / "screen.txt").exists() else log
    nf = re.search(r"(\d+) fluid, (\d+) boundary particles", scr)
    row = [d.name, f"{nf.group(1)}+{nf.group(2)}", f"{t:.1f} s / {n} steps = {1e3 * t / n:.2f} ms"]
    for e in (0.02, 0.05):
        v = at(a, e)
        row.append("-" if v is None else f"q {v[0]:.1f}, u {v[1]:.2f}")
    row.append(f"{a[:, 12].max():.2g} J")
    print("| " + " | ".join(row) + " |")
