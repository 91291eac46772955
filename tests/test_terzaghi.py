"""fix sph/open (issue 14): a pressure-prescribed outflow boundary of the SPH fluid, and the
Terzaghi consolidation of a saturated grain column drained through it.

The consolidation scene is bench/terzaghi.py's (its docstring and doc/terzaghi.rst have the
set-up and the scaling: spheres D = 4.5 mm on a simple-cubic lattice, kn = 1e3 N/m, pore fluid
320 times as viscous as water, c0 = 20 m/s); bench/RESULTS_terzaghi.md has the numbers of
three resolutions.  The accounting scenes below are a periodic fluid block streaming through
the open plane, so that particles really leave.
"""
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import parse_thermo, run_lmp

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import terzaghi  # noqa: E402

# ------------------------------------------------------------------ consolidation


def test_terzaghi_consolidation_against_the_series():
    """nc = 6 (dx = 2.99 mm, h = 6 mm): k from the Darcy run, m_v from the dry oedometric
    step, c_v = k / (gamma_w (m_v + n / K_f)), then the consolidation (load ramped over 200
    steps, 2400 steps, T_v to 1.93).  Measured (bench/RESULTS_terzaghi.md): m_v = 4.7447e-6
    1/Pa (the lattice's springs in series to 2e-7), K = k/gamma_w = 1.548e-7 m2/(Pa s)
    (Kozeny-Carman with Ergun's 150: 1.66e-7), c_v = 0.02615 m2/s, u0 = 1603 Pa.
    Tolerances (doc/terzaghi.rst): from T_v = 0.05 on, the base pore pressure within 25 % of
    u0 and the settlement within 8 % of its final value (measured 20.1 % and 5.9 %: the early
    response still lags the series); from T_v = 0.5 on, 12 % and 7 % (measured 9.6 % and
    5.0 %; the largest late error is at T_v = 0.5, carried over from the early lag).  With
    drag on the platen grains above the drained plane (fix sph/drag open keep, the
    behaviour before 22 Dec 2026) the early errors were 38 % and 11 %, which this test
    would fail.  The fluid mass inside + the mass expelled stays the initial mass to
    round-off.

    The base window averages out a pressure pattern along the column: over the sixths of
    the column below the drained plane (terzaghi.profile_errors) the largest error is 0.13
    to 0.28 of u0 (base first: 0.179 / 0.248 / 0.195 / 0.284 / 0.170 / 0.129), and the last
    output (T_v 1.81) reads 316 / -368 / -230 / -388 / 43 / -203 Pa against the series'
    28 to 4 Pa: a static pattern whose mean (-140 Pa) is 9 % of u0 below the back pressure
    (doc/terzaghi.rst, "The pressure along the column").  Asserted: every sixth within 0.35
    of u0 and the column's last mean within 0.15 u0 of the series' (both fail if the
    pattern grows)."""
    oed = terzaghi.oedometer()
    assert oed["S"] == pytest.approx(oed["S_lattice"], rel=1e-4)
    dk = terzaghi.darcy(6)
    assert dk["drag_over_body"] == pytest.approx(1.0, abs=2e-3)
    assert dk["K"] == pytest.approx(1.55e-7, rel=0.05)
    res = terzaghi.consolidation(6)
    c = terzaghi.compare(res, dk["K"], oed["m_v"])
    a = c["table"]
    late = a[a[:, 0] >= 0.5]
    eu_late = np.max(np.abs(late[:, 1] - late[:, 2])) / c["u0"]
    eS_late = np.max(np.abs(late[:, 3] - late[:, 4])) / (oed["m_v"] * res["g"]["zmon"] * terzaghi.DSIG)
    print({k: v for k, v in c.items() if k != "table"}, eu_late, eS_late, res["wall_s"])
    assert c["Tv_end"] > 1.5
    assert eu_late < 0.12
    assert eS_late < 0.07
    assert c["err_u"] < 0.25
    assert c["err_S"] < 0.08
    m = np.array([r["c_mf"] + r["f_open[1]"] for r in res["rows"] if "f_open[1]" in r])
    assert np.max(np.abs(m - m[0])) < 1e-12 * m[0]
    pr = terzaghi.profile_errors(res, dk["K"], oed["m_v"])
    print("sixths", pr["err"], pr["last"])
    assert pr["last"] is not None and pr["last"][0] > 1.5
    assert np.all(pr["err"] < 0.35)
    assert abs(np.mean(pr["last"][1]) - np.mean(pr["last"][2])) < 0.15 * pr["u0"]


