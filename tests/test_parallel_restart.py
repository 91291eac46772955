"""MPI invariance and restart continuity of granular/clump + nve/clump.

A periodic box of 216 randomly oriented 80 % clumps on a compressed simple cubic lattice
(spacing 5.0 mm < bounding diameter 5.4 mm, solid fraction 0.49) with random velocities and
spins: contacts form, slide and break from the first step, so tangential history and
ghost-atom axes matter.

Tolerance and horizon: on 1, 2 and 4 ranks the forces on ghost atoms are summed in a
different order, so results differ by round-off that a granular system amplifies
chaotically.  Measured on 1 vs 2 ranks (max over atoms): forces at step 0 agree to 3e-17
relative; position differences are 6e-17 m after 50 steps, 5e-16 m after 100, 1.7e-14 m
after 200 and 2e-11 m after 400 steps (about x30 per 100 steps).  Horizon: 200 steps, where
round-off is still < 1e-11 of a grain diameter; we require 1e-10 * D for positions and
1e-8 relative for velocities and spins.  A missing ghost update or lost history gives
differences of order 1e-6 and more (the lost-history control run below shows it).
"""
import numpy as np
import pytest

from conftest import parse_thermo, read_dump, run_lmp

D = 4.5e-3

SYSTEM = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary p p p
newton ${newton}
fix cl all property/atom d2_clump 4 ghost yes
read_data data.lattice fix cl NULL Clumps
set_clump all material khalili2024.demsph grain
pair_style granular/clump
pair_coeff 1 1 kn 5e6 kt 5e6 mu 0.5 dampn 0.1
pair_coeff 2 2 kn 2e6 kt 1.5e6 mu 0.3
velocity all create 1.0 4928 dist gaussian
variable vs atom 1.0
velocity all scale 1.0
"""

# velocity create with 'temperature' in SI for heavy particles is tiny; set speeds directly
SPEEDS = """
variable vx atom 0.8*(random(-1,1,1234)-0.0)
""".strip()

DYNAMICS = """
fix nve all nve/clump
compute p all pair granular/clump
thermo_style custom step c_p[1] c_p[2] f_nve[1] f_nve[2]
thermo 100
timestep 2e-6
"""

DUMP = "write_dump all custom {name} id x y z vx vy vz omegax omegay omegaz fx fy fz d2_clump[1] d2_clump[2] d2_clump[3] modify sort id format float %22.17g\n"


def initial_velocities():
    # deterministic per-atom velocities via atom-style variables seeded independently of ranks
    return """
