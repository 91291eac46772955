"""fix servo/undrained (doc/fix_servo_undrained.rst): the undrained triaxial test of the quick
specimen (examples/triaxial_undrained): constant volume in shearing, Skempton's B under an
undrained isotropic load (incompressible and with a finite Kf), a uniform pore pressure
exerts no net force on a grain in the fluid, 1 vs 2 ranks, restart mid-shear, bad input.

One module-scoped fixture runs the example input (dense preparation, consolidation, then
undrained shearing to 1 % axial strain) on 2 ranks (40-60 s); the other tests start from
its consolidated.restart.  The whole module: 85 s on a shared 2-core machine."""
import pathlib
import re
import shutil

import numpy as np
import pytest

from conftest import new_lammps, parse_thermo, read_dump, run_lmp

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "triaxial_undrained"
P = 50e3


@pytest.fixture(scope="module")
def cons(tmp_path_factory):
    from demsph.specimen import make_specimen, write_specimen
    wd = tmp_path_factory.mktemp("undrained")
    clumps, nodes, info = make_specimen(200, 12.5e-3)
    write_specimen(wd / "data.specimen", clumps, nodes, info)
    log = run_lmp((EXAMPLE / "in.triaxial_undrained").read_text(), wd, 2, variables={
        "data": "data.specimen", "nrow": info["nrow"], "ncol": info["ncol"], "first": info["first"],
        "H0": f"{info['H0']:.12g}", "prep": "grain_dense", "out": "tx.txt", "eamax": 0.01,
        "nthermo": 100}, timeout=900)
    return dict(dir=wd, info=info, log=log, tx=np.loadtxt(wd / "tx.txt"))


# shearing / loading from the consolidated restart (the example's stage 3 settings)
SCENE = r"""
read_restart    {restart}
fix             cl all property/atom d2_clump 4 ghost yes
comm_modify     vel yes cutoff 8e-3
neighbor        0.5e-3 bin
neigh_modify    exclude type 2 2
pair_style      granular/clump dtsafety 0.8
pair_coeff      * * file khalili2024.demsph grain membrane
fix             bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no dtsafety 0.8
fix             top grains wall/clump file khalili2024.demsph grain zplane NULL {H0} friction no &
                motion fixed area v_A dtsafety 0.8
compute         tx grains triaxial membrane mb walls bot top
variable        A equal c_tx
variable        s3 equal {s3}
{servo}
fix             mb memb membrane grid {nrow} {ncol} {first} axis 0 0 pressure {pressure} &
                kspring 3000 tension 0.1 damping 10 walls bot top
{integ}
timestep        2e-6
thermo_style    custom step f_und[1] f_und[2] f_und[6] f_und[9] f_und[10] f_und[12] c_tx[4] c_tx[5] ke
thermo_modify   format float %.17g
thermo          {nthermo}
{body}
"""
SERVO = "fix und all servo/undrained triaxial tx sigma3 v_s3 kskel 1e7 {extra}"


DAMPED = "fix             ig grains nve/clump damp {gdamp}\nfix             im memb nve/clump damp 0.1"
# no Cundall damping; new fix IDs (the restart holds the damped integrators' per-atom data)
UNDAMPED = "fix             igu grains nve/clump\nfix             imu memb nve/clump"


def scene(cons, restart, body, s3=P, servo=SERVO, extra="", pressure="v_p3", nthermo=100, gdamp=0.7,
          integ=DAMPED):
    info = cons["info"]
    pre = "variable p3 equal v_s3-f_und\n" if pressure == "v_p3" else ""
    return SCENE.format(restart=restart, H0=info["H0"], nrow=info["nrow"], ncol=info["ncol"],
                        first=info["first"], s3=s3, servo=servo.format(extra=extra),
                        pressure=pressure, nthermo=nthermo, integ=integ.format(gdamp=gdamp), body=pre + body)


def rows_of(log, key="f_und[1]"):
    return [r for r in parse_thermo(log) if key in r]


