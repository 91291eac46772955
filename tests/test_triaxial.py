"""Drained triaxial tests of the quick specimen (examples/triaxial_drained): preparation by
radius expansion, isotropic consolidation, drained shearing of a dense and a loose specimen
(qualitative features of sand, not a curve fitted to itself), MPI and restart.

One module-scoped fixture runs the example input for both densities (about 1 minute on 2
ranks); the tests read its outputs."""
import pathlib
import re
import shutil

import numpy as np
import pytest

from conftest import read_dump, run_lmp

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "triaxial_drained"
P = 50e3


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    from demsph.specimen import make_specimen, write_specimen
    out = {}
    base = tmp_path_factory.mktemp("triaxial")
    clumps, nodes, info = make_specimen(200, 12.5e-3)
    for prep, name in (("grain_dense", "dense"), ("grain_loose", "loose")):
        wd = base / name
        wd.mkdir()
        write_specimen(wd / "data.specimen", clumps, nodes, info)
        text = (EXAMPLE / "in.triaxial_drained").read_text()
        log = run_lmp(text, wd, 2, variables={
            "data": "data.specimen", "nrow": info["nrow"], "ncol": info["ncol"], "first": info["first"],
            "H0": f"{info['H0']:.12g}", "prep": prep, "out": "tx.txt"}, timeout=900)
        out[name] = dict(log=log, tx=np.loadtxt(wd / "tx.txt"), dir=wd, info=info)
    return out


def _number(log, pattern):
    return float(re.search(pattern, log).group(1))


def bins(tx, edges=(0, 0.03, 0.06, 0.09, 0.12, 0.1501), col=3):
    ea, q = tx[:, 1], tx[:, col]
    return np.array([q[(ea >= a) & (ea < b)].mean() for a, b in zip(edges[:-1], edges[1:])])


def eta(tx):
    """Stress ratio of the grains, (sigma1 - sigma_r) / ((sigma1 + 2 sigma_r) / 3), with the
    radial stress measured from the grain contacts on the membrane (column 8): it removes the
    extra confinement the membrane adds while a dense specimen dilates (sigma_r up to 1.4 P
    at 15 % strain, doc/fix_membrane_wall.rst)."""
    s1, sr = tx[:, 5], tx[:, 7]
    out = tx.copy()
    out[:, 3] = (s1 - sr) / ((s1 + 2 * sr) / 3)
    return out


def test_radius_expansion_reaches_the_target_porosity(runs):
    """Clumps placed at 0.7 of their size grow to full size inside the held membrane between
    fixed platens; the porosity is then the specimen generator's target 0.48 (the paper's
    initial porosity), to within 0.005 (the membrane's inner face vs the nominal radius).
    Measured: 0.4776."""
    for r in runs.values():
        n = _number(r["log"], r"radius expansion to D = \S+ \(\S+\): porosity ([0-9.]+)")
        assert n == pytest.approx(0.48, abs=0.005)


def test_isotropic_consolidation_stresses(runs):
    """After consolidation at P = 50 kPa (time averages of every step over the last 5000
    steps): sigma1 from the grain forces on the top platen within 2 % of P (the servo of
    demsph_servo.h), and the mean effective stress from the contacts, (sigma1 + 2 sigma_r) / 3
    with sigma_r the radial stress from the grain contact forces on the membrane (middle half
    of the rows), within 2 % (the issue's criterion).  Measured over five packings, dense
    and loose: sigma1 49.96-50.00 kPa, sigma_r 48.5-51.5 kPa, p' -2.0 to +2.05 %."""
    for r in runs.values():
        s1 = _number(r["log"], r"time averages over the last \S+ steps: sigma1 ([0-9.e+]+)")
        smid = _number(r["log"], r"sigma_r middle half ([0-9.e+]+)")
        print("sigma1", s1, "sigma_r middle", smid, "p'", (s1 + 2 * smid) / 3)
        assert s1 == pytest.approx(P, rel=0.02)
        assert (s1 + 2 * smid) / 3 == pytest.approx(P, rel=0.02)


def test_no_grain_escapes_up_to_15_percent_axial_strain(runs):
    for r in runs.values():
        tx = r["tx"]
        assert tx[-1, 1] > 0.145
        assert np.all(tx[:, 9] == 0)
        assert "outside the membrane" not in r["log"]


def test_dense_specimen_peaks_softens_and_dilates(runs):
    """Dense (prepared without friction): the grains' stress ratio eta (bin means over 3 % of
    strain) has its maximum before 9 % axial strain, and the mean over 9-15 % is more than
    5 % below it (softening); the specimen dilates from the start (eps_v < -1 % at 2 %,
    < -5 % at the end).  Measured on four packings: peak / late mean 1.21, 1.11, 1.10 and
    1.22 (the example's: eta 1.54/1.56/1.52/1.33/1.23); eps_v -1.9 % at 2 % and -8.0 % at
    15 % (example)."""
    tx = runs["dense"]["tx"]
    b = bins(eta(tx))
    print("dense eta bins:", b, "q bins:", bins(tx), "eps_v(2%):", np.interp(0.02, tx[:, 1], tx[:, 2]),
          "end:", tx[-1, 2])
    assert b[:3].max() > 1.05 * b[3:].mean()
    assert np.argmax(b) < 3
    assert np.interp(0.02, tx[:, 1], tx[:, 2]) < -0.01
    assert tx[-1, 2] < -0.05


