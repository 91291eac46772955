"""Post-processing of triaxial runs: curves, stress paths, pore-pressure maps, summary.json.

    python -m demsph.plots RUN_DIR_OR_FILES... [--out DIR] [--snapshots DUMP ...]
                           [--strains 0.01,0.03,0.05] [--column f_und] [--h 6.97e-3]

Inputs are the ``fix print`` files of examples/triaxial_undrained (columns ``step eps_a
eps_v q p_eff u ...``) and examples/triaxial_drained (``step eps_a eps_v q p_eff sigma1
...``): the column names come from the file's ``#`` title line; a directory stands for its
``*.txt`` files that have such a title (dense.txt, loose.txt, ...), and a run directory
of demsph.triaxial also for its fluid snapshots (field.dump or field.h5, when no
--snapshots are given).  Lines repeated at the
same step (the first output of each ``run`` of a chunked shearing) are kept once.

Writes into --out (default: RUN_DIR/plots, or ./plots for files):

* ``q_u.png``: q against eps_a (and u against eps_a for undrained runs);
* ``eps_v.png``: eps_v against eps_a;
* ``stress_path.png``: (p', q) with the fitted critical-state line q = M p';
* ``pore_pressure_map.png`` (with --snapshots): pore-pressure contours on the central
  vertical plane y = 0 at the chosen strains, interpolated from the SPH particles with the
  solver's Wendland C2 kernel (demsph.fields.interpolate), and ``field_phases.png``: the
  field's non-uniformity against eps_a with the phases found (demsph.fields.detect_phases);
* ``summary.json``: per run the peak q, eps_a and u and p' at the peak, the phase
  transformation point, the critical stress ratio M, the end state, and (with snapshots)
  the phase strains.

Rules (also in doc/howto_triaxial_workflow.rst):

* M = the least-squares slope through the origin of q against p' over the rows with eps_a
  >= (1 - M_TAIL) eps_a,max (the last 20 % of the strain range);
* phase transformation, undrained: where du/deps_a changes sign from + to - for good,
  taken as the maximum of u smoothed by a running mean over SMOOTH_EPS = 1 % of axial
  strain (the noise of a 200-clump specimen makes single sign changes meaningless); at
  the first row if u falls from the start (dilative from the start), none if the maximum
  is the last row; drained: the same on eps_v (contraction to dilation);
* peak q: the largest q of one output row.
"""

import argparse
import json
import math
import os
import sys
from pathlib import Path

import numpy as np

M_TAIL = 0.2
SMOOTH_EPS = 0.01
H_DEFAULT = 6.97e-3


# ------------------------------------------------------------------------------ reading

def read_print_file(path):
    """dict column name -> array of a fix print file with a '# name ...' title line."""
    path = Path(path)
    names = None
    rows = []
    with open(path) as f:
        for line in f:
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                if names is None:
                    names = s[1:].split()
                continue
            rows.append(s.split())
    if names is None:
        raise ValueError(f"{path}: no '# step eps_a ...' title line")
    if not rows:
        raise ValueError(f"{path}: no data rows")
    width = len(names)
    bad = [k for k, r in enumerate(rows) if len(r) != width]
    if bad:
        raise ValueError(f"{path}: data row {bad[0] + 1} has {len(rows[bad[0]])} values for "
                         f"{width} columns")
    data = np.array(rows, dtype=float)
    # one row per step (chunked runs repeat the first output of each run)
    _, first = np.unique(data[:, 0], return_index=True)
    data = data[np.sort(first)]
    cols = {n: data[:, k] for k, n in enumerate(names)}
    for need in ("step", "eps_a", "eps_v", "q"):
        if need not in cols:
            raise ValueError(f"{path}: column {need!r} missing (title: {' '.join(names)})")
    if "p_eff" not in cols:
        raise ValueError(f"{path}: column 'p_eff' missing (title: {' '.join(names)})")
    return cols


def is_print_file(path):
    try:
        with open(path) as f:
            first = f.readline()
    except (OSError, UnicodeDecodeError):
        return False
    return first.startswith("# step eps_a")


