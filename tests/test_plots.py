"""demsph.fields (readers, Wendland interpolation, field phases), demsph.plots (curves,
summary.json) and demsph.triaxial (the config-driven workflow under mpirun)."""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, new_lammps

sys.path.insert(0, str(ROOT / "python"))
from demsph import fields, plots, triaxial  # noqa: E402


def disordered_lattice(dx, L, seed=1, jitter=0.3):
    g = np.arange(0.5 * dx, L, dx)
    X = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    return X + np.random.default_rng(seed).uniform(-jitter, jitter, X.shape) * dx


# ------------------------------------------------------------------------------ kernel

def test_kernel_is_the_solvers_wendland_c2():
    h = 2.5e-3
    a3 = 21.0 / (16.0 * math.pi * h ** 3)
    # demsph_kernel.h: alpha (1 - q/2)^4 (2q + 1)
    assert fields.wendland_c2(0.0, h) == pytest.approx(a3, rel=1e-15)
    assert fields.wendland_c2(h, h) == pytest.approx(a3 * 0.5 ** 4 * 3, rel=1e-15)
    assert fields.wendland_c2(1.5 * h, h) == pytest.approx(a3 * 0.25 ** 4 * 4, rel=1e-15)
    assert fields.wendland_c2(2 * h, h) == 0.0 and fields.wendland_c2(3 * h, h) == 0.0
    r = np.linspace(0, 2 * h, 400001)
    assert np.trapezoid(4 * np.pi * r ** 2 * fields.wendland_c2(r, h), r) == pytest.approx(1.0, abs=1e-9)
    r2 = np.linspace(0, 2 * h, 400001)
    assert np.trapezoid(2 * np.pi * r2 * fields.wendland_c2(r2, h, dim=2), r2) == pytest.approx(1.0, abs=1e-9)


# ------------------------------------------------------------------------------ interpolation

def test_linear_field_exact_on_disordered_particles():
    dx, L = 0.01, 0.1
    X = disordered_lattice(dx, L)
    h = 1.3 * dx
    vol = np.random.default_rng(5).uniform(0.5, 1.5, len(X)) * dx ** 3   # unequal volumes too
    lin = lambda x: 2.0e3 + 3.0e4 * x[:, 0] - 5.0e4 * x[:, 1] + 7.0e4 * x[:, 2]
    pts = np.random.default_rng(2).uniform(2 * h, L - 2 * h, (3000, 3))  # >= 2h from the cloud's edge
    p = fields.interpolate(pts, X, lin(X), h, volume=vol)
    err = np.max(np.abs(p - lin(pts)))
    assert err < 1e-9 * np.max(np.abs(lin(pts)))          # round-off (measured ~1e-12 relative)
    # Shepard alone is exact for constants only: its error on the same field is large
    p0 = fields.interpolate(pts, X, lin(X), h, volume=vol, order=0)
    assert np.max(np.abs(p0 - lin(pts))) > 1e3 * err + 1.0
    c = fields.interpolate(pts, X, np.full(len(X), 7.5), h, order=0)
    assert np.max(np.abs(c - 7.5)) < 1e-12
    # mass / rho gives the same volumes
    p2 = fields.interpolate(pts, X, lin(X), h, mass=vol * 1000.0, rho=np.full(len(X), 1000.0))
    assert np.max(np.abs(p2 - p)) < 1e-9


def test_quadratic_field_error_is_order_h2():
    """|p - p_exact| <= C h^2 |H| (|H| the spectral norm of the Hessian), C measured 0.25-0.27
    at h = 1.3 dx on this disordered lattice (jitter +-0.3 dx); asserted C < 0.35, and the
    error ratio between dx and dx/2 near 4."""
    H = np.array([[2.0, 0.0, 3.0], [0.0, 4.0, 0.0], [3.0, 0.0, 0.0]])
    nH = np.max(np.abs(np.linalg.eigvalsh(H)))
    c0 = np.array([0.05, 0.05, 0.05])
    quad = lambda x: 0.5 * np.einsum("ni,ij,nj->n", x - c0, H, x - c0)
    pts = np.random.default_rng(3).uniform(0.03, 0.07, (2000, 3))
    errs = []
    for dx in (0.01, 0.005):
        X = disordered_lattice(dx, 0.1, seed=7)
        h = 1.3 * dx
        e = np.max(np.abs(fields.interpolate(pts, X, quad(X), h) - quad(pts)))
        C = e / (h * h * nH)
        assert 0.05 < C < 0.35, (dx, C)
        errs.append(e)
    assert 3.0 < errs[0] / errs[1] < 5.5


