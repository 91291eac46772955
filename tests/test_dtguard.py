"""The stable time-step guard (fix DEMSPH_DTGUARD, issue 10): every DEMSPH style computes
its limits; the binding one is reported once per run; a run beyond a limit stops at its
start by default (dtcheck error), runs unprotected only with dtcheck warn.

The stiff cases end to end: a settled pile at a time step that is fine for kn = 5e6 N/m,
then kn x100 at the same step.  With the guard off ('dtcheck warn') the same run really is
unstable (the kinetic energy explodes), so the guard stops what would be wrong, and at
0.9 x the reported limit the run is stable."""
import numpy as np
import pytest

from conftest import new_lammps, parse_thermo, run_lmp

PILE = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary f f f
fix cl all property/atom d2_clump 4 ghost yes
region box block -0.02 0.02 -0.02 0.02 -0.005 0.04
create_box 2 box
# a floor of frozen spheres (type 2) and a column of clumps (type 1) resting on it
lattice sc 4.0e-3 origin 0.5 0.5 0.5
region floor block -0.008 0.008 -0.008 0.008 -0.004 0.0 units box
create_atoms 2 region floor
region col block -0.004 0.004 -0.004 0.004 0.003 0.016 units box
lattice sc 4.4e-3 origin 0.5 0.5 0.5
create_atoms 1 region col
group floor type 2
group grains type 1
set_clump floor diameter 4.0e-3 single density 2650
set_clump grains diameter 3.0e-3 overlap 0.8 axis random 7 density 2650
pair_style granular/clump {pair}
pair_coeff * * kn {kn} kt {kn} mu 0.5 dampn 0.0
fix fr floor freeze
fix nve grains nve/clump
fix g grains gravity 9.81 vector 0 0 -1
compute ke grains ke
thermo_style custom step c_ke f_DEMSPH_DTGUARD
thermo 50
timestep {dt}
"""


def pile(L, kn=5e6, dt=1e-6, pair=""):
    L.commands_string(PILE.format(kn=kn, dt=dt, pair=pair))


def test_limit_reported_and_kn_x100_stops_at_start():
    L = new_lammps()
    pile(L, kn=5e6, dt=1e-6)
    L.command("run 0")
    lim = L.extract_fix("DEMSPH_DTGUARD", 0, 0)
    assert 1e-6 < lim < 1e-5
    # kn x 100: the limit drops 10x; the same step stops at the run start, naming the step,
    # the limit and the style (before: a WARNING, then "Lost atoms" many steps later)
    L.command("pair_coeff * * kn 5e8 kt 5e8 mu 0.5")
    with pytest.raises(Exception, match=r"Time step 1e-06 exceeds the stable limit .* of pair granular/clump"):
        L.command("run 100")
    L.close()


def test_reported_limit_scales_with_stiffness():
    """dt_crit = 2 / sqrt(2 k_max w_max): x100 in k gives /10 in the limit (exactly)."""
    L = new_lammps()
    pile(L, kn=5e6, dt=1e-7)
    L.command("run 0")
    l1 = L.extract_fix("DEMSPH_DTGUARD", 0, 0)
    L.command("pair_coeff * * kn 5e8 kt 5e8 mu 0.5")
    L.command("run 0")
    l2 = L.extract_fix("DEMSPH_DTGUARD", 0, 0)
    assert l1 / l2 == pytest.approx(10.0, rel=1e-12)
    L.close()


CAGE = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary p p p
fix cl all property/atom d2_clump 4 ghost yes
lattice sc 3.5e-3
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
set_clump all diameter 3.0e-3 overlap 0.8 axis random 7 density 2650
pair_style granular/clump {pair}
pair_coeff * * kn {kn} kt {kn} mu 0.5
fix nve all nve/clump
compute ke all ke
variable etot equal c_ke+f_nve[2]+pe
thermo_style custom step c_ke f_nve[2] pe v_etot
thermo 20
timestep {dt}
"""


def _energy(tmp_path, kn, dt_factor, steps):
    """27 clumps on a periodic lattice, 3.5 mm apart (bounding diameter 3.6 mm, spheres 3 mm
    with random axes): persistent contacts, no damping, no friction work lost in elastic
    jiggling beyond slip.  Returns the total energy KE + KE_rot + PE over the run, at
    dt = dt_factor x the reported limit (guard in warn mode)."""
    L = new_lammps()
    L.commands_string(CAGE.format(kn=kn, dt=1e-9, pair=""))
    L.command("run 0")
    lim = L.extract_fix("DEMSPH_DTGUARD", 0, 0)
    L.close()
    tmp_path.mkdir(parents=True, exist_ok=True)
    log = run_lmp(CAGE.format(kn=kn, dt=dt_factor * lim, pair="dtcheck warn") +
                  f"run {steps}\n", tmp_path)
    e = np.array([r["v_etot"] for r in parse_thermo(log)])
    return e, log, lim