def test_the_fluid_stores_n_over_Kf_in_the_bed():
    """The storage term n/K_f of c_v, measured directly: the periodic bed of the Darcy run
    (nc = 6) compressed along z by e = 1e-3 and 2e-3 with grains and fluid moved together
    (no relative flow).  The pore volume falls by e V, so the Tait pressure rises by
    B [(n/(n - e))^7 - 1] (K_f e/n to first order).  Measured: 0.9995 times that at both
    strains (859.2 and 1733.2 Pa against 859.6 and 1734.0): the SPH fluid stores what the
    theory's n/K_f says, so the early lag of doc/terzaghi.rst is not a storage error."""
    out = terzaghi.affine_storage(6)
    print(out)
    for o in out:
        assert o["dp"] == pytest.approx(o["dp_theory"], rel=3e-3)


# ------------------------------------------------------------------ accounting scenes

STREAM = r"""
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
region box block 0 6e-3 0 6e-3 -4.5e-3 30e-3 units box
create_box 2 box
lattice sc 1e-3 origin 0.5 0.5 0.5
region fl block 0 6e-3 0 6e-3 0 20e-3 units box
region wb block 0 6e-3 0 6e-3 -4e-3 0 units box
create_atoms 1 region fl
create_atoms 2 region wb
group fluid type 1
set group all diameter 1e-4
set group all mass 1e-6

pair_style sph/porous h 2e-3 rho0 1000 c0 10 mu 1e-3 property none wall extrapolate
pair_coeff * * fluid boundary
neighbor 3e-4 bin
fix nf fluid nve
fix open fluid sph/open plane z 14e-3 side above pressure ${P} buffer 4e-3 every 10
variable ma atom mass
compute mf fluid reduce sum v_ma
variable bad atom (z>14e-3)*abs(d_demsph_pf-${P})
compute bad fluid reduce max v_bad
thermo_style custom step atoms c_mf f_open[1] f_open[2] f_open[3] f_open[4] f_open f_open[5] f_open[6] c_bad
thermo_modify format float %.17g lost error
thermo 50
timestep 2e-5
"""


def _stream(tmp_path, nprocs=1, steps=600, P=7000.0, extra=""):
    tmp_path.mkdir(parents=True, exist_ok=True)
    log = run_lmp(STREAM + extra + f"run {steps}\n", tmp_path, nprocs, variables={"P": P})
    return [r for r in parse_thermo(log) if "f_open[1]" in r]


def test_open_mass_balance_outputs_and_buffer_pressure(tmp_path):
    """A fluid block over a wall, streaming up at 0.3 m/s through the plane z = 14 mm (buffer 4 mm,
    pressure pback = B = rho0 c0^2/7): particles beyond the buffer are deleted (every 10 steps) and counted;
    fluid inside + expelled = initial mass to round-off; the count of particles out equals the
    drop of the atom count; every particle above the plane has the pressure P exactly;
    f_open = f_open[1]."""
    rows = _stream(tmp_path)
    m0 = rows[0]["c_mf"]
    n0 = rows[0]["Atoms"]
    assert rows[-1]["f_open[2]"] > 100                    # particles really left
    for r in rows:
        assert r["c_mf"] + r["f_open[1]"] == pytest.approx(m0, rel=1e-13)
        assert n0 - r["Atoms"] == r["f_open[2]"]
        assert r["f_open"] == r["f_open[1]"]
        assert r["f_open[4]"] == pytest.approx(r["f_open[3]"] * 1e-6, rel=1e-12)
        assert r["c_bad"] == 0.0
    assert rows[-1]["f_open[3]"] > 0