def test_no_particles_in_reach_is_nan_and_edge_falls_back_to_shepard():
    X = np.array([[0.0, 0.0, 0.0], [1e-3, 0.0, 0.0]])
    p = fields.interpolate([[0.0, 0.0, 0.5], [5e-4, 0.0, 0.0]], X, [1.0, 3.0], h=1e-2)
    assert np.isnan(p[0])
    assert p[1] == pytest.approx(2.0, rel=1e-12)      # two particles: Shepard, symmetric


def test_plane_grid_of_a_cylinder_field():
    """The central vertical plane of a particle cylinder with p = a + b z + c x."""
    X = disordered_lattice(2e-3, 0.03, seed=11) - np.array([0.015, 0.015, 0.0])
    X = X[np.hypot(X[:, 0], X[:, 1]) < 0.0125]
    p = 1e4 + 2e5 * X[:, 2] - 3e5 * X[:, 0]
    pts, x, z = fields.plane_grid(-0.005, 0.005, 0.008, 0.022, 11, 15)
    v = fields.interpolate(pts, X, p, 2.6e-3).reshape(len(z), len(x))
    exact = 1e4 + 2e5 * z[:, None] - 3e5 * x[None, :]
    assert np.max(np.abs(v - exact)) < 1e-8


# ------------------------------------------------------------------------------ readers

def _write_h5(path, snaps):
    import h5py
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "demsph-h5 1"
        g = f.create_group("snapshots")
        for s in snaps:
            gs = g.create_group(f"{s['step']:012d}")
            gs.attrs["step"] = np.int64(s["step"])
            gs.attrs["time"] = np.float64(s["step"] * 2e-6)
            gs.attrs["natoms"] = np.int64(len(s["id"]))
            gs.attrs["boxlo"] = np.array([-1.0, -1.0, 0.0])
            gs.attrs["boxhi"] = np.array([1.0, 1.0, 2.0])
            order = np.argsort(s["id"])
            for k, v in s.items():
                if k == "step":
                    continue
                dt = np.int64 if k in ("id", "type") else np.float64
                gs.create_dataset(k, data=np.asarray(v)[order].astype(dt))


def test_readers_text_and_h5_agree(tmp_path):
    rng = np.random.default_rng(4)
    snaps = []
    for step in (100, 600):
        ids = rng.permutation(np.arange(1, 21))
        snaps.append({"step": step, "id": ids, "type": np.where(ids > 15, 4, 3),
                      "x": rng.normal(size=20), "y": rng.normal(size=20), "z": rng.normal(size=20),
                      "f_und": rng.normal(size=20) * 1e4, "c_p[2]": rng.normal(size=20)})
    txt = tmp_path / "field.dump"
    with open(txt, "w") as f:
        for s in snaps:
            f.write(f"ITEM: TIMESTEP\n{s['step']}\nITEM: NUMBER OF ATOMS\n20\n"
                    "ITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n0 2\nITEM: ATOMS id type x y z f_und c_p[2]\n")
            for k in range(20):
                f.write(f"{s['id'][k]} {s['type'][k]} {s['x'][k]:.17g} {s['y'][k]:.17g} {s['z'][k]:.17g} "
                        f"{s['f_und'][k]:.17g} {s['c_p[2]'][k]:.17g}\n")
    h5 = tmp_path / "field.h5"
    _write_h5(h5, snaps)
    a, b = fields.read_snapshots(txt), fields.read_snapshots(h5)
    assert [s.step for s in a] == [s.step for s in b] == [100, 600]
    for sa, sb, s in zip(a, b, snaps):
        order = np.argsort(s["id"])
        assert sa.natoms == sb.natoms == 20
        assert np.array_equal(sa["id"], np.arange(1, 21)) and sa["id"].dtype == np.int64
        for k in ("type", "x", "y", "z", "f_und", "c_p[2]"):
            assert np.array_equal(sa[k], np.asarray(s[k])[order]), k
            assert np.array_equal(sb[k], sa[k]), k
        assert np.allclose(sb.boxhi, [1, 1, 2]) and np.allclose(sa.boxlo, [-1, -1, 0])
    assert b[1].time == pytest.approx(600 * 2e-6)
    with pytest.raises(KeyError, match="d_demsph_pf"):
        a[0]["d_demsph_pf"]