def copy_restart(cons, wd):
    wd.mkdir(exist_ok=True)
    shutil.copy(cons["dir"] / "consolidated.restart", wd / "c.restart")
    return "c.restart"


def test_volume_is_constant_during_undrained_shearing(cons):
    """The example's undrained shearing of the dense quick specimen to 1 % axial strain
    (4700 steps at 0.05 m/s): the largest |eps_v| over every step of the shearing (output 12
    of the fix) stays below 1e-4 (measured 2.3e-5 with the default gains alpha 0.3, beta 100,
    kskel 1e7; 5.6e-5 with beta 10; with the servo's sign flipped the membrane breaks up
    within the first steps: an ERROR), while the specimen is really sheared: q rises above
    200 kPa (measured 416 kPa at the end) and u falls below -10 kPa (-34.6 kPa: the dense
    specimen would dilate, the servo holds it by a suction)."""
    m = re.search(r"^sheared undrained .*largest \|eps_v\| (\S+)\)", cons["log"], re.M)
    assert m, "the example prints the largest |eps_v|"
    evmax = float(m.group(1))
    tx = cons["tx"]
    print("largest |eps_v|", evmax, "q end", tx[-1, 3], "u end", tx[-1, 5])
    assert evmax < 1e-4
    assert np.abs(tx[:, 2]).max() < 1e-4
    assert tx[:, 3].max() > 2e5
    assert tx[-1, 5] < -1e4



