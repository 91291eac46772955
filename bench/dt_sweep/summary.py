"""Bin means of q (kPa) and eps_v (%) against eps_a from the q_<dt>_<damp>.txt files of
in.dt_sweep:  python summary.py DIR"""
import glob, os, sys
import numpy as np
BINS = [(0, .005), (.005, .01), (.01, .02), (.02, .03), (.03, .04)]
d = sys.argv[1] if len(sys.argv) > 1 else "."
rows = []
for f in glob.glob(os.path.join(d, "q_*.txt")):
    dt, dg = os.path.basename(f)[2:-4].split("_")[:2]
    a = np.loadtxt(f)
    if a.ndim < 2 or len(a) < 5:
        continue
    ea, ev, q = a[:, 1], a[:, 2], a[:, 3]
    qb = [q[(ea >= lo) & (ea < hi)].mean() / 1e3 if ((ea >= lo) & (ea < hi)).any() else np.nan for lo, hi in BINS]
    evb = ev[np.argmin(abs(ea - ea.max()))] * 100
    rows.append((float(dg), -float(dt), dt, dg, qb, evb, ea.max()))
rows.sort()
print("| dt (s) | grain damping | q bins " + " | ".join(f"{lo*100:g}-{hi*100:g} %" for lo, hi in BINS) + " | eps_v at end (%) | eps_a end |")
print("|---|---|" + "---|" * len(BINS) + "---|---|")
for _, _, dt, dg, qb, evb, eam in rows:
    print(f"| {dt} | {dg} | " + " | ".join(f"{v:.1f}" for v in qb) + f" | {evb:.2f} | {eam:.4f} |")