def test_h5_wrong_format_is_an_error(tmp_path):
    import h5py
    with h5py.File(tmp_path / "x.h5", "w") as f:
        f.attrs["format"] = "something else"
    with pytest.raises(ValueError, match="demsph-h5 1"):
        fields.read_snapshots(tmp_path / "x.h5")


def test_lammps_dump_custom_linear_field_interpolated_exactly(tmp_path):
    """A LAMMPS dump custom of a linear per-atom field, read and interpolated."""
    L = new_lammps()
    try:
        L.commands_string(f"""
            units si
            atom_style atomic
            region b block 0 0.03 0 0.03 0 0.03
            create_box 1 b
            lattice sc 0.002
            create_atoms 1 region b
            mass 1 1.0
            displace_atoms all random 0.0005 0.0005 0.0005 8121 units box
            variable p atom 1000+2e5*x-4e5*y+1e5*z
            write_dump all custom {tmp_path / 'f.dump'} id type x y z v_p modify sort id format float %.17g
        """)
    finally:
        L.close()
    (s,) = fields.read_snapshots(tmp_path / "f.dump")
    X = s.positions
    assert s.natoms == len(X) > 3000
    pts = np.random.default_rng(9).uniform(0.008, 0.022, (500, 3))
    v = fields.interpolate(pts, X, s["v_p"], 2.6e-3)
    exact = 1000 + 2e5 * pts[:, 0] - 4e5 * pts[:, 1] + 1e5 * pts[:, 2]
    assert np.max(np.abs(v - exact)) < 1e-8


def test_lammps_dump_h5_and_text_give_the_same_field(tmp_path):
    """The same atoms through dump h5 (demsph-h5 layout) and dump custom text: the readers
    give identical columns, and the interpolated linear field is exact."""
    L = new_lammps()
    try:
        assert L.has_style("dump", "h5"), "dump h5 not built (parallel HDF5 missing?)"
        L.commands_string(f"""
            units si
            atom_style atomic
            region b block 0 0.02 0 0.02 0 0.02
            create_box 1 b
            lattice sc 0.002
            create_atoms 1 region b
            mass 1 1.0
            displace_atoms all random 0.0005 0.0005 0.0005 4417 units box
            variable p atom -3000+1e5*x+2e5*y-5e4*z
            dump h all h5 1 {tmp_path / 'f.h5'} id type x y z v_p
            dump t all custom 1 {tmp_path / 'f.dump'} id type x y z v_p
            dump_modify t sort id format float %.17g
            run 1
        """)
    finally:
        L.close()
    a, b = fields.read_snapshots(tmp_path / "f.h5"), fields.read_snapshots(tmp_path / "f.dump")
    assert [s.step for s in a] == [s.step for s in b] == [0, 1]
    for sa, sb in zip(a, b):
        for k in ("id", "type", "x", "y", "z", "v_p"):
            assert np.array_equal(sa[k], sb[k]), k
    X = a[1].positions
    pts = np.random.default_rng(12).uniform(0.006, 0.014, (300, 3))
    v = fields.interpolate(pts, X, a[1]["v_p"], 2.6e-3)
    assert np.max(np.abs(v - (-3000 + 1e5 * pts[:, 0] + 2e5 * pts[:, 1] - 5e4 * pts[:, 2]))) < 1e-8


# ------------------------------------------------------------------------------ phases