def _isotropic(cons, wd, ds, kf=None, drained=False, nsteps=6000, nprocs=1, gdamp=0.7):
    """An isotropic load step d sigma3 = ds from the consolidated state: undrained (the servo;
    the top platen servoed to sigma3 - u, retargeted every 250 steps) or drained (membrane
    and platen at P + ds).  Returns the thermo rows."""
    rs = copy_restart(cons, wd)
    if drained:
        # the fix is there for its outputs (porosity); nothing reads its u
        body = f"fix_modify top motion servo {P + ds} 0.5 0.05\nrun {nsteps}\n"
        text = scene(cons, rs, body, s3=P + ds, pressure=f"{P + ds}", gdamp=gdamp)
    else:
        loop = "".join(f"fix_modify top motion servo $(v_s3-f_und) 0.5 0.05\nrun 250\n"
                       for _ in range(nsteps // 250))
        text = scene(cons, rs, loop, s3=P + ds, extra=(f"kf {kf}" if kf else ""), gdamp=gdamp)
    log = run_lmp(text, wd, nprocs)
    return rows_of(log)


def _u_late(rows, n=1000):
    return np.mean([r["f_und[1]"] for r in rows if r["Step"] >= rows[-1]["Step"] - n])


@pytest.fixture(scope="module")
def creep(cons, tmp_path_factory):
    """The undrained baseline: the same run with d sigma3 = 0.  The consolidated skeleton still
    creeps (a drained run at constant 50 kPa: eps_v 1.7e-3 after 20 000 steps); held at
    constant volume its creep becomes a slow rise of u (relaxation: measured 1830 Pa over the
    last 1000 of 6000 steps), which the baseline removes from B = (u - u_creep) / d sigma."""
    rows = _isotropic(cons, tmp_path_factory.mktemp("creep"), 0.0)
    return rows


def test_skempton_b_incompressible(cons, creep, tmp_path):
    """Undrained isotropic loading by d sigma3 = 10 and 40 kPa (the cell pressure steps, the
    membrane and the platen get sigma3 - u): u rises to d sigma within 2 % (B = 1 for an
    incompressible fluid and grains), B = (u - u_creep)/d sigma over the last 1000 of 6000
    steps, u_creep from the baseline with d sigma = 0.  Measured: B = 0.9966 (10 kPa) and
    1.0009 (40 kPa), largest |eps_v| 1.4e-5 and 5.1e-5 (without the baseline: 1.18 and
    1.047).  With the law's sign flipped the membrane breaks up (an ERROR)."""
    u0 = _u_late(creep)
    print(f"baseline (d sigma 0): u {u0:.1f} Pa")
    for ds in (10e3, 40e3):
        rows = _isotropic(cons, tmp_path / f"b{int(ds)}", ds)
        u = _u_late(rows)
        evmax = rows[-1]["f_und[12]"]
        print(f"d sigma {ds}: u {u:.1f}, B {(u - u0) / ds:.4f}, largest |eps_v| {evmax:.2e}")
        assert (u - u0) / ds == pytest.approx(1.0, abs=0.02)
        assert evmax < 1e-4


NKF = 20000
XKF = 0.1     # n K / Kf


def test_skempton_b_with_a_finite_kf(cons, tmp_path):
    """With kf KF the target volume follows dV/V0 = -n du/Kf: B = 1/(1 + n K/Kf), K the
    skeleton's bulk modulus from a drained isotropic step d sigma3 = 10 kPa of the same
    specimen over the same NKF = 20 000 steps, Kf with n K / Kf = XKF = 0.1 (B = 0.909).  The
    skeleton creeps (see the creep fixture), in the drained runs as a volume change, in the
    undrained ones as a rise of u: each response is taken against the same run with d sigma3
    = 0 (linear superposition; K measured the same for steps of 1, 2, 5 and 10 kPa),
    K = d sigma / (eps_v - eps_v,0), B = (u - u_0) / d sigma.  And it relaxes: its drained
    K is 8.7 MPa after 1000 steps, 2.5 MPa after 6000, 1.6 after 20 000, 1.44 after 37 000,
    so B approaches the formula from above as both runs settle.  Measured: K 1.585 MPa, n
    0.298, Kf 4.72 MPa: B 0.9232 against 0.9091 (+1.6 %); with n K/Kf = 0.25: 0.825 against
    0.800 (+3.2 %) after 20 000 steps, 0.850 (+6 %) after 6000 - hence the longer run and the
    smaller n K/Kf."""
    ds, n = 10e3, NKF
    dr = [_isotropic(cons, tmp_path / f"dr{k}", k * ds, drained=True, nsteps=n) for k in (0, 1)]
    evd = dr[1][-1]["c_tx[4]"] - dr[0][-1]["c_tx[4]"]
    K = ds / evd
    poro = dr[1][-1]["f_und[10]"]
    kf = poro * K / XKF
    ud = [_u_late(_isotropic(cons, tmp_path / f"kf{k}", k * ds, kf=kf, nsteps=n)) for k in (0, 1)]
    B = (ud[1] - ud[0]) / ds
    b = 1.0 / (1.0 + poro * K / kf)
    print(f"drained: eps_v {evd:.4e} (creep {dr[0][-1]['c_tx[4]']:.3e}), K {K:.4g} Pa, n {poro:.4f}; "
          f"kf {kf:.4g} Pa: u {ud[1]:.1f} (creep {ud[0]:.1f}), B {B:.4f}, formula {b:.4f}")
    assert B == pytest.approx(b, rel=0.02)


SHEAR_BODY = "fix_modify top motion velocity -0.05\n"


def _shear(cons, wd, n, nprocs=1, restart=None, after="", nthermo=100, servo=SERVO):
    rs = restart or copy_restart(cons, wd)
    body = SHEAR_BODY + f"run {n}\n{after}\n" + \
        "write_dump all custom out.dump id x y z vx vy vz modify sort id format float %.17g\n"
    log = run_lmp(scene(cons, rs, body, nthermo=nthermo, servo=servo), wd, nprocs)
    return log, read_dump(wd / "out.dump")


@pytest.mark.parametrize("nprocs", [1, 2])
def test_restart_in_the_middle_of_undrained_shearing_continues_identically(cons, tmp_path, nprocs):
    """Undrained shearing 300 steps, write_restart, 700 more, against read_restart + 700
    steps (the command given again, as LAMMPS fixes are): bit-identical positions and
    velocities and the same u at every output.  u, the previous volume error and the
    reference volume come from the file (the log says so); a lost or altered state (e.g. the
    reference retaken, or eprev reset) would be amplified by the damped dynamics, so equality
    is the check (checked: with eprev not restored every atom's position differs).  On 1
    and 2 ranks (the specimen's restart was written on 2)."""
    a = tmp_path / "a"
    ref_log, ref = _shear(cons, a, 300, nprocs, after="write_restart mid.restart\nrun 700")
    log, out = _shear(cons, a, 700, nprocs, restart="mid.restart")
    assert "Fix servo/undrained und: u = " in log and "from the restart file" in log
    assert "Fix servo/undrained und: reference volume" not in log    # not retaken
    for key in ("x", "y", "z", "vx", "vy", "vz"):
        np.testing.assert_array_equal(out[key], ref[key], err_msg=key)
    u_ref = {r["Step"]: r["f_und[1]"] for r in rows_of(ref_log)}
    u_new = {r["Step"]: r["f_und[1]"] for r in rows_of(log)}
    common = sorted(set(u_ref) & set(u_new))
    assert len(common) == 8 and all(u_ref[s] == u_new[s] for s in common)
    assert abs(u_new[common[-1]]) > 1e3    # the servo is really working


def _uhist(log):
    rows = rows_of(log)
    return np.array([r["f_und[1]"] for r in rows]), np.array([r["f_und[6]"] for r in rows])


def test_one_and_two_ranks_give_the_same_u_history(cons, tmp_path):
    """Undrained shearing on 1 and 2 ranks.  (1) 400 steps without Cundall damping (grains
    and membrane; round-off between rank counts grows slowly, see tests/test_triaxial.py): the
    u histories (every 20 steps) agree to 1e-6 of their range.  (2) 3000 steps (0.6 % axial
    strain) with the example's damping: the trajectories part within tens of steps, so the u
    histories (every 100 steps) are compared with a chaos control (1 rank, platen speed
    changed by 2e-7 relative): the largest deviation within 3 times the control's.  The
    servo's inputs are fix membrane's reduced volume, the same on any rank count; a
    rank-local volume would give u off by the factor of the ranks.  Measured: (1) u range
    40.4 kPa, largest difference 3.0e-6 Pa (7e-11); (2) u range 28.3 kPa, largest difference
    3.66 kPa against 3.34 kPa for the chaos control (q at the end 407 / 393 / 388 kPa)."""
    und = {}
    for npr in (1, 2):
        wd = tmp_path / f"u{npr}"
        rs = copy_restart(cons, wd)
        und[npr] = _uhist(run_lmp(scene(cons, rs, SHEAR_BODY + "run 400\n", nthermo=20, integ=UNDAMPED), wd, npr))[0]
    span0 = und[1].max() - und[1].min()
    d0 = np.abs(und[2] - und[1]).max()
    print(f"undamped 400 steps: u range {span0:.1f} Pa, max |u2 - u1| {d0:.3e} Pa")
    assert len(und[1]) == len(und[2]) == 21 and span0 > 1e3
    assert d0 < 1e-6 * span0
    hist = {}
    for tag, npr, vel in (("1", 1, "-0.05"), ("2", 2, "-0.05"), ("c", 1, "-0.05000001")):
        wd = tmp_path / tag
        rs = copy_restart(cons, wd)
        body = f"fix_modify top motion velocity {vel}\nrun 3000\n"
        hist[tag] = _uhist(run_lmp(scene(cons, rs, body), wd, npr))
    (u1, q1), (u2, q2), (uc, qc) = hist["1"], hist["2"], hist["c"]
    d12, dc = np.abs(u2 - u1).max(), np.abs(uc - u1).max()
    span = u1.max() - u1.min()
    print(f"damped 3000 steps: u range {span:.0f} Pa; max |u2 - u1| {d12:.1f} Pa, chaos control {dc:.1f} Pa; "
          f"q end {q1[-1]:.0f} / {q2[-1]:.0f} / {qc[-1]:.0f}")
    assert len(u1) == len(u2) == 31
    assert span > 1e4
    assert d12 < 3 * dc


# a membrane scene without grains' load (tests/test_triaxial_tally.py), for the errors
ERR_SCENE = r"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes cutoff 6e-3
fix cl all property/atom d2_clump 4 ghost yes
read_data {data} fix cl NULL Clumps
group memb type 2
group grains type 1
set type 2 density 5e5
pair_style granular/clump
pair_coeff * * file khalili2024.demsph grain membrane
neigh_modify exclude type 2 2
fix bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no
fix top grains wall/clump file khalili2024.demsph grain zplane NULL 0.048 friction no
compute tx grains triaxial membrane mb walls bot top
compute ke all ke
variable p3 equal 5e4-f_und
fix mb memb membrane grid 28 45 1 axis 0 0 pressure v_p3 kspring 3000 walls bot top
timestep 1e-7
"""
OK = "fix und all servo/undrained triaxial tx sigma3 5e4 kskel 1e7"
ERRORS = {
    "no such compute": ("fix und all servo/undrained triaxial nope sigma3 5e4 kskel 1e7\nrun 0",
                        "compute nope does not exist"),
    "not a compute triaxial": ("fix und all servo/undrained triaxial ke sigma3 5e4 kskel 1e7\nrun 0",
                               "compute ke is not a compute triaxial"),
    "missing triaxial": ("fix und all servo/undrained sigma3 5e4 kskel 1e7", "missing keyword triaxial"),
    "missing sigma3": ("fix und all servo/undrained triaxial tx kskel 1e7", "missing keyword sigma3"),
    "missing kskel": ("fix und all servo/undrained triaxial tx sigma3 5e4", "missing keyword kskel"),
    "alpha 0": (OK + " alpha 0", "alpha 0: must be > 0"),
    "alpha < 0": (OK + " alpha -1", "alpha -1: must be > 0"),
    "kf 0": (OK + " kf 0", "kf 0: must be > 0"),
    "kskel < 0": ("fix und all servo/undrained triaxial tx sigma3 5e4 kskel -3", "kskel -3: must be > 0"),
    "beta < 0": (OK + " beta -2", "beta -2: must be >= 0"),
    "umax 0": (OK + " umax 0", "umax 0: must be > 0"),
    "keyword without value": (OK + " alpha", "fix servo/undrained alpha"),
    "unknown keyword": (OK + " gain 3", "Unknown fix servo/undrained keyword gain"),
    "field without a pore fluid": (OK + " field yes\nrun 0", "field yes needs pair_style sph/porous"),
    "sigma3 variable missing": ("fix und all servo/undrained triaxial tx sigma3 v_nope kskel 1e7\nrun 0",
                                "variable nope does not exist"),
    "bad fix_modify": (OK + "\nfix_modify und gain 3", "does not support fix_modify gain"),
}


@pytest.mark.parametrize("name", list(ERRORS))
def test_bad_input_gives_a_clear_error(name, tmp_path):
    from test_triaxial_tally import write_scene
    write_scene(tmp_path / "scene.data")
    text, expected = ERRORS[name]
    L = new_lammps()
    try:
        L.commands_string(ERR_SCENE.format(data=tmp_path / "scene.data"))
        with pytest.raises(Exception) as err:
            L.commands_string(text)
        assert expected in str(err.value), f"{name}: got {err.value}"
        assert "ERROR" in str(err.value)
    finally:
        L.close()


def test_valid_scene_runs_and_the_fix_modify_reference_retakes_the_volume(tmp_path):
    """The error scene with a valid fix runs (the membrane, no grains' load, moves under the
    cell pressure and the servo); fix_modify und reference retakes V0 at the next run start:
    eps_v (output 9) and the largest |eps_v| (12) are 0 again after run 0, and not before.
    umax DU bounds the change of u per step (a new fix: u from 0; measured after 50 steps:
    413 Pa with umax 10, 2692 Pa without)."""
    from test_triaxial_tally import write_scene
    write_scene(tmp_path / "scene.data")
    L = new_lammps()
    try:
        L.commands_string(ERR_SCENE.format(data=tmp_path / "scene.data"))
        L.commands_string(OK + "\nfix im memb nve/clump damp 0.5\nrun 50\n")
        ev1, evm1 = L.extract_fix("und", 0, 1, 8), L.extract_fix("und", 0, 1, 11)
        L.commands_string("run 0\n")
        assert L.extract_fix("und", 0, 1, 8) == ev1 and ev1 != 0.0 and evm1 > 0.0
        L.commands_string("fix_modify und reference\nrun 0\n")
        assert L.extract_fix("und", 0, 1, 8) == 0.0 and L.extract_fix("und", 0, 1, 11) == 0.0
        L.commands_string("run 50\n")
        assert L.extract_fix("und", 0, 1, 8) != 0.0
        # the rate limit: umax 10 Pa per step, 50 steps
        u0 = L.extract_fix("und", 0, 0)
        L.commands_string("unfix und\n" + OK + " umax 10\nrun 50\n")
        u1 = L.extract_fix("und", 0, 0)
        L.commands_string("unfix und\n" + OK + "\nrun 50\n")
        u2 = L.extract_fix("und", 0, 0)
        print(f"u after 50 steps: {u0:.1f} Pa; with umax 10: {u1:.1f}; without: {u2:.1f}")
        assert abs(u1) <= 500.0 + 1e-9 and abs(u2) > 600.0
    finally:
        L.close()


GRAINS_IN_FLUID = """
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
region box block 0 0.012 0 0.012 0 0.012
create_box 2 box
lattice sc 1.0e-3 origin 0.5 0.5 0.5
create_atoms 1 box
lattice sc 3.0e-3 origin 0.3 0.3 0.3
create_atoms 2 box
reset_atoms id sort yes
set type 1 diameter 1e-4
set type 1 mass 1e-6
set type 2 diameter 1.5e-3
set type 2 density 2650
# a non-uniform fluid: displaced particles (density and pressure vary from particle to particle)
variable dx atom 1e-4*sin(id*12.9898)
variable dy atom 1e-4*sin(id*78.233)
variable dz atom 1e-4*sin(id*37.719)
displace_atoms all move v_dx v_dy v_dz units box
group fluid type 1
group grains type 2
pair_style sph/porous h 1.5e-3 rho0 1000 c0 10 mu 1e-3 pback {pback} property none
pair_coeff * * fluid solid
neighbor 0.3e-3 bin
run 0
"""


def test_a_uniform_pore_pressure_exerts_no_net_force_on_a_grain():
    """Which pressure each force uses (doc/fix_servo_undrained.rst): the grains' pressure force
    is the corrected gradient of the EOS pressure, so adding a uniform pressure (here pback
    of pair sph/porous, 0 -> 50 kPa = the u of a consolidated specimen) changes no grain's
    SPH force beyond round-off, in a fluid whose EOS pressure varies (displaced particles: the
    forces are not zero).  Measured: largest change 2.9e-16 relative to the largest grain
    force (6.0e-3 N), while the fluid particles' forces change by 0.70 of their largest
    (the scene is sensitive to a uniform pressure where it should be)."""
    f = {}
    for pb in (0.0, 5.0e4):
        L = new_lammps()
        try:
            L.commands_string(GRAINS_IN_FLUID.format(pback=pb))
            tag = L.numpy.extract_atom("id").copy()
            typ = L.numpy.extract_atom("type").copy()
            ff = np.array(L.numpy.extract_atom("f")).copy()
            order = np.argsort(tag)
            f[pb] = ff[order][typ[order] == 2]
            f[pb, "fluid"] = ff[order][typ[order] == 1]
        finally:
            L.close()
    scale = np.abs(f[0.0]).max()
    d = np.abs(f[5.0e4] - f[0.0]).max()
    # the fluid's own momentum equation does see the uniform pressure (pback stabilises it):
    # the scene is sensitive to it
    sf = np.abs(f[0.0, "fluid"]).max()
    dfl = np.abs(f[5.0e4, "fluid"] - f[0.0, "fluid"]).max()
    print(f"grains: largest SPH force {scale:.3e} N, largest change with a uniform 50 kPa {d:.3e} N "
          f"({d / scale:.2e} relative); fluid particles: {dfl / sf:.2e} relative")
    assert scale > 0.0
    assert d < 1e-9 * scale
    assert dfl > 1e-3 * sf


@pytest.mark.parametrize("nprocs", [1, 2])
def test_pore_pressure_field_is_u_plus_the_eos_deviation(tmp_path, nprocs):
    """field yes: per fluid particle u + (p_i - <p>), <p> the mean of the EOS pressure over
    the fluid particles of the group weighted by m_i / rhobar_i; 0 for the other atoms.
    Scene: the membrane of tests/test_membrane_boundary.py filled with pore fluid (no grains'
    load; pair hybrid/overlay of granular/clump and sph/porous), a cell pressure step so that
    u is not 0; the dump's field is recomputed from the dumped p, rhobar and masses, on 1
    and 2 ranks (the mean is one global sum).  Measured: <p> 3851.66 Pa over 832 fluid
    particles, equal to the recomputed one to 1e-12, u 379 Pa."""
    from test_membrane_boundary import scene as mb_scene
    text, _ = mb_scene(tmp_path)
    text = text.replace("pair_style sph/porous h 0.0039 rho0 1000 c0 10 lambda 0.1 wall extrapolate pback 2000\n"
                        "pair_coeff * * solid none fluid boundary\n",
                        "pair_style hybrid/overlay granular/clump sph/porous h 0.0039 rho0 1000 c0 10 lambda 0.1 "
                        "wall extrapolate pback 2000\n"
                        "pair_coeff * * granular/clump file khalili2024.demsph grain membrane NULL NULL\n"
                        "pair_coeff * * sph/porous solid none fluid boundary\n"
                        "neigh_modify exclude type 2 2\n")
    text = text.replace("pressure 0 kspring", "pressure v_p3 kspring").replace("timestep 2e-5", "timestep 2e-6")
    body = (text.replace("fix mb memb membrane", "compute tx grains triaxial membrane mb walls bot top\n"
                         "fix und all servo/undrained triaxial tx sigma3 6e4 kskel 1e4 field yes\n"
                         "variable p3 equal 6e4-f_und\nfix mb memb membrane")
            + "fix im memb nve\nfix if fluid nve\nthermo_style custom step f_und[1] f_und[11]\n"
            "thermo_modify format float %.17g\nthermo 10\nrun 30\n"
            "write_dump all custom field.dump id type mass d_demsph_pf d_demsph_rhobar f_und "
            "modify sort id format float %.17g\n")
    log = run_lmp(body, tmp_path, nprocs)
    rows = rows_of(log)
    u, pm = rows[-1]["f_und[1]"], rows[-1]["f_und[11]"]
    d = read_dump(tmp_path / "field.dump")
    fl = d["type"] == 3
    vol = d["mass"][fl] / d["d_demsph_rhobar"][fl]
    pmean = np.sum(vol * d["d_demsph_pf"][fl]) / np.sum(vol)
    print(f"u {u:.3f} Pa, <p> {pm:.6f} (recomputed {pmean:.6f}), fluid particles {fl.sum()}")
    assert pm == pytest.approx(pmean, rel=1e-12)
    np.testing.assert_allclose(d["f_und"][fl], u + d["d_demsph_pf"][fl] - pmean, rtol=1e-12, atol=1e-9)
    assert np.all(d["f_und"][~fl] == 0.0)
    assert 1.0 < abs(u) < 6e4 and np.ptp(d["d_demsph_pf"][fl]) > 1.0    # u not at its clamp sigma3