def test_open_two_ranks_same_accounting(tmp_path):
    """The streaming block on 1 and 2 ranks: same particles out, same mass out and inside."""
    r1 = _stream(tmp_path / "a", 1, steps=300)
    r2 = _stream(tmp_path / "b", 2, steps=300)
    assert len(r1) == len(r2)
    for a, b in zip(r1, r2):
        assert a["f_open[2]"] == b["f_open[2]"]
        assert a["Atoms"] == b["Atoms"]
        assert a["f_open[1]"] == pytest.approx(b["f_open[1]"], rel=1e-12, abs=1e-20)
        assert a["c_mf"] == pytest.approx(b["c_mf"], rel=1e-12)
        assert a["f_open[5]"] == pytest.approx(b["f_open[5]"], rel=1e-6, abs=1e-9)


def test_open_restart_in_the_middle(tmp_path):
    """write_restart after 300 steps, read_restart and 300 more: the cumulative outputs
    (mass and particles out) continue from their values, and the run matches the
    uninterrupted one."""
    full = _stream(tmp_path / "full", 1, steps=600)
    (tmp_path / "r").mkdir()
    run_lmp(STREAM + "run 300\nwrite_restart mid.restart\n", tmp_path / "r", 1, variables={"P": 7000.0})
    cont = r"""
read_restart mid.restart
comm_modify vel yes
neighbor 3e-4 bin
fix nf fluid nve
fix open fluid sph/open plane z 14e-3 side above pressure ${P} buffer 4e-3 every 10
variable ma atom mass
compute mf fluid reduce sum v_ma
thermo_style custom step atoms c_mf f_open[1] f_open[2]
thermo_modify format float %.17g lost error
thermo 50
timestep 2e-5
run 300
"""
    log = run_lmp(cont, tmp_path / "r", 1, variables={"P": 7000.0})
    rows = [r for r in parse_thermo(log) if "f_open[1]" in r]
    ref = {r["Step"]: r for r in full}
    assert rows[0]["Step"] == 300
    assert rows[0]["f_open[2]"] == ref[300]["f_open[2]"] > 0
    for r in rows:
        q = ref[r["Step"]]
        assert r["f_open[2]"] == q["f_open[2]"]
        assert r["f_open[1]"] == pytest.approx(q["f_open[1]"], rel=1e-12)
        assert r["c_mf"] + r["f_open[1]"] == pytest.approx(full[0]["c_mf"], rel=1e-13)


def test_terzaghi_restart_in_the_middle_of_consolidation(tmp_path):
    """The consolidation column (nc = 4) restarted after 300 of 600 loading steps (T_v 0.24
    of 0.48): the continuation equals "run 300; run 300" in one input to round-off (base
    pore pressure, settlement, fluid mass, mass expelled; the grain contact histories, the
    wall's and fix sph/open's state come from the restart file), and both stay within 1e-5
    of u0 and of the final settlement of the uninterrupted "run 600".  (The set-up of a new
    run rebuilds the neighbour lists, which reorders the sums; the sign(v) of the grains'
    local damping then amplifies the round-off: measured 5e-6 u0 after 50 steps.)"""
    full = terzaghi.consolidation(4, nrun=600, keep=str(tmp_path / "full"))
    split = terzaghi.consolidation(4, nrun=300, keep=str(tmp_path / "split"), tail="run 300\n")
    half = terzaghi.consolidation(4, nrun=300, keep=str(tmp_path / "half"),
                                  tail="write_restart mid.restart\n")
    assert half["z0"] == full["z0"] == split["z0"]
    rows = terzaghi.restart_continuation(half, 300)
    ref = {r["Step"]: r for r in full["cons"]}
    spl = {r["Step"]: r for r in split["cons"]}
    assert rows[0]["Step"] == 300 and rows[-1]["Step"] == 600
    u0, S_inf = 1603.5, 0.361e-3
    for r in rows:
        q, p = ref[r["Step"]], spl[r["Step"]]
        assert r["v_ubase"] == pytest.approx(p["v_ubase"], abs=1e-9 * u0)
        assert r["v_ztr"] == pytest.approx(p["v_ztr"], abs=1e-9 * S_inf)
        assert r["c_mf"] + r["f_open[1]"] == pytest.approx(p["c_mf"] + p["f_open[1]"], rel=1e-14)
        assert r["v_ubase"] == pytest.approx(q["v_ubase"], abs=1e-5 * u0)
        assert r["v_ztr"] == pytest.approx(q["v_ztr"], abs=1e-5 * S_inf)