def synthetic_history(e_stable, e_unstable, tau=0.1, n=101, emax=0.1, seed=0):
    """Fields on random particles of a cylinder: mean u(eps) = -1e5 (1 - exp(-eps/0.01));
    transient: a front cos(pi z / H) whose std/S falls linearly through tau at e_stable;
    stable: noise with std/S = 0.02; unstable: a shear band whose std/S grows linearly
    through tau at e_unstable."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1, 1, (800, 3)) * [0.0125, 0.0125, 0.025] + [0, 0, 0.025]
    eps = np.linspace(0, emax, n)
    mean = -1e5 * (1 - np.exp(-eps / 0.01))
    S = np.max(np.abs(mean - mean[0]))
    front = np.cos(np.pi * X[:, 2] / 0.05)
    front = (front - front.mean()) / front.std()
    band = np.exp(-((X[:, 2] - 0.025 - X[:, 0]) / 0.004) ** 2)
    band = (band - band.mean()) / band.std()
    noise = rng.normal(size=(n, len(X)))
    noise = (noise - noise.mean(axis=1, keepdims=True)) / noise.std(axis=1, keepdims=True)
    hist = []
    for k, e in enumerate(eps):
        a_front = max(0.0, 0.5 - (0.5 - tau) * e / e_stable)          # tau at e_stable
        a_band = max(0.0, tau * (e - 0.5 * e_unstable) / (0.5 * e_unstable)) if e_unstable else 0.0
        nu = math.sqrt(a_front ** 2 + 0.02 ** 2 + a_band ** 2)
        # one combined shape, scaled to the wanted std: nu S
        shape = a_front * front + 0.02 * noise[k] + a_band * band
        shape *= nu / shape.std()
        hist.append(mean[k] + S * shape)
    return X, eps, np.array(hist)


@pytest.mark.parametrize("e_stable,e_unstable", [(0.02, 0.06), (0.015, 0.08), (0.03, None)])
def test_phase_detection_on_a_synthetic_history(e_stable, e_unstable):
    X, eps, hist = synthetic_history(e_stable, e_unstable)
    std = hist.std(axis=1)
    mean = hist.mean(axis=1)
    ph = fields.detect_phases(eps, std, mean, threshold=0.1, hold=3)
    de = eps[1] - eps[0]
    assert ph["transient"][0] == 0.0
    assert abs(ph["transient"][1] - e_stable) <= 1.01 * de
    assert abs(ph["stable"][0] - e_stable) <= 1.01 * de
    if e_unstable is None:
        assert ph["unstable"] is None and ph["stable"][1] == eps[-1]
    else:
        assert abs(ph["stable"][1] - e_unstable) <= 1.01 * de
        assert abs(ph["unstable"][0] - e_unstable) <= 1.01 * de and ph["unstable"][1] == eps[-1]
    # the same through the particle snapshots' statistics (the plots' path)
    snaps = [fields.Snapshot(k, len(X), np.zeros(3), np.ones(3),
                             {"x": X[:, 0], "y": X[:, 1], "z": X[:, 2], "f_und": hist[k]})
             for k in range(len(eps))]
    ph2 = plots.field_phases(snaps, eps, "f_und", 0.1, 3)
    assert ph2["stable"] == ph["stable"] and ph2["unstable"] == ph["unstable"]


def test_phase_detection_never_uniform_is_all_transient():
    eps = np.linspace(0, 0.1, 51)
    ph = fields.detect_phases(eps, np.full(51, 5e3), -1e4 * eps / 0.1, threshold=0.1)
    assert ph["transient"] == [0.0, 0.1] and ph["stable"] is None and ph["unstable"] is None


# ------------------------------------------------------------------------------ plots

def _write_print_file(path, eps, q, p, u=None, title=None):
    with open(path, "w") as f:
        if u is not None:
            f.write("# step eps_a eps_v q p_eff u sigma1_eff sigma3_eff sigma1_total volume_error "
                    "sigma_r(contacts) escapes\n")
            for k in range(len(eps)):
                f.write(f"{1000 + 10 * k} {eps[k]:.17g} 0 {q[k]:.17g} {p[k]:.17g} {u[k]:.17g} 0 0 0 1e-6 0 0\n")
        else:
            f.write("# step eps_a eps_v q p_eff sigma1 sigma3 sigma_r(contacts) porosity escapes\n")
            for k in range(len(eps)):
                f.write(f"{1000 + 10 * k} {eps[k]:.17g} {0.01 * math.sin(30 * eps[k])!r} {q[k]:.17g} "
                        f"{p[k]:.17g} 0 0 0 0.4 0\n")


def test_plots_summary_on_analytic_curves(tmp_path):
    """Undrained: u peaks at eps_a 3 %, q/p' -> 1.25 at large strain, q peaks at 6 %;
    drained: eps_v = 0.01 sin(30 eps_a) peaks at pi/60 = 5.24 %.  Repeated first lines
    of a chunk (same step) are read once."""
    eps = np.linspace(0, 0.1, 1001)
    u = 2e4 * np.exp(-((eps - 0.03) / 0.02) ** 2) - 3e5 * np.maximum(eps - 0.03, 0) ** 2
    p = 5e4 - u + 1e5 * eps
    M = 1.25
    q = M * p * (1 - np.exp(-eps / 0.004)) * (1 + 0.3 * np.exp(-((eps - 0.06) / 0.01) ** 2))
    f1 = tmp_path / "dense.txt"
    _write_print_file(f1, eps, q, p, u)
    with open(f1) as f:
        lines = f.readlines()
    lines.insert(300, lines[300])            # a chunk boundary repeats a row
    f1.write_text("".join(lines))
    f2 = tmp_path / "drained.txt"
    _write_print_file(f2, eps, q, p)
    (tmp_path / "notes.txt").write_text("not a print file\n")
    assert plots.main([str(tmp_path), "--out", str(tmp_path / "plots")]) == 0
    s = json.loads((tmp_path / "plots" / "summary.json").read_text())
    r1, r2 = s["runs"]
    assert r1["kind"] == "undrained" and r2["kind"] == "drained" and r1["rows"] == 1001
    k = int(np.argmax(q))
    assert r1["peak_q"] == pytest.approx(q[k]) and r1["u_at_peak"] == pytest.approx(u[k])
    assert r1["eps_a_at_peak"] == pytest.approx(eps[k]) and abs(eps[k] - 0.06) < 0.003
    assert abs(r1["phase_transformation"]["eps_a"] - 0.03) <= 0.001
    assert r1["critical_stress_ratio"] == pytest.approx(M, rel=2e-3)
    assert abs(r2["phase_transformation"]["eps_a"] - math.pi / 60) <= 0.001
    for png in ("q_u.png", "eps_v.png", "stress_path.png"):
        assert (tmp_path / "plots" / png).stat().st_size > 10000


def test_plots_of_the_committed_quick_example():
    """examples/triaxial_undrained/README.md (the logs at 1.5e-6 s): dense q peak 372 kPa at
    7.8 %, stress ratio 1.15 at 8-10 %; loose phase transformation (u maximum) 17.3 kPa at
    4.7 % (at 2e-6 s: 490 kPa at 5.1 %, 1.38, 17.5 kPa at 3.4 %)."""
    d = ROOT / "examples" / "triaxial_undrained"
    rd = plots.Run(d / "dense.txt")
    s = plots.summarize(rd)
    assert s["peak_q"] == pytest.approx(371.5e3, rel=2e-3) and s["eps_a_at_peak"] == pytest.approx(0.078, abs=1e-3)
    sel = rd["eps_a"] >= 0.08
    ratio = np.mean(rd["q"][sel] / rd["p_eff"][sel])
    assert s["critical_stress_ratio"] == pytest.approx(ratio, rel=0.02)
    assert s["critical_stress_ratio"] == pytest.approx(1.15, abs=0.02)
    assert s["phase_transformation"]["at_start"]             # dense: u falls from the start
    sl = plots.summarize(plots.Run(d / "loose.txt"))
    assert 0.04 < sl["phase_transformation"]["eps_a"] < 0.055
    assert 15e3 < sl["phase_transformation"]["u"] < 19e3


def test_plots_with_snapshots_write_maps_and_phases(tmp_path):
    X, eps, hist = synthetic_history(0.02, 0.06, n=41)
    steps = 1000 + np.arange(len(eps)) * 100
    runf = tmp_path / "sat.txt"
    q = 1e5 * np.ones_like(eps)
    _write_print_file(runf, eps, q, 5e4 + 0 * eps, 0 * eps)
    # the print file's steps: 1000 + 10 k for 1001 rows -> rewrite with the snapshots' steps
    c = np.loadtxt(runf)
    c = c[:len(eps)]
    c[:, 0] = steps
    c[:, 1] = eps
    np.savetxt(runf, c, header=open(runf).readline()[2:].strip())
    dump = tmp_path / "field.dump"
    with open(dump, "w") as f:
        for k, st in enumerate(steps):
            f.write(f"ITEM: TIMESTEP\n{st}\nITEM: NUMBER OF ATOMS\n{len(X)}\nITEM: BOX BOUNDS ff ff ff\n"
                    "-0.02 0.02\n-0.02 0.02\n0 0.05\nITEM: ATOMS id type x y z f_und\n")
            np.savetxt(f, np.column_stack([np.arange(1, len(X) + 1), np.full(len(X), 3), X, hist[k]]),
                       fmt=["%d", "%d", "%.10g", "%.10g", "%.10g", "%.10g"])
    assert plots.main([str(runf), "--out", str(tmp_path / "p"), "--snapshots", str(dump),
                       "--h", "4e-3", "--strains", "0.0,0.04,0.09"]) == 0
    s = json.loads((tmp_path / "p" / "summary.json").read_text())["runs"][0]["field"]
    de = eps[1] - eps[0]
    assert abs(s["phases"]["stable"][0] - 0.02) <= 1.01 * de
    assert abs(s["phases"]["unstable"][0] - 0.06) <= 1.01 * de
    assert s["map_strains"] == pytest.approx([0.0, 0.04, 0.09], abs=1e-9)
    assert (tmp_path / "p" / "pore_pressure_map.png").stat().st_size > 10000
    assert (tmp_path / "p" / "field_phases.png").exists()


# ------------------------------------------------------------------------------ driver

def _cfg(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("text,match", [
    ("[run]\nnmae = 'x'\n", r"unknown key run\.nmae"),
    ("[run]\ntest = 'cyclic'\n", r"run\.test = 'cyclic' is not allowed"),
    ("[run]\nprogress_steps = 'many'\n", r"run\.progress_steps = 'many' must be an integer"),
    ("[specimen]\nn = true\n", r"specimen\.n = True must be an integer"),
    ("[vars]\nprep = 'grain_medium'\n", r"vars\.prep = 'grain_medium' must be one of"),
    ("[vars]\nkskell = 1e7\n", r"vars\.kskell: the input in\.triaxial_undrained has no index variable"),
    ("[vars]\nH0 = 0.05\n", r"vars\.H0 is set by the driver"),
    ("[vars]\neamax = 2.0\n", r"vars\.eamax = 2\.0 must be a number in"),
    ("[run]\ntest = 'drained'\nfluid = 'saturated'\n", r"needs run\.test = 'undrained'"),
    ("[field]\ndump_every = 100\n", r"field\.dump_every needs run\.fluid = 'saturated'"),
    ("[shear]\neamax = 0.1\n", r"unknown section \[shear\]"),
    ("[run\n", r"not valid TOML"),
])
def test_config_errors_name_the_key(tmp_path, text, match):
    with pytest.raises(triaxial.ConfigError, match=match):
        triaxial.load_config(_cfg(tmp_path, text))


def test_config_defaults_and_inputs(tmp_path):
    c = triaxial.load_config(_cfg(tmp_path, "[run]\nname = 'a'\ntest = 'drained'\n[vars]\nkmem = 4000\n"))
    assert c["run"]["input_path"].endswith("examples/triaxial_drained/in.triaxial_drained")
    assert c["run"]["dir_path"] == str((tmp_path / "runs" / "a").resolve())
    assert c["specimen"]["n"] == 200 and c["vars"] == {"kmem": 4000}
    for f in (ROOT / "examples").glob("*/*.toml"):
        triaxial.load_config(f)


SHORT = """
[run]
name = "short"
dir = "run"
progress_steps = 300
heartbeat = 1.0
[vars]
prep = "grain_dense"
ngrow = 2
nrelax = 300
ncons = 1500
nfric = 600
eamax = 0.003
nprint = 50
"""


@pytest.mark.parametrize("test", ["undrained", "drained"])
def test_driver_short_run_on_two_ranks(tmp_path, test):
    """A very short config on 2 ranks: the output file has every nprint step once from
    the start of the shearing to eamax; its first chunk is bit-identical to the input run
    by lmp with the same -var values (those of tools/run-example.sh, cmdline.txt)."""
    text = SHORT
    if test == "drained":     # its fix print writes every nthermo steps
        text = SHORT.replace('[vars]', '[vars]\nnthermo = 50').replace('nprint = 50\n', '')
        text = text.replace('name = "short"', 'name = "short"\ntest = "drained"')
    cfg = _cfg(tmp_path, text)
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "python") + os.pathsep + env.get("PYTHONPATH", "")
    mpi = ["mpirun", "-np", "2", "-x", "LAMMPS_PLUGIN_PATH", "-x", "LAMMPS_POTENTIALS",
           "-x", "LD_LIBRARY_PATH", "-x", "PYTHONPATH"]
    r = subprocess.run(mpi + [sys.executable, "-m", "demsph.triaxial", str(cfg)], env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    rd = tmp_path / "run"
    info = json.loads((rd / "run.json").read_text())
    nshear = info["steps_shearing"]
    s0 = info["steps_preparation"]
    assert s0 == 2 * 300 + 1500 + 600
    prog = [l for l in r.stdout.splitlines() if "steps/s  ETA" in l and "stages 1-2" not in l]
    assert len(prog) == math.ceil(nshear / 300)          # one line per chunk, rank 0 only
    assert f"{nshear}/{nshear} steps" in prog[-1] and "q " in prog[-1]
    assert (" u " in prog[-1]) == (test == "undrained") and ("eps_v" in prog[-1]) == (test == "drained")
    c = plots.read_print_file(rd / "short.txt")
    assert np.array_equal(c["step"], np.arange(s0, s0 + nshear + 1, 50)[:len(c["step"])])
    assert c["step"][-1] >= s0 + nshear - 50
    assert c["eps_a"][-1] == pytest.approx(info["final"]["eps_a"], abs=2e-4)
    assert info["final"]["eps_a"] == pytest.approx(0.003, rel=2e-3)
    assert (rd / "plots" / "summary.json").exists() and (rd / "plots" / "q_u.png").exists()
    # the same input through lmp, with the same -var values (noshear no)
    cmd = (rd / "cmdline.txt").read_text().split()
    cmd = [("no" if a == "yes" and cmd[i - 1] == "noshear" else a) for i, a in enumerate(cmd)]
    cmd = [("single.txt" if a == "short.txt" else a) for a in cmd]
    r2 = subprocess.run(mpi[:-2] + cmd + ["-log", "none", "-screen", "none"], cwd=rd, env=env,
                        capture_output=True, text=True, timeout=300)
    assert r2.returncode == 0, r2.stdout + r2.stderr
    d = np.loadtxt(rd / "single.txt")
    a = np.column_stack([c[k] for k in c])
    nfirst = 300 // 50 + 1                             # rows up to the first chunk's end
    assert np.array_equal(a[:nfirst], d[:nfirst])
    assert len(d) == len(a)


def test_driver_lammps_error_is_reported(tmp_path):
    """A time step beyond the stable limit: the guard stops the first run of stage 1; the
    driver says so on rank 0 and exits with status 1."""
    cfg = _cfg(tmp_path, SHORT.replace("nprint = 50", "nprint = 50\ndt = 1e-4"))
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "python") + os.pathsep + env.get("PYTHONPATH", "")
    r = subprocess.run(["mpirun", "-np", "2", "-x", "LAMMPS_PLUGIN_PATH", "-x", "LAMMPS_POTENTIALS",
                        "-x", "LD_LIBRARY_PATH", "-x", "PYTHONPATH", sys.executable, "-m",
                        "demsph.triaxial", str(cfg)], env=env, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode != 0
    lines = [l for l in r.stdout.splitlines() if "LAMMPS stopped in stages 1-2" in l]
    assert len(lines) == 1 and "ERROR" in lines[0], r.stdout + r.stderr


def test_stage_progress_from_the_log(tmp_path):
    """The heartbeat of stages 1-2: the last thermo step of a LAMMPS log, and the stages'
    total steps from the input's defaults and [vars]."""
    w = triaxial.LogWatcher(ROOT / "examples" / "triaxial_undrained" / "log.dense", None, print)
    assert w._step() == 93400 + 62617            # the end of the shearing run of that log
    log = tmp_path / "log.x"
    log.write_text("LAMMPS (4 Feb 2025)\n   Step          Time     v_H\n         0   0   0.05\n"
                   "      2000   0.004   0.049\n")
    assert triaxial.LogWatcher(log, None, print)._step() == 2000
    c = triaxial.load_config(_cfg(tmp_path, "[vars]\nngrow = 4\nncons = 1000\n"))
    assert triaxial.preparation_steps(c) == 4 * 4000 + 1000 + 13400
    c = triaxial.load_config(ROOT / "examples" / "triaxial_undrained" / "saturated_coarse.toml")
    assert triaxial.preparation_steps(c) == 10 * 4000 + 40000 + 13400 + 3000
