"""Error against run time of the saturated quick undrained test (bench/saturated_sweep.sh
runs at dt 1.5e-6 s, 1 rank): q and u at 2 % and 5 % axial strain against the shearing
loop's wall time to 5 % (Loop time of the shearing run), each relative to the finest setting (h = 3.5 mm, dx = 1.75 mm).
usage: python bench/saturated_sweep_plot.py [DIR] [OUT.png]
(DIR default bench/saturated_sweep/dt1.5e-6, OUT default bench/saturated_sweep.png)"""
import pathlib
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np

here = pathlib.Path(__file__).resolve().parent
root = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else here / "saturated_sweep" / "dt1.5e-6"
out = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else here / "saturated_sweep.png"
REF = "h3.5_dx1.75_e20"


def point(d):
    a = np.loadtxt(d / "sweep.txt")
    t, n = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps",
                      (d / "log.sweep").read_text())[-1]
    vals = []
    for e in (0.02, 0.05):
        i = int(np.argmin(np.abs(a[:, 1] - e)))
        vals += [a[i, 3], a[i, 5]]
    return float(t), np.array(vals)


runs = {d.name: point(d) for d in sorted(root.iterdir()) if (d / "sweep.txt").exists()}
ref = runs[REF][1]
fig, axs = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
for ax, k, lab in ((axs[0], 0, "q"), (axs[1], 1, "u")):
    for name, (c, v) in runs.items():
        for j, (e, m) in enumerate(((2, "o"), (5, "s"))):
            err = abs(v[2 * j + k] / ref[2 * j + k] - 1) * 100
            ax.semilogx(c, err, m, color="C0" if e == 2 else "C1",
                        label=f"{e} %" if name == REF else None)
            if e == 5:
                ax.annotate(name, (c, err), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.axhline(12, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("shearing loop to 5 %, s (1 rank)")
    ax.set_title(f"{lab}: |relative difference| to {REF} (%)")
    ax.legend(title="axial strain")
axs[0].set_ylabel("%")
fig.tight_layout()
fig.savefig(out, dpi=120)
for name, (c, v) in runs.items():
    print(name, f"{c:.1f} s", " ".join(f"{x / r - 1:+.3f}" for x, r in zip(v, ref)))