def test_loose_specimen_contracts_without_a_peak(runs):
    """Loose (prepared with friction 1.0): the specimen contracts (eps_v > +0.5 % at 5 %;
    measured +1.7 to +2.1 % on four packings) and does not soften beyond the scatter: the
    mean of eta over 9-15 % is at least 0.90 of its largest bin before 9 % (measured ratios
    1.28, 1.26, 1.02 and 0.93, against 0.82-0.91 for the dense specimens; single 3 % bins
    scatter by about 10 % with 200 clumps), and it starts well below the dense one."""
    tx = runs["loose"]["tx"]
    b = bins(eta(tx))
    print("loose eta bins:", b, "eps_v(5%):", np.interp(0.05, tx[:, 1], tx[:, 2]))
    assert np.interp(0.05, tx[:, 1], tx[:, 2]) > 0.005
    assert b[3:].mean() >= 0.90 * b[:3].max()
    assert b[0] < 0.8 * bins(eta(runs["dense"]["tx"]))[0]


def test_dense_and_loose_approach_a_common_critical_state(runs):
    """Towards the critical state the stress ratios converge: the gap between dense and loose
    eta at 12-15 % strain is less than half the gap in the first 3 %, and both lie between
    0.9 and 1.8 (friction angles 23-44 degrees).  Measured (example): gap 0.86 -> 0.31,
    eta 1.38 and 1.07 at 12-15 %."""
    d, l = bins(eta(runs["dense"]["tx"])), bins(eta(runs["loose"]["tx"]))
    print("eta dense", d, "loose", l)
    assert abs(d[-1] - l[-1]) < 0.5 * abs(d[0] - l[0])
    assert 0.9 < d[-1] < 1.8 and 0.9 < l[-1] < 1.8


SHEAR = r"""
read_restart {restart}
fix             cl all property/atom d2_clump 4 ghost yes
comm_modify     vel yes cutoff 8e-3
neighbor        0.5e-3 bin
neigh_modify    exclude type 2 2
fix             mw memb membrane/wall grid {nrow} {ncol} {first} axis 0 0 pressure 50e3 &
                kspring 3000 tension 0.1 platens 0 {H0} grains grains material khalili2024.demsph grain
fix             ig grains nve/clump damp 0.7
fix             im memb nve/clump damp 0.1
{modify}
timestep        2e-6
thermo_style    custom step f_mw[2] f_mw[7] f_mw[9]
thermo_modify   format float %.15g
run             {n}
{after}
write_dump      all custom out.dump id x y z vx vy vz modify sort id format float %.17g
"""


def _shear(wd, r, restart, n, nprocs=1, modify="fix_modify mw reference top velocity -0.05", after=""):
    info = r["info"]
    inp = SHEAR.format(restart=restart, nrow=info["nrow"], ncol=info["ncol"], first=info["first"],
                       H0=info["H0"], modify=modify, n=n, after=after)
    log = run_lmp(inp, wd, nprocs)
    return read_dump(wd / "out.dump"), log


def test_mpi_one_and_two_ranks_agree(runs, tmp_path):
    """Shearing from the consolidated dense specimen on 1 and 2 ranks (grain contacts, membrane
    forces with ghost grid neighbours, platen forces, global sums): after 10 steps positions
    agree to 1e-15 m and velocities to 1e-9 of the largest.  Measured (max differences): 0 m and 3.5e-17 m/s after
    10 steps, 4.6e-17 m and 1.0e-11 m/s after 50, 2e-10 m after 200: Cundall damping
    switches with the sign of each velocity, so a round-off difference in a velocity near
    zero becomes a finite force difference and the trajectories part at ~x2 per step
    (as for any DEM run with local damping; the test horizon is therefore short)."""
    rs = runs["dense"]["dir"] / "consolidated.restart"
    out = []
    for k, npr in enumerate((1, 2)):
        wd = tmp_path / f"r{npr}"
        wd.mkdir()
        shutil.copy(rs, wd / "c.restart")
        d, _ = _shear(wd, runs["dense"], "c.restart", 10, npr)
        out.append(d)
    for key in ("x", "y", "z"):
        np.testing.assert_allclose(out[1][key], out[0][key], rtol=0, atol=1e-15, err_msg=key)
    vmax = max(np.abs(out[0][k]).max() for k in ("vx", "vy", "vz"))
    for key in ("vx", "vy", "vz"):
        np.testing.assert_allclose(out[1][key], out[0][key], rtol=0, atol=1e-9 * vmax, err_msg=key)
    assert np.abs(out[0]["vz"]).max() > 1e-3    # the specimen is really being sheared


def test_restart_in_the_middle_of_shearing_continues_identically(runs, tmp_path):
    """Shearing 100 steps, write_restart, then 10 more, against read_restart + 10 steps: the
    same positions and velocities to round-off (platen position and velocity, mode,
    reference, ring rest lengths from the fix's restart data; contact history from the
    pair's).  The horizon is short for the reason given in the MPI test."""
    rs = runs["dense"]["dir"] / "consolidated.restart"
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    shutil.copy(rs, a / "c.restart")
    ref, _ = _shear(a, runs["dense"], "c.restart", 100, after="write_restart mid.restart\nrun 10")
    out, log = _shear(a, runs["dense"], "mid.restart", 10, modify="")
    for key in ("x", "y", "z", "vx", "vy", "vz"):
        np.testing.assert_allclose(out[key], ref[key], rtol=0, atol=1e-15, err_msg=key)
    # the restored fix moves the top platen at the restored velocity: -0.05 m/s x 10 steps
    from conftest import parse_thermo
    rows = [r for r in parse_thermo(log) if "f_mw[9]" in r]
    assert rows[-1]["f_mw[9]"] - rows[0]["f_mw[9]"] == pytest.approx(-0.05 * 10 * 2e-6, rel=1e-9)