variable ux atom 0.5*sin(id*12.9898)
variable uy atom 0.5*sin(id*78.233)
variable uz atom 0.5*sin(id*37.719)
variable wx atom 200*sin(id*3.1)
variable wy atom 200*sin(id*5.7)
variable wz atom 200*sin(id*9.3)
velocity all set v_ux v_uy v_uz
set group all omega 0 0 0
"""


def lattice_data(path, n=6, spacing=5.0e-3, seed=991):
    """n^3 clumps on a simple cubic lattice, IDs in lattice order (independent of ranks),
    random unit axes, 30 % of type 2; written as a data file with a Clumps section."""
    rng = np.random.default_rng(seed)
    a = 0.5 * (1 - 0.8) * D
    L = n * spacing
    lines = ["DEMSPH test lattice", "", f"{n**3} atoms", "2 atom types", "",
             f"0 {L} xlo xhi", f"0 {L} ylo yhi", f"0 {L} zlo zhi", "", "Atoms # sphere", ""]
    clumps = ["", "Clumps", ""]
    k = 0
    for i in range(n):
        for j in range(n):
            for m in range(n):
                k += 1
                t = 2 if rng.random() < 0.3 else 1
                e = rng.normal(size=3)
                e /= np.linalg.norm(e)
                lines.append(f"{k} {t} {D + 2 * a:.17g} 1000 {i * spacing:.17g} {j * spacing:.17g} {m * spacing:.17g}")
                clumps.append(f"{k} {e[0]:.17g} {e[1]:.17g} {e[2]:.17g} {a:.17g}")
    path.write_text("\n".join(lines + clumps) + "\n")


def build_input(steps_before, steps_after, restart=None, dumpname="final.dump"):
    s = SYSTEM.replace("velocity all create 1.0 4928 dist gaussian\nvariable vs atom 1.0\nvelocity all scale 1.0\n", "")
    s += initial_velocities()
    s += DYNAMICS
    s += f"run {steps_before}\n"
    if restart:
        s += f"write_restart {restart}\nwrite_data mid.data\n"
    if steps_after:
        s += f"run {steps_after}\n"
    s += DUMP.format(name=dumpname)
    return s


BOX = 6 * 5.0e-3  # periodic box length of lattice_data()


def compare(d1, d2, xtol, vtol):
    for k in ("x", "y", "z"):
        d = d1[k] - d2[k]
        d -= BOX * np.round(d / BOX)  # an atom may be wrapped in one run, not yet in the other
        np.testing.assert_allclose(d, 0.0, rtol=0, atol=xtol)
    vscale = max(np.abs(d1["vx"]).max(), 1e-30)
    for k in ("vx", "vy", "vz"):
        np.testing.assert_allclose(d1[k], d2[k], rtol=0, atol=vtol * vscale)
    wscale = max(np.abs(d1["omegax"]).max(), 1e-30)
    for k in ("omegax", "omegay", "omegaz"):
        np.testing.assert_allclose(d1[k], d2[k], rtol=0, atol=vtol * wscale)


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    wd = tmp_path_factory.mktemp("np1")
    lattice_data(wd / "data.lattice")
    log = run_lmp(build_input(200, 0), wd, 1, {"newton": "on"})
    return read_dump(wd / "final.dump"), log


@pytest.mark.parametrize("nprocs,newton", [(2, "on"), (2, "off"), (4, "on"), (1, "off")])
def test_ranks_and_newton_give_same_trajectory(serial_run, tmp_path, nprocs, newton):
    ref, log = serial_run
    lattice_data(tmp_path / "data.lattice")
    # contacts must have happened during the run (else the test proves nothing)
    contacts = [row["c_p[1]"] for row in parse_thermo(log)]
    assert len(contacts) >= 3 and max(contacts) > 100 and min(contacts) > 5
    run_lmp(build_input(200, 0), tmp_path, nprocs, {"newton": newton})
    out = read_dump(tmp_path / "final.dump")
    assert len(out["x"]) == 216
    compare(ref, out, xtol=1e-10 * D, vtol=1e-8)


RESTART_TAIL = """
read_restart {restart}
fix cl all property/atom d2_clump 4 ghost yes
{pair}
fix nve all nve/clump
compute p all pair granular/clump
thermo_style custom step c_p[1] c_p[2] f_nve[1] f_nve[2]
thermo 100
run {steps}
"""


@pytest.mark.parametrize("nprocs", [1, 2])
def test_restart_continues_identically_with_contact_history(tmp_path, nprocs):
    """write_restart after 200 steps, then 1000 more steps, equals read_restart + 1000 steps,
    bit for bit (positions, velocities, spins, axes).  Measured: exactly equal after 200 and
    1000 steps on 1 and 2 ranks; any lost or perturbed state, even at round-off, would grow
    chaotically (x30 per 100 steps, see the module docstring) to ~1e-3 of D over 1000 steps.
    Control: re-specifying the pair style after read_restart drops the contact history; that
    run must differ visibly, which shows the comparison is sensitive to lost history."""
    lattice_data(tmp_path / "data.lattice")
    run_lmp(build_input(200, 1000, restart="mid.restart", dumpname="full.dump"), tmp_path,
            nprocs, {"newton": "on"})
    full = read_dump(tmp_path / "full.dump")

    tail = RESTART_TAIL.format(restart="mid.restart", pair="", steps=1000)
    run_lmp("newton on\n" + tail + DUMP.format(name="cont.dump"), tmp_path, nprocs)
    cont = read_dump(tmp_path / "cont.dump")
    for k in ("x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz"):
        np.testing.assert_array_equal(full[k], cont[k], err_msg=k)
    # the axes survive too
    for k in ("d2_clump[1]", "d2_clump[2]", "d2_clump[3]"):
        np.testing.assert_array_equal(full[k], cont[k], err_msg=k)

    # control: the same state from a data file (positions, velocities, spins, axes, but no
    # contact history) must continue differently
    lost = f"""
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
newton on
boundary p p p
fix cl all property/atom d2_clump 4 ghost yes
read_data mid.data fix cl NULL cl
pair_style granular/clump
pair_coeff 1 1 kn 5e6 kt 5e6 mu 0.5 dampn 0.1
pair_coeff 2 2 kn 2e6 kt 1.5e6 mu 0.3
{DYNAMICS}
run 200
"""
    run_lmp(lost + DUMP.format(name="lost.dump"), tmp_path, nprocs)
    lostd = read_dump(tmp_path / "lost.dump")
    tail = RESTART_TAIL.format(restart="mid.restart", pair="", steps=200)
    run_lmp("newton on\n" + tail + DUMP.format(name="cont200.dump"), tmp_path, nprocs)
    full = read_dump(tmp_path / "cont200.dump")
    dv = np.abs(lostd["vx"] - full["vx"]).max() / np.abs(full["vx"]).max()
    assert dv > 1e-6, "losing the contact history should change the continuation"


def test_split_run_equals_single_run(tmp_path):
    """'run 200' and 'run 100; run 100' give the same trajectory: the force evaluation in a
    run's setup must not advance the tangential springs.  Without dashpots only: a run's
    setup evaluates velocity-dependent forces with full-step velocities where the step itself
    uses half-step ones (as in every LAMMPS granular style), so with dampn > 0 split runs
    differ by O(dt) in the damping force."""
    lattice_data(tmp_path / "data.lattice")
    nodamp = lambda text: text.replace("dampn 0.1", "dampn 0.0")
    run_lmp(nodamp(build_input(200, 0, dumpname="one.dump")), tmp_path, 1, {"newton": "on"})
    run_lmp(nodamp(build_input(100, 100, dumpname="two.dump")), tmp_path, 1, {"newton": "on"})
    compare(read_dump(tmp_path / "one.dump"), read_dump(tmp_path / "two.dump"),
            xtol=1e-10 * D, vtol=1e-8)


def _stats(log):
    rows = parse_thermo(log)[1:]
    return {k: np.mean([r[k] for r in rows]) for k in ("c_p[1]", "f_nve[1]", "f_nve[2]")}, len(rows)


def test_long_run_statistics_agree_on_1_2_and_4_ranks(tmp_path):
    """2000 steps (10x the trajectory horizon of test_ranks_and_newton_give_same_trajectory):
    by then round-off has made the trajectories on different rank counts part (positions
    differ by ~1e-5 m after 1000 steps), so the comparison is of time averages (thermo every
    20 steps, 100 samples) of the number of contacts (c_p[1]) and the translational and
    rotational kinetic energies (f_nve[1], f_nve[2]) of the cooling granular gas: 2 and 4
    ranks within 4 %, 1 % and 0.5 % of 1 rank.  Tolerances: measured 1 / 2 / 4 ranks
    19.02 / 19.11 / 18.83 contacts, 0.09723 / 0.09738 / 0.09727 J, 0.08629 / 0.08628 /
    0.08627 J; two chaos controls on 1 rank (one velocity component of one atom changed by
    1e-12 relative) 19.16 / 18.94, 0.09726 / 0.09724, 0.08630 / 0.08629: the chaotic scatter
    is ~1 %, 0.2 % and 0.03 %, the tolerances 3-15x that.  Lost contact history, wrong
    ghost axes or rank-dependent forces change the dissipation and the contact count by more."""
    lattice_data(tmp_path / "data.lattice")
    out = {}
    for npr in (1, 2, 4):
        log = run_lmp(build_input(2000, 0, dumpname=f"s{npr}.dump").replace("thermo 100", "thermo 20"),
                      tmp_path, npr, {"newton": "on"})
        out[npr], n = _stats(log)
        assert n == 100
        print(npr, "ranks:", out[npr])
    d1, d4 = read_dump(tmp_path / "s1.dump"), read_dump(tmp_path / "s4.dump")
    wrap = lambda d: np.abs(d - BOX * np.round(d / BOX)).max()
    print("positions parted by", max(wrap(d1[k] - d4[k]) for k in ("x", "y", "z")), "m")
    for npr in (2, 4):
        assert out[npr]["c_p[1]"] == pytest.approx(out[1]["c_p[1]"], rel=0.04)
        assert out[npr]["f_nve[1]"] == pytest.approx(out[1]["f_nve[1]"], rel=0.01)
        assert out[npr]["f_nve[2]"] == pytest.approx(out[1]["f_nve[2]"], rel=0.005)
    assert out[1]["c_p[1]"] > 5    # contacts all along