def test_terzaghi_two_ranks(tmp_path):
    """The consolidation column (nc = 4, 300 loading steps) on 1 and 2 ranks: the base pore
    pressure and the settlement agree within 1e-5 of u0 and of the final settlement (the
    summation order differs; see the restart test for the amplification), the fluid mass
    balance is exact on both."""
    r1 = terzaghi.consolidation(4, nrun=300, keep=str(tmp_path / "one"))
    r2 = terzaghi.consolidation(4, nrun=300, keep=str(tmp_path / "two"), nprocs=2)
    u0, S_inf = 1603.5, 0.361e-3
    a = {r["Step"]: r for r in r1["cons"]}
    assert len(r2["cons"]) == len(r1["cons"])
    for r in r2["cons"]:
        q = a[r["Step"]]
        assert r["v_ubase"] == pytest.approx(q["v_ubase"], abs=1e-5 * u0)
        assert r["v_ztr"] == pytest.approx(q["v_ztr"], abs=1e-5 * S_inf)
        assert r["c_mf"] + r["f_open[1]"] == pytest.approx(q["c_mf"] + q["f_open[1]"], rel=1e-13)


# ------------------------------------------------------------------ bad inputs

BASE = r"""
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
region box block 0 4e-3 0 4e-3 0 8e-3 units box
create_box 2 box
lattice sc 1e-3 origin 0.5 0.5 0.5
create_atoms 1 box
group fluid type 1
set group fluid diameter 1e-4
set group fluid mass 1e-6
"""
PAIR = "pair_style sph/porous h 2e-3 rho0 1000 c0 10 mu 1e-3 property none\npair_coeff * * fluid boundary\n"
BAD = [
    ("fix o fluid sph/open side above pressure 0\n", "missing plane"),
    ("fix o fluid sph/open plane w 1e-3 side above pressure 0\n", "plane w: must be x, y or z"),
    ("fix o fluid sph/open plane z 1e-3 pressure 0\n", "missing side"),
    ("fix o fluid sph/open plane z 1e-3 side up pressure 0\n", "side up: must be above or below"),
    ("fix o fluid sph/open plane z 1e-3 side above\n", "missing pressure"),
    ("fix o fluid sph/open plane z 1e-3 side above pressure 0 buffer 0\n", "buffer 0: must be > 0"),
    ("fix o fluid sph/open plane z 1e-3 side above pressure 0 layer -1\n", "layer -1: must be > 0"),
    ("fix o fluid sph/open plane z 1e-3 side above pressure 0 velocity fast\n", "velocity fast"),
    ("fix o fluid sph/open plane z 1e-3 side above pressure 0 every -2\n", "every -2: must be >= 0"),
    ("fix o fluid sph/open plane z 1e-3 side above pressure 0 colour red\n", "Unknown fix sph/open keyword colour"),
    ("fix o fluid sph/open plane z 1e-3 side above pressure 0 inflow 0\n", "inflow 0: must be > 0"),
    ("fix o fluid sph/open plane z 1e-3 side above pressure 0 velocity free inflow 1e-3\n",
     "inflow needs velocity extrapolate"),
    ("fix o fluid sph/open plane z 1e-3 side above pressure 0 buffer\n", "buffer needs a value"),
    ("pair_style zero 2e-3\npair_coeff * *\nfix o fluid sph/open plane z 1e-3 side above pressure 0\nrun 0\n",
     "requires pair_style sph/porous"),
    ("set atom 1 type 2\nfix o all sph/open plane z 1e-3 side above pressure 0\nrun 0\n",
     "not fluid particles of pair sph/porous"),
]


