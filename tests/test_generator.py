"""Tests of the clump packing generator python/demsph/clumps.py and its data files."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import new_lammps

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

from demsph.clumps import (Box, Cylinder, PlacementError, clump_volume,  # noqa: E402
                           generate_clumps, grading_counts, write_data)

D0 = 4.5e-3
BOX = Box(0.0, 0.04, 0.0, 0.03, 0.0, 0.05)   # 150 clumps: solid fraction 0.15
CYL = Cylinder(0.01, -0.01, 0.02, 0.0, 0.05)  # 150 clumps: solid fraction 0.15


def union_volume(R, a):
    """2 (4/3) pi R^3 - (pi/12)(4R + l)(2R - l)^2, l = 2a (independent of the module)."""
    l = 2.0 * a
    return 2.0 * (4.0 / 3.0) * np.pi * R**3 - (np.pi / 12.0) * (4 * R + l) * (2 * R - l) ** 2


def min_clearance(cs):
    """Smallest surface gap between spheres of different clumps, brute force O(N^2)."""
    s = np.concatenate([cs.centres + cs.a[:, None] * cs.axes, cs.centres - cs.a[:, None] * cs.axes])
    r = np.concatenate([cs.R, cs.R])
    owner = np.concatenate([np.arange(len(cs)), np.arange(len(cs))])
    d = np.linalg.norm(s[:, None, :] - s[None, :, :], axis=2) - (r[:, None] + r[None, :])
    d[owner[:, None] == owner[None, :]] = np.inf
    return d.min()


def sphere_centres(cs):
    return (np.concatenate([cs.centres + cs.a[:, None] * cs.axes,
                            cs.centres - cs.a[:, None] * cs.axes]), np.concatenate([cs.R, cs.R]))


# ---------------------------------------------------------------- geometry of the packing
@pytest.mark.parametrize("region", [BOX, CYL], ids=["box", "cylinder"])
def test_no_overlap_inside_unit_axes(region):
    cs = generate_clumps(150, region, diameter=D0, overlap=0.8, seed=7)
    assert len(cs) == 150
    assert cs.centres.shape == (150, 3) and cs.axes.shape == (150, 3)
    assert min_clearance(cs) >= 0.0
    np.testing.assert_allclose(np.linalg.norm(cs.axes, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(cs.a, 0.5 * 0.2 * D0)
    np.testing.assert_allclose(cs.bounding_radius, 0.5 * D0 + 0.1 * D0)
    s, r = sphere_centres(cs)
    if isinstance(region, Box):
        lo, hi = region.bounds()
        assert np.all(s - r[:, None] >= lo - 1e-15) and np.all(s + r[:, None] <= hi + 1e-15)
    else:
        rho = np.hypot(s[:, 0] - region.cx, s[:, 1] - region.cy)
        assert np.all(rho + r <= region.radius + 1e-15)
        assert np.all(s[:, 2] - r >= region.zlo - 1e-15) and np.all(s[:, 2] + r <= region.zhi + 1e-15)


def test_constituent_spheres_not_bounding_spheres():
    """Clumps are allowed closer than their bounding spheres (a plain sphere packing of the
    bounding spheres would be looser): in a dense packing some bounding spheres overlap."""
    cs = generate_clumps(150, BOX, diameter=D0, overlap=0.5, seed=3)
    assert min_clearance(cs) >= 0.0
    c, rb = cs.centres, cs.bounding_radius
    d = np.linalg.norm(c[:, None] - c[None, :], axis=2) - (rb[:, None] + rb[None, :])
    np.fill_diagonal(d, np.inf)
    assert d.min() < 0.0


def test_gap_and_contain_bounding():
    gap = 0.2e-3
    cs = generate_clumps(80, BOX, diameter=D0, seed=5, gap=gap, contain="bounding")
    assert min_clearance(cs) >= gap * (1 - 1e-12)
    lo, hi = BOX.bounds()
    rb = cs.bounding_radius[:, None]
    assert np.all(cs.centres - rb >= lo - 1e-15) and np.all(cs.centres + rb <= hi + 1e-15)


def test_axes_isotropic():
    cs = generate_clumps(2000, Box(0, 0.12, 0, 0.12, 0, 0.12), diameter=D0, seed=11)
    e = cs.axes
    # uniform on the sphere: <e e^T> = I/3, |<e>| small
    np.testing.assert_allclose(e.T @ e / len(e), np.eye(3) / 3, atol=0.03)
    assert np.all(np.abs(e.mean(axis=0)) < 0.05)


def test_grading_mass_fractions():
    grading = [(4.5e-3, 0.5), (3.0e-3, 0.3), (2.0e-3, 0.2)]
    n = 400
    cs = generate_clumps(n, Box(0, 0.06, 0, 0.06, 0, 0.06), grading=grading, overlap=0.8, seed=2)
    assert len(cs) == n
    assert min_clearance(cs) >= 0.0
    assert set(np.round(cs.D, 12)) == {4.5e-3, 3.0e-3, 2.0e-3}
    vol = union_volume(cs.R, cs.a)
    for d, f in grading:
        sel = np.isclose(cs.D, d)
        frac = vol[sel].sum() / vol.sum()
        # rounding to whole clumps: within the volume of one clump of that size
        assert abs(frac - f) <= vol[sel][0] / vol.sum() + 1e-12
    counts = grading_counts(n, grading, 0.8)
    assert sum(c for _, c in counts) == n


def test_drange():
    cs = generate_clumps(300, Box(0, 0.05, 0, 0.05, 0, 0.05), drange=(2e-3, 4e-3), seed=9)
    assert np.all((cs.D >= 2e-3) & (cs.D <= 4e-3))
    assert cs.D.max() - cs.D.min() > 1.5e-3
    assert min_clearance(cs) >= 0.0
    np.testing.assert_allclose(cs.a, 0.1 * cs.D)


def test_reproducible_seed():
    a = generate_clumps(100, CYL, diameter=D0, seed=42)
    b = generate_clumps(100, CYL, diameter=D0, seed=42)
    c = generate_clumps(100, CYL, diameter=D0, seed=43)
    for x, y in ((a.centres, b.centres), (a.axes, b.axes), (a.D, b.D), (a.a, b.a)):
        np.testing.assert_array_equal(x, y)
    assert not np.allclose(a.centres, c.centres)


def test_failure_is_reported():
    with pytest.raises(PlacementError, match=r"placed \d+ of 5000 clumps") as exc:
        generate_clumps(5000, BOX, diameter=D0, seed=1, max_tries=200)
    assert 0 < exc.value.placed < 5000 and exc.value.requested == 5000
    with pytest.raises(PlacementError, match="does not fit"):
        generate_clumps(1, Box(0, 0.004, 0, 0.1, 0, 0.1), diameter=D0)
    with pytest.raises(ValueError):
        generate_clumps(10, BOX, diameter=D0, overlap=1.0)
    with pytest.raises(ValueError):
        generate_clumps(10, BOX, diameter=D0, drange=(1e-3, 2e-3))


def test_volume_formula():
    # one sphere for a = 0, two disjoint spheres for a = R (l = 2R)
    R = 1.7
    assert clump_volume(2 * R, 0.0) == pytest.approx(4 / 3 * np.pi * R**3)
    assert clump_volume(2 * R, R) == pytest.approx(8 / 3 * np.pi * R**3)
    assert clump_volume(2 * R, 0.3) == pytest.approx(union_volume(R, 0.3))


# ---------------------------------------------------------------- data file and LAMMPS
def test_cli(tmp_path):
    out = tmp_path / "data.cli"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    p = subprocess.run([sys.executable, "-m", "demsph.clumps", "--n", "50", "--cylinder", "0", "0",
                        "0.02", "0", "0.03", "--diameter", "4.5e-3", "--seed", "4", "--out", str(out)],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "placed 50 of 50" in p.stdout
    text = out.read_text()
    assert "50 atoms" in text and "Atoms # sphere" in text and "\nClumps\n" in text
    p = subprocess.run([sys.executable, "-m", "demsph.clumps", "--n", "5000", "--box", "0", "0.02",
                        "0", "0.02", "0", "0.02", "--diameter", "4.5e-3", "--max-tries", "50",
                        "--out", str(tmp_path / "fail")],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 1 and "placed" in p.stderr and "of 5000" in p.stderr
    assert not (tmp_path / "fail").exists()


@pytest.mark.parametrize("newton", ["on", "off"])
def test_lammps_reads_data_and_set_clump_mass(tmp_path, newton):
    grading = [(4.5e-3, 0.7), (2.5e-3, 0.3)]
    cs = generate_clumps(120, Box(-0.01, 0.02, 0.0, 0.03, 0.0, 0.03), grading=grading,
                         overlap=0.8, seed=21)
    path = tmp_path / "data.clumps"
    write_data(path, cs, density=1.0)
    rho = 2650.0
    L = new_lammps()
    try:
        L.commands_string(f"""
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
newton {newton}
boundary f f f
fix cl all property/atom d2_clump 4 ghost yes
read_data {path} fix cl NULL Clumps
set_clump all density {rho}
""")
        assert L.get_natoms() == len(cs)
        tag = L.numpy.extract_atom("id").copy()
        order = np.argsort(tag)
        x = L.numpy.extract_atom("x")[order]
        radius = L.numpy.extract_atom("radius")[order]
        rmass = L.numpy.extract_atom("rmass")[order]
        L.command("variable ex atom d2_clump[1]")
        L.command("variable ey atom d2_clump[2]")
        L.command("variable ez atom d2_clump[3]")
        L.command("variable ha atom d2_clump[4]")
        e = np.column_stack([np.array(L.numpy.extract_variable(v, "all", 1))[order]
                             for v in ("ex", "ey", "ez")])
        ha = np.array(L.numpy.extract_variable("ha", "all", 1))[order]

        np.testing.assert_allclose(x, cs.centres, rtol=0, atol=1e-13)   # 12 digits in the file
        np.testing.assert_allclose(radius, cs.bounding_radius, rtol=1e-11)
        np.testing.assert_allclose(e, cs.axes, rtol=0, atol=1e-11)
        np.testing.assert_allclose(ha, cs.a, rtol=1e-11)
        R = radius - ha
        np.testing.assert_allclose(R, cs.R, rtol=1e-10)
        np.testing.assert_allclose(rmass, rho * union_volume(cs.R, cs.a), rtol=1e-10)

        # the placed clumps do not touch: no sphere-sphere contact in pair granular/clump
        L.commands_string("""