def test_the_limit_is_meaningful(tmp_path):
    """kn = 5e8 N/m (x100 the material's).  At 0.9 x the reported limit the energy of the
    elastic cage is conserved up to the Coulomb slip (it can only decrease: max E <= 1.01 E0);
    at 4 x the limit (2 x the single-contact critical step 2/sqrt(2 k w) that the guard halves
    for multiple contacts) velocity Verlet is unstable: the energy grows by orders of
    magnitude within 20 steps and LAMMPS stops with "Lost atoms", which never names the step."""
    e_ok, log_ok, lim = _energy(tmp_path / "ok", 5e8, 0.9, 400)
    assert "WARNING: Time step" not in log_ok
    assert "DEMSPH time step" in log_ok and "(binding)" in log_ok
    assert e_ok[0] > 0.0
    assert e_ok.max() <= 1.01 * e_ok[0]
    # unprotected: what the guard prevents (energy x 1e4 in 20 steps, then "Lost atoms")
    with pytest.raises(RuntimeError, match="Lost atoms") as exc:
        _energy(tmp_path / "bad", 5e8, 4.0, 400)
    assert "running unprotected (dtcheck warn)" in str(exc.value)


def test_report_once_per_change(tmp_path):
    """One report line per run start, not repeated while nothing changed (run pre no)."""
    log = run_lmp(PILE.format(kn=5e6, dt=1e-6, pair="") + "run 10\nrun 10 pre no\nrun 10 pre no\n",
                  tmp_path)
    assert log.count("DEMSPH time step 1e-06:") == 1
    (tmp_path / "b").mkdir()
    log2 = run_lmp(PILE.format(kn=5e6, dt=1e-6, pair="") + "run 10\ntimestep 5e-7\nrun 10\n",
                   tmp_path / "b")
    assert log2.count("DEMSPH time step 1e-06:") == 1
    assert log2.count("DEMSPH time step 5e-07:") == 1


def test_dtcheck_no_is_reported_unchecked():
    L = new_lammps()
    pile(L, kn=5e6, dt=1e-4, pair="dtcheck no")
    L.command("run 0")    # no error: unchecked
    assert L.extract_fix("DEMSPH_DTGUARD", 0, 0) == 0.0
    L.close()


def test_bad_dtcheck_value():
    L = new_lammps()
    with pytest.raises(Exception, match="dtcheck value maybe"):
        pile(L, pair="dtcheck maybe")
    L.close()