@pytest.mark.parametrize("cmd,msg", BAD)
def test_bad_inputs(tmp_path, cmd, msg):
    text = BASE + (PAIR if "pair_style" not in cmd else "") + cmd
    with pytest.raises(RuntimeError) as e:
        run_lmp(text, tmp_path, 1)
    assert msg in str(e.value)


def test_warns_about_a_force_fix_defined_after_it(tmp_path):
    """The buffer's forces are cleared in post_force: a force fix defined after fix sph/open
    would act on the buffer particles again, which the fix says at init."""
    text = BASE + PAIR + ("fix nf fluid nve\nfix o fluid sph/open plane z 6e-3 side above pressure 14285.7\n"
                          "fix g fluid addforce 0 0 1e-6\ntimestep 1e-5\nrun 2\n")
    log = run_lmp(text, tmp_path, 1)
    assert "fix sph/open o: fix g is defined after it" in log


THROUGH = r"""
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
region box block 0 6e-3 0 6e-3 -8e-3 28e-3 units box
create_box 1 box
lattice sc 1e-3 origin 0.5 0.5 0.5
region fl block 0 6e-3 0 6e-3 -2e-3 22e-3 units box
create_atoms 1 region fl
group fluid type 1
set group all diameter 1e-4
set group all mass 1e-6
pair_style sph/porous h 2e-3 rho0 1000 c0 10 mu 1e-3 property none
pair_coeff * * fluid
neighbor 3e-4 bin
fix nf fluid nve
fix top fluid sph/open plane z 18e-3 side above pressure $(v_pb+500) buffer 4e-3 inflow 1e-3 every 10
fix bot fluid sph/open plane z 2e-3 side below pressure $(v_pb-500) buffer 4e-3 every 10
variable ma atom mass
compute mf fluid reduce sum v_ma
thermo_style custom step atoms c_mf f_top[7] f_top[8] f_top[3] f_bot[1] f_bot[2] f_top[5]
thermo_modify format float %.17g lost error
thermo 50
timestep 2e-5
"""


@pytest.mark.parametrize("nprocs", [1, 2])
def test_inflow_through_flow_between_two_open_planes(tmp_path, nprocs):
    """Fluid between two open planes, 500 Pa above pback at the top (inflow: the buffer moves
    in and is refilled with layers of spacing 1 mm at its outer edge) and 500 Pa below at the
    bottom (outflow): fluid inside + expelled - created = initial mass to round-off, the top
    buffer stays filled (at least 3 of its 4 layers), particles are created and deleted, on
    1 and 2 ranks alike."""
    log = run_lmp(THROUGH + "run 600\n", tmp_path, nprocs, variables={"pb": 1e5 / 7})
    rows = [r for r in parse_thermo(log) if "f_top[7]" in r]
    m0 = rows[0]["c_mf"]
    for r in rows:
        assert r["c_mf"] + r["f_bot[1]"] - r["f_top[7]"] == pytest.approx(m0, rel=1e-13)
        assert r["f_top[3]"] >= 3 * 36
    assert rows[-1]["f_top[8]"] >= 2 * 36 and rows[-1]["f_bot[2]"] >= 2 * 36
    assert rows[-1]["f_top[5]"] < 0          # the buffer moves inward
    print(rows[-1])