pair_style granular/clump
pair_coeff * * kn 5e6 kt 5e6 mu 0.5
compute cp all pair granular/clump
thermo_style custom step c_cp[1] c_cp[2]
run 0
""")
        assert L.get_thermo("c_cp[1]") == 0.0 and L.get_thermo("c_cp[2]") == 0.0
    finally:
        L.close()


def test_paper_clump_mass(tmp_path):
    """4.5 mm spheres, 80 % overlap, 2650 kg/m3 (khalili2024.demsph grain): m = 1.6387e-4 kg."""
    cs = generate_clumps(10, BOX, diameter=4.5e-3, overlap=0.8, seed=1)
    path = tmp_path / "data.paper"
    cs.write_data(path)
    L = new_lammps()
    try:
        L.commands_string(f"""
units si
atom_style sphere
fix cl all property/atom d2_clump 4 ghost yes
read_data {path} fix cl NULL Clumps
set_clump all material khalili2024.demsph grain
""")
        np.testing.assert_allclose(L.numpy.extract_atom("rmass"), 1.6387e-4, rtol=2e-4)
    finally:
        L.close()


def test_sph_particles_fill_the_specimen_and_wrap_it():
    """demsph.specimen.sph_particles: the fluid's cell volumes add up to pi R^2 H exactly;
    fluid inside r < R between the platens, boundary outside (rings beyond R, or planes
    beyond a platen over the disc to the outer ring); every fluid particle has a neighbour
    about dx away (spacing of the ring layout), and the wall particles nearest to the
    outermost fluid ring are one radial spacing away."""
    from demsph.specimen import sph_particles
    R, H, dx = 12.5e-3, 48e-3, 2e-3
    fl, vf, bd, vb = sph_particles(R, H, dx, layers=3)
    assert vf.sum() == pytest.approx(np.pi * R * R * H, rel=1e-12)
    rf = np.hypot(fl[:, 0], fl[:, 1])
    assert rf.max() < R and fl[:, 2].min() > 0 and fl[:, 2].max() < H
    rb = np.hypot(bd[:, 0], bd[:, 1])
    side = (bd[:, 2] > 0) & (bd[:, 2] < H)
    assert rb[side].min() > R and np.all((bd[~side, 2] < 0) | (bd[~side, 2] > H))
    assert rb[~side].max() == pytest.approx(R + 2.5 * R / round(R / dx), rel=1e-12)
    # nearest-neighbour distances of a sample of fluid particles (brute force)
    rng = np.random.default_rng(1)
    for i in rng.choice(len(fl), 200, replace=False):
        d = np.linalg.norm(fl - fl[i], axis=1)
        d[i] = np.inf
        assert 0.5 * dx < d.min() < 1.3 * dx
    # outermost fluid ring at R - dr/2, first boundary ring at R + dr/2
    dr = R / round(R / dx)
    assert rf.max() == pytest.approx(R - 0.5 * dr, rel=1e-12)
    assert rb[side].min() == pytest.approx(R + 0.5 * dr, rel=1e-12)
    with pytest.raises(ValueError):
        sph_particles(R, H, -1.0)


def test_cli_writes_the_sph_particles(tmp_path):
    """python -m demsph.specimen --sph DX writes sph.data (types 3 and 4) for read_data add append."""
    out = subprocess.run([sys.executable, "-m", "demsph.specimen", "--n", "20", "--radius", "8e-3",
                          "--out", str(tmp_path / "s.data"), "--sph", "2e-3", "--layers", "2",
                          "--sph-out", str(tmp_path / "sph.data")], capture_output=True, text=True, check=True)
    info = json.loads(out.stdout.splitlines()[0])
    txt = (tmp_path / "sph.data").read_text().splitlines()
    atoms = [ln.split() for ln in txt[txt.index("Atoms # sphere") + 2:] if ln.strip()]
    types = [int(a[1]) for a in atoms]
    assert types.count(3) == info["nfluid"] and types.count(4) == info["nboundary"] > 0