HYBRID = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary p p p
fix geom all property/atom d2_geom 4 ghost yes
region box block 0 0.021 0 0.021 0 0.021
create_box 2 box
lattice sc 3.5e-3 origin 0.5 0.5 0.5
create_atoms 1 box
set type 1 diameter 0.0
set type 1 mass 4.2875e-5
create_atoms 2 single 0.007 0.007 0.007 units box
create_atoms 2 single 0.0145 0.0145 0.0145 units box
group fluid type 1
group grains type 2
set_clump grains diameter 4.5e-3 overlap 0.8 axis random 5 material khalili2024.demsph grain property geom
pair_style hybrid/overlay sph/porous h 4.2e-3 rho0 1000 c0 10 mu 1e-3 granular/clump property geom
pair_coeff * * sph/porous fluid solid
pair_coeff 2 2 granular/clump kn 5e6 kt 5e6 mu 0.5
fix nf fluid nve
fix ng grains nve/clump
timestep 1e-6
"""


def test_guard_and_property_see_every_hybrid_sub_style(tmp_path):
    """pair hybrid/overlay with sph/porous listed first: the guard lists the limits of both
    sub-styles (the hybrid style answers extract() for its first sub-style only), and the
    property geom given to granular/clump is the one sph/porous and fix nve/clump use."""
    log = run_lmp(HYBRID + "run 5\n", tmp_path)
    line = next(l for l in log.splitlines() if l.startswith("DEMSPH time step"))
    assert "pair granular/clump contact springs" in line
    assert "pair sph/porous" in line and "acoustic" in line


def test_unintegrated_bodies_are_walls():
    """A floor of light spheres that no fix moves is a wall for the guard (w = 0), as one in
    a fix freeze group: the binding limit is that of the integrated clumps."""
    L = new_lammps()
    pile(L, kn=5e6, dt=1e-7)
    L.command("set_clump floor diameter 2.0e-3 single density 2650")    # lighter than a clump
    L.command("run 0")
    with_freeze = L.extract_fix("DEMSPH_DTGUARD", 0, 0)
    L.command("unfix fr")
    L.command("run 0")
    assert L.extract_fix("DEMSPH_DTGUARD", 0, 0) == pytest.approx(with_freeze, rel=1e-12)
    # integrating the floor too makes its light spheres the most agile bodies
    L.command("fix nvef floor nve/clump")
    L.command("run 0")
    assert L.extract_fix("DEMSPH_DTGUARD", 0, 0) < 0.999 * with_freeze
    L.close()


def test_local_damping_lowers_the_contact_limit_by_sqrt_1_plus_alpha():
    """Velocity Verlet with Cundall damping alpha is stable only for
    omega dt < 2/sqrt(1 + alpha) (doc/pair_granular_clump.rst; bisection on the 1-DOF map in
    tests/cpp): the pair's and the wall's limits with fix nve/clump damp 0.7 are those
    without damping divided by sqrt(1.7), to round-off, and a body integrated by an
    undamped fix keeps the undamped limit.  Measured consequence (bench/RESULTS_dt_sweep.md):
    at 0.63 of the damped limit the quick triaxial specimen's q was 60 % too high."""
    def limits(damp):
        L = new_lammps()
        pile(L, dt=1e-7)
        L.commands_string(f"unfix nve\nfix nve grains nve/clump damp {damp}\n"
                          "fix w grains wall/clump kn 5e6 kt 5e6 mu 0.5 zplane -0.02 NULL\n"
                          "run 0")
        g = L.extract_fix("DEMSPH_DTGUARD", 0, 0)
        return g
    l0, l7, l3 = limits(0.0), limits(0.7), limits(0.3)
    assert l7 == pytest.approx(l0 / np.sqrt(1.7), rel=1e-12)
    assert l3 == pytest.approx(l0 / np.sqrt(1.3), rel=1e-12)
    # a pile step of 0.9 x the undamped limit now stops at the start with damping 0.7,
    # naming the damping in the message
    L = new_lammps()
    pile(L, dt=0.9 * l0)
    L.commands_string("unfix nve\nfix nve grains nve/clump damp 0.7")
    with pytest.raises(Exception, match=rf"exceeds the stable limit {l7:.6g} of pair granular/clump"):
        L.command("run 10")



def test_wall_limit_reads_the_damping_of_the_integrator():
    """fix wall/clump binds when the pair's margin is wide (dtsafety 0.99 x 2/sqrt(2 k w)
    against the wall's 0.5 x 2/sqrt(k w)): its limit with damp 0.7 is the undamped one /
    sqrt(1.7) to round-off."""
    def wall_limit(damp):
        L = new_lammps()
        pile(L, dt=1e-7, pair="dtsafety 0.99")
        L.commands_string(f"unfix nve\nfix nve grains nve/clump damp {damp}\n"
                          "fix w grains wall/clump kn 5e6 kt 5e6 mu 0.5 zplane -0.02 NULL\n"
                          "run 0")
        return L.extract_fix("DEMSPH_DTGUARD", 0, 0)
    w0, w7 = wall_limit(0.0), wall_limit(0.7)
    assert w7 == pytest.approx(w0 / np.sqrt(1.7), rel=1e-12)


def test_damped_limit_same_on_1_and_3_ranks(tmp_path):
    """The damped limits are global reductions (the most agile body and its damping found on
    whichever rank owns it): the guard's binding limit of the pile with a damped pair
    (damp 0.7 on the grains, the undamped floor frozen) and a damped wall is the same on 1
    and 3 ranks to round-off, and equals the 1-rank undamped one / sqrt(1.7)."""
    base = PILE.format(kn=5e6, dt=1e-7, pair="") .replace("fix nve grains nve/clump", "fix nve grains nve/clump damp 0.7")
    inp = base + "fix w grains wall/clump kn 5e6 kt 5e6 mu 0.5 zplane -0.004 NULL\nrun 0\n"
    lims = []
    for n in (1, 3):
        wd = tmp_path / f"r{n}"
        wd.mkdir()
        log = run_lmp(inp.replace("thermo_style custom step c_ke f_DEMSPH_DTGUARD",
                                  "thermo_style custom step c_ke f_DEMSPH_DTGUARD\nthermo_modify format float %.15g"),
                      wd, n)
        lims.append([r for r in parse_thermo(log) if "f_DEMSPH_DTGUARD" in r][-1]["f_DEMSPH_DTGUARD"])
    assert lims[1] == pytest.approx(lims[0], rel=1e-12)
    L = new_lammps()
    pile(L, dt=1e-7)
    L.command("run 0")
    assert lims[0] == pytest.approx(L.extract_fix("DEMSPH_DTGUARD", 0, 0) / np.sqrt(1.7), rel=1e-12)
    L.close()