def collect_inputs(items):
    files = []
    for it in items:
        p = Path(it)
        if p.is_dir():
            found = sorted(q for q in p.glob("*.txt") if is_print_file(q))
            if not found:
                raise SystemExit(f"demsph.plots: no fix print files (# step eps_a ...) in {p}")
            files += found
        elif p.is_file():
            files.append(p)
        else:
            raise SystemExit(f"demsph.plots: {p}: no such file or directory")
    return files


class Run:
    def __init__(self, path):
        self.path = Path(path)
        self.c = read_print_file(path)
        self.kind = "undrained" if "u" in self.c else "drained"
        self.label = f"{self.path.parent.name}/{self.path.stem}" if self.path.parent.name else self.path.stem

    def __getitem__(self, k):
        return self.c[k]


# ------------------------------------------------------------------------------ analysis

def running_mean(x, y, width):
    """Mean of y over |x' - x| <= width/2 at each x (x increasing)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    lo = np.searchsorted(x, x - 0.5 * width, side="left")
    hi = np.searchsorted(x, x + 0.5 * width, side="right")
    cs = np.concatenate([[0.0], np.cumsum(y)])
    return (cs[hi] - cs[lo]) / (hi - lo)


def smoothed_maximum(x, y, width=SMOOTH_EPS):
    """Index of the largest value of y(x) smoothed by a running mean over width (module
    rules); None if it is at the last row (y still rising: no turn in the record)."""
    ys = running_mean(x, y, width)
    k = int(np.argmax(ys))
    if k == len(ys) - 1 and len(ys) > 1:
        return None
    return k


def critical_stress_ratio(eps, p, q, tail=M_TAIL):
    emax = float(np.max(eps))
    sel = eps >= (1.0 - tail) * emax
    if np.count_nonzero(sel) < 2 or not np.any(p[sel] > 0):
        return None
    return float(np.sum(p[sel] * q[sel]) / np.sum(p[sel] ** 2))


def summarize(run):
    c = run.c
    eps, q, p = c["eps_a"], c["q"], c["p_eff"]
    k = int(np.argmax(q))
    s = {"file": str(run.path), "kind": run.kind, "rows": int(len(eps)),
         "eps_a_max": float(np.max(eps)),
         "peak_q": float(q[k]), "eps_a_at_peak": float(eps[k]), "p_eff_at_peak": float(p[k]),
         "stress_ratio_at_peak": float(q[k] / p[k]) if p[k] else None}
    if run.kind == "undrained":
        s["u_at_peak"] = float(c["u"][k])
        key, what = "u", "u maximum (du/deps_a changes sign from + to -)"
    else:
        key, what = "eps_v", "eps_v maximum (contraction to dilation)"
    kp = smoothed_maximum(eps, c[key])
    if kp is None:
        s["phase_transformation"] = None
    else:
        s["phase_transformation"] = {
            "rule": what, "eps_a": float(eps[kp]), "q": float(q[kp]), "p_eff": float(p[kp]),
            "stress_ratio": float(q[kp] / p[kp]) if p[kp] else None,
            "at_start": bool(kp == 0)}
        if run.kind == "undrained":
            s["phase_transformation"]["u"] = float(c["u"][kp])
        else:
            s["phase_transformation"]["eps_v"] = float(c["eps_v"][kp])
    M = critical_stress_ratio(eps, p, q)
    s["critical_stress_ratio"] = M
    s["critical_stress_ratio_rule"] = (f"least-squares q = M p' through the origin over eps_a >= "
                                       f"{1 - M_TAIL:.2f} eps_a_max")
    s["end"] = {"eps_a": float(eps[-1]), "q": float(q[-1]), "p_eff": float(p[-1]),
                "eps_v": float(c["eps_v"][-1])}
    if run.kind == "undrained":
        s["end"]["u"] = float(c["u"][-1])
        if "volume_error" in c:
            s["max_abs_volume_error"] = float(np.max(np.abs(c["volume_error"])))
    if "escapes" in c:
        s["escapes"] = int(c["escapes"][-1])
    return s


# ------------------------------------------------------------------------------ figures

def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_curves(runs, summaries, out):
    plt = _plt()
    files = []
    und = [r for r in runs if r.kind == "undrained"]
    ncol = 2 if und else 1
    fig, ax = plt.subplots(1, ncol, figsize=(5.2 * ncol, 4), squeeze=False)
    for r, s in zip(runs, summaries):
        ls = "-" if r.kind == "undrained" else "--"
        l, = ax[0, 0].plot(100 * r["eps_a"], r["q"] / 1e3, ls, label=f"{r.label} ({r.kind})")
        ax[0, 0].plot(100 * s["eps_a_at_peak"], s["peak_q"] / 1e3, "o", color=l.get_color(), ms=4)
        if r.kind == "undrained":
            ax[0, 1].plot(100 * r["eps_a"], r["u"] / 1e3, ls, color=l.get_color(), label=r.label)
            pt = s["phase_transformation"]
            if pt:
                ax[0, 1].plot(100 * pt["eps_a"], pt["u"] / 1e3, "^", color=l.get_color(), ms=5)
    ax[0, 0].set(xlabel="axial strain eps_a (%)", ylabel="deviator stress q (kPa)")
    ax[0, 0].legend(fontsize=7)
    if und:
        ax[0, 1].set(xlabel="axial strain eps_a (%)", ylabel="excess pore pressure u (kPa)")
        ax[0, 1].axhline(0, color="0.6", lw=0.5)
        ax[0, 1].legend(fontsize=7, title="^ phase transformation", title_fontsize=7)
    fig.tight_layout()
    files.append(out / "q_u.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    fig, a = plt.subplots(figsize=(5.2, 4))
    for r in runs:
        a.plot(100 * r["eps_a"], 100 * r["eps_v"], "-" if r.kind == "undrained" else "--",
               label=f"{r.label} ({r.kind})")
    a.set(xlabel="axial strain eps_a (%)", ylabel="volumetric strain eps_v (%, + = compression)")
    a.axhline(0, color="0.6", lw=0.5)
    a.legend(fontsize=7)
    fig.tight_layout()
    files.append(out / "eps_v.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    fig, a = plt.subplots(figsize=(5.2, 4.2))
    pmax = 0.0
    for r, s in zip(runs, summaries):
        l, = a.plot(r["p_eff"] / 1e3, r["q"] / 1e3, "-" if r.kind == "undrained" else "--",
                    label=f"{r.label} ({r.kind})")
        pmax = max(pmax, float(np.max(r["p_eff"])))
        M = s["critical_stress_ratio"]
        if M:
            pp = np.array([0.0, 1.1 * float(np.max(r["p_eff"]))])
            a.plot(pp / 1e3, M * pp / 1e3, ":", color=l.get_color(), lw=1,
                   label=f"CSL q = {M:.2f} p' ({r.label})")
        pt = s["phase_transformation"]
        if pt:
            a.plot(pt["p_eff"] / 1e3, pt["q"] / 1e3, "^", color=l.get_color(), ms=5)
    a.set(xlabel="mean effective stress p' (kPa)", ylabel="deviator stress q (kPa)",
          xlim=(0, 1.15 * pmax / 1e3))
    a.set_ylim(bottom=min(0, a.get_ylim()[0]))
    a.legend(fontsize=7)
    fig.tight_layout()
    files.append(out / "stress_path.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    return files


# ------------------------------------------------------------------------------ fields

def load_field_history(snapfiles, column, types=None):
    from .fields import read_snapshots
    snaps = []
    for f in snapfiles:
        snaps += read_snapshots(f)
    snaps.sort(key=lambda s: s.step)
    out = []
    for s in snaps:
        if column not in s:
            raise SystemExit(f"demsph.plots: column {column!r} not in the snapshot of step "
                             f"{s.step} (columns: {' '.join(s.columns)}); choose one with --column")
        if types is not None and "type" in s:
            s = s.select(np.isin(s["type"], types))
        out.append(s)
    return out


def strain_of_steps(run, steps):
    return np.interp(steps, run["step"], run["eps_a"])


def field_phases(snaps, eps, column, threshold, hold):
    from .fields import detect_phases
    mean = np.array([np.mean(s[column]) for s in snaps])
    std = np.array([np.std(s[column]) for s in snaps])
    ph = detect_phases(eps, std, mean, threshold=threshold, hold=hold)
    ph["eps_a"] = [float(e) for e in eps]
    ph["mean"] = mean.tolist()
    ph["std"] = std.tolist()
    return ph


def plot_field_maps(snaps, eps, strains, column, h, out, nx=61, nz=101, mass=None, rho=None):
    """Pore-pressure maps on the central vertical plane y = 0 at the snapshots nearest to
    the given strains: one panel per strain, each with its own colour scale (levels from
    the 1st to the 99th percentile of its values, so that a stray particle does not flatten
    the map); blank where no fluid particle is within h.  The plane spans the same x and z
    for all panels: |x| up to the largest 99th percentile of the particles' distance to the
    axis, z over the particles' range."""
    from .fields import _pairs_within, interpolate, plane_grid
    plt = _plt()
    picks = []
    for e in strains:
        k = int(np.argmin(np.abs(eps - e)))
        if k not in picks:
            picks.append(k)
    R = max(float(np.percentile(np.hypot(snaps[k]["x"], snaps[k]["y"]), 99)) for k in picks)
    z0 = min(float(np.min(snaps[k]["z"])) for k in picks)
    z1 = max(float(np.max(snaps[k]["z"])) for k in picks)
    pts, xg, zg = plane_grid(-R, R, z0, z1, nx, nz)
    fig, ax = plt.subplots(1, len(picks), figsize=(2.9 * len(picks), 4.6), squeeze=False)
    for a, k in zip(ax[0], picks):
        s = snaps[k]
        X = s.positions
        kw = {}
        if mass and rho and mass in s and rho in s:
            kw = {"mass": s[mass], "rho": s[rho]}
        v = interpolate(pts, X, s[column], h, **kw)
        near = np.zeros(len(pts), bool)
        ii, _ = _pairs_within(pts, X, h)
        near[ii] = True
        v[~near] = np.nan
        v = v.reshape(nz, nx)
        fin = v[np.isfinite(v)]
        lo, hi = (np.percentile(fin, [1, 99]) if len(fin) else (0.0, 1.0))
        if not hi > lo:
            lo, hi = lo - 1.0, hi + 1.0
        cs = a.contourf(1e3 * xg, 1e3 * zg, np.clip(v, lo, hi) / 1e3,
                        levels=np.linspace(lo, hi, 13) / 1e3, cmap="coolwarm")
        a.set_aspect("equal")
        a.set_title(f"eps_a {100 * eps[k]:.2f} %  (step {s.step})\nmean {np.mean(s[column]) / 1e3:.1f} kPa",
                    fontsize=8)
        a.set_xlabel("x (mm)")
        cb = fig.colorbar(cs, ax=a, orientation="horizontal", pad=0.13, shrink=0.95)
        cb.set_label(f"{column} (kPa)", fontsize=8)
        cb.ax.tick_params(labelsize=7)
        for t in cb.ax.get_xticklabels()[1::2]:
            t.set_visible(False)
    ax[0, 0].set_ylabel("z (mm)")
    fig.suptitle("pore pressure on the central vertical plane y = 0 (Wendland C2, first-order MLS)",
                 fontsize=9)
    f = out / "pore_pressure_map.png"
    fig.savefig(f, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return f, [float(eps[k]) for k in picks]


def plot_field_phases(ph, out):
    plt = _plt()
    fig, a = plt.subplots(figsize=(5.2, 3.6))
    e = 100 * np.array(ph["eps_a"])
    a.plot(e, ph["nu"], ".-", label="nu = std(p) / S")
    a.axhline(ph["threshold"], color="k", ls=":", lw=1, label=f"threshold {ph['threshold']}")
    colors = {"transient": "tab:orange", "stable": "tab:green", "unstable": "tab:red"}
    for name, col in colors.items():
        if ph[name]:
            a.axvspan(100 * ph[name][0], 100 * ph[name][1], color=col, alpha=0.15, label=name)
    a.set(xlabel="axial strain eps_a (%)", ylabel="field non-uniformity nu")
    a.legend(fontsize=7)
    fig.tight_layout()
    f = out / "field_phases.png"
    fig.savefig(f, dpi=110)
    plt.close(fig)
    return f


# ------------------------------------------------------------------------------ main

def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m demsph.plots", description=__doc__.split("\n\n")[0])
    ap.add_argument("inputs", nargs="+", help="run directories or fix print files")
    ap.add_argument("--out", default=None, help="output directory (default RUN_DIR/plots)")
    ap.add_argument("--snapshots", nargs="*", default=[],
                    help="SPH particle dumps (dump custom text or demsph-h5) of the first run")
    ap.add_argument("--column", default="f_und", help="pressure column of the dumps (f_und)")
    ap.add_argument("--types", default="3", help="atom types of the fluid, comma-separated (3); "
                    "'all' for every atom of the dump")
    ap.add_argument("--h", type=float, default=H_DEFAULT, help="SPH smoothing length (6.97e-3 m)")
    ap.add_argument("--mass", default="mass", help="mass column for V = m/rho (if dumped)")
    ap.add_argument("--rho", default="d_demsph_rhobar", help="density column for V = m/rho")
    ap.add_argument("--strains", default="0.01,0.03,0.05",
                    help="axial strains of the pore-pressure maps (nearest snapshots)")
    ap.add_argument("--threshold", type=float, default=0.1, help="phase threshold tau (0.1)")
    ap.add_argument("--hold", type=int, default=3, help="phase hold, in snapshots (3)")
    a = ap.parse_args(argv)

    files = collect_inputs(a.inputs)
    runs = []
    for f in files:
        try:
            runs.append(Run(f))
        except ValueError as e:
            raise SystemExit(f"demsph.plots: {e}")
    if a.out:
        out = Path(a.out)
    else:
        first = Path(a.inputs[0])
        out = (first if first.is_dir() else first.parent) / "plots"
    out.mkdir(parents=True, exist_ok=True)
    summaries = [summarize(r) for r in runs]
    written = plot_curves(runs, summaries, out)
    first = Path(a.inputs[0])
    if not a.snapshots and len(a.inputs) == 1 and first.is_dir():
        # a run directory of demsph.triaxial: its fluid snapshots and smoothing length
        for cand in ("field.dump", "field.h5"):
            if (first / cand).is_file():
                a.snapshots = [str(first / cand)]
        rj = first / "run.json"
        if a.snapshots and rj.is_file() and a.h == H_DEFAULT:
            a.h = float(json.loads(rj.read_text())["config"]["field"]["h"])
    if a.snapshots:
        types = None if a.types == "all" else [int(t) for t in a.types.split(",")]
        snaps = load_field_history(a.snapshots, a.column, types)
        eps = strain_of_steps(runs[0], [s.step for s in snaps])
        ph = field_phases(snaps, eps, a.column, a.threshold, a.hold)
        strains = [float(x) for x in a.strains.split(",") if x.strip()]
        f, used = plot_field_maps(snaps, eps, strains, a.column, a.h, out, mass=a.mass, rho=a.rho)
        written += [f, plot_field_phases(ph, out)]
        summaries[0]["field"] = {"snapshots": [str(x) for x in a.snapshots], "column": a.column,
                                 "h": a.h, "map_strains": used,
                                 "phases": {k: ph[k] for k in ("transient", "stable", "unstable")},
                                 "phase_rule": {"threshold": ph["threshold"], "hold": ph["hold"],
                                                "scale": ph["scale"]}}
    summary = {"runs": summaries,
               "rules": {"critical_stress_ratio": f"q = M p' least squares through the origin over "
                         f"eps_a >= {1 - M_TAIL:.2f} eps_a_max",
                         "phase_transformation": f"maximum of u (undrained) or eps_v (drained) "
                         f"smoothed by a running mean over {SMOOTH_EPS} of eps_a",
                         "units": "Pa, strains as fractions"}}
    js = out / "summary.json"
    js.write_text(json.dumps(summary, indent=1) + "\n")
    written.append(js)
    for s in summaries:
        pt = s["phase_transformation"]
        pts = (f"PT at eps_a {100 * pt['eps_a']:.2f} %" if pt else "no PT")
        M = s["critical_stress_ratio"]
        line = (f"{s['file']} ({s['kind']}): peak q {s['peak_q'] / 1e3:.1f} kPa at eps_a "
                f"{100 * s['eps_a_at_peak']:.2f} %")
        if "u_at_peak" in s:
            line += f", u at peak {s['u_at_peak'] / 1e3:.1f} kPa"
        line += f", {pts}, M {M:.3f}" if M is not None else f", {pts}"
        print(line)
    print("wrote " + " ".join(str(w) for w in written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
