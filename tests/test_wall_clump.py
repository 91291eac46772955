"""fix wall/clump: rigid walls that touch each sphere of a clump with the grain contact law.

References come from closed forms: the resting overlap m g / kn (m g / (2 kn) per sphere for
a flat clump), the rest height R + a |e_z| of the lowest sphere (not the bounding radius of
fix wall/gran), elastic rebound and restitution exp(-pi z / sqrt(1 - z^2)), the tangential
spring kt u t capped at mu Fn with dissipation mu Fn x slip, the inward force kn delta of a
cylinder, a wall moving at its prescribed velocity, the stress servo converging to P; MPI
(1 vs 2 ranks) and restart continuation with friction history; bad input.
"""
import numpy as np
import pytest

from conftest import atoms, new_lammps, parse_thermo, read_dump, run_lmp

D = 4.5e-3
R = D / 2
OV = 0.8
A = 0.5 * (1 - OV) * D          # half centre distance of the 80 % clump, 0.45 mm
RHO = 2650.0
KN = 5e6
G = 9.81

SCENE = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary {boundary}
fix cl all property/atom d2_clump 4 ghost yes
region box block -0.01 0.01 -0.01 0.01 0 0.02
create_box 1 box
"""


def scene(L, boundary="p p f"):
    L.commands_string(SCENE.format(boundary=boundary))


def clump_mass():
    from conftest import union_volume
    return RHO * union_volume(R, A)


def thermo_of(L, names):
    """Values of the last thermo output (get_thermo knows only the built-in keywords)."""
    t = L.last_thermo()
    return [t[n] for n in names]


# ----------------------------------------------------------------- (1) resting on a floor
@pytest.mark.parametrize("axis,nspheres", [((1, 0, 0), 2), ((0, 0, 1), 1)])
def test_clump_rests_on_its_spheres_with_overlap_mg_over_kn(axis, nspheres):
    """A clump under gravity with local damping settles on a zplane floor: each touching
    sphere overlaps by m g / (nspheres kn); the centre rests at R + a |e_z| - overlap."""
    L = new_lammps()
    try:
        scene(L)
        ez = axis[2]
        L.command(f"create_atoms 1 single 0 0 {R + A * abs(ez)}")
        L.command(f"set_clump all diameter {D} overlap {OV} axis {axis[0]} {axis[1]} {axis[2]} "
                  f"density {RHO}")
        L.command(f"fix w all wall/clump kn {KN} kt {KN} mu 0.5 zplane 0 NULL")
        L.command(f"fix g all gravity {G} vector 0 0 -1")
        L.command("fix nve all nve/clump damp 0.7")
        L.command("timestep 1.5e-6")
        L.command("variable z equal z[1]")
        L.command("thermo_style custom step v_z f_w[3] f_w[6] f_w[7]")
        L.command("run 6000")
        m = clump_mass()
        z, fz, nc, fn = thermo_of(L, ["v_z", "f_w[3]", "f_w[6]", "f_w[7]"])
        assert nc == nspheres
        overlap = m * G / (nspheres * KN)
        assert fn == pytest.approx(m * G, rel=1e-6)
        assert fz == pytest.approx(-m * G, rel=1e-6)    # the floor is pushed down
        z_exact = R + A * abs(ez) - overlap
        assert (R + A * abs(ez)) - z == pytest.approx(overlap, rel=1e-4)
        assert z == pytest.approx(z_exact, abs=1e-13)
    finally:
        L.close()


def test_wall_gran_sees_the_bounding_sphere_wall_clump_the_spheres():
    """The trap the fix removes: fix wall/gran rests a flat 80 % clump on its bounding sphere
    (centre at R + a = 2.7 mm), fix wall/clump on its two spheres (2.25 mm): 0.45 mm lower."""
    heights = {}
    for wall in ("clump", "gran"):
        L = new_lammps()
        try:
            scene(L)
            L.command(f"create_atoms 1 single 0 0 {R + A}")    # bounding sphere touches
            L.command(f"set_clump all diameter {D} overlap {OV} axis 1 0 0 density {RHO}")
            if wall == "clump":
                L.command(f"fix w all wall/clump kn {KN} kt {KN} mu 0.5 zplane 0 NULL")
            else:
                L.command(f"fix w all wall/gran granular hooke {KN} 0 tangential linear_history "
                          f"{KN} 0 0.5 zplane 0 NULL")
            L.command(f"fix g all gravity {G} vector 0 0 -1")
            L.command("fix nve all nve/clump damp 0.7")
            L.command("timestep 1.5e-6")
            L.command("variable z equal z[1]")
            L.command("thermo_style custom step v_z")
            L.command("run 16000")    # falls 0.45 mm at 0.3 g (local damping), settles
            heights[wall] = thermo_of(L, ["v_z"])[0]
        finally:
            L.close()
    m = clump_mass()
    assert heights["clump"] == pytest.approx(R - m * G / (2 * KN), abs=1e-12)
    assert heights["gran"] == pytest.approx(R + A - m * G / KN, abs=1e-10)
    assert heights["gran"] - heights["clump"] == pytest.approx(A, rel=1e-5)   # 0.45 mm


# ----------------------------------------------------------------- (2) normal impact
def _impact(zeta, v0=0.1):
    """A clump with a vertical axis (one sphere touches, the normal through the centre) hits
    a zplane floor at v0 without gravity; returns the rebound velocity."""
    m = clump_mass()
    tc = np.pi / np.sqrt(1 - zeta**2) * np.sqrt(m / KN)
    dt = tc / 200
    L = new_lammps()
    try:
        scene(L)
        gap = 2e-6
        L.command(f"create_atoms 1 single 0 0 {R + A + gap}")
        L.command(f"set_clump all diameter {D} overlap {OV} axis 0 0 1 density {RHO}")
        L.command(f"fix w all wall/clump kn {KN} kt {KN} mu 0.5 dampn {zeta} zplane 0 NULL")
        L.command("fix nve all nve/clump")
        L.command(f"velocity all set 0 0 {-v0}")
        L.command(f"timestep {dt}")
        L.command("variable vz equal vz[1]")
        L.command("thermo_style custom step v_vz f_w[6]")
        nsteps = int((gap / v0 + 3 * tc) / dt)
        L.command(f"run {nsteps}")
        assert thermo_of(L, ["f_w[6]"])[0] == 0      # contact over
        return thermo_of(L, ["v_vz"])[0] / v0
    finally:
        L.close()


def test_elastic_impact_rebounds_at_impact_speed():
    assert _impact(0.0) == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("zeta", [0.1, 0.3])
def test_restitution_with_dampn(zeta):
    """e = exp(-pi z / sqrt(1 - z^2)) within the first-order time-step error at t_c/200
    (doc/pair_granular_clump.rst: 0.3-1 % there)."""
    e = np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))
    assert _impact(zeta) == pytest.approx(e, rel=1e-2)


# ----------------------------------------------------------------- (3) friction
def _slide(mu, friction="yes", nsteps=None):
    """A flat clump (axis x, both spheres overlapping the floor by delta) is dragged along x
    at speed u by fix move.  Returns per-step tangential force on the body, the normal force,
    the work of the drive (trapezoid rule) and u dt."""
    delta = 2e-6
    kt = 4e6
    u = 0.05
    dt = 1e-7
    L = new_lammps()
    try:
        scene(L)
        L.command(f"create_atoms 1 single 0 0 {R - delta}")
        L.command(f"set_clump all diameter {D} overlap {OV} axis 1 0 0 density {RHO}")
        L.command(f"fix w all wall/clump kn {KN} kt {kt} mu {mu} zplane 0 NULL friction {friction} "
                  "dtcheck no")
        L.command(f"fix drive all move linear {u} 0 0")
        L.command(f"timestep {dt}")
        L.command("thermo_style custom step f_w[1] f_w[6] f_w[7]")
        fn = 2 * KN * delta
        s_cap = mu * KN * delta / kt if kt > 0 else 0
        n_stick = max(s_cap / (u * dt), 1)
        nsteps = nsteps or int(3 * n_stick)
        L.command("run 0")
        ft, work, prev = [], 0.0, 0.0
        for _ in range(nsteps):
            L.command("run 1 pre no post no")
            fx = atoms(L, "f")[0, 0]
            assert thermo_of(L, ["f_w[1]"])[0] == pytest.approx(-fx, rel=1e-12, abs=1e-20)
            ft.append(-fx)
            work += 0.5 * (prev - fx) * u * dt
            prev = -fx
        assert thermo_of(L, ["f_w[6]"])[0] == 2
        assert thermo_of(L, ["f_w[7]"])[0] == pytest.approx(fn, rel=1e-9)
        return np.array(ft), fn, work, u * dt, kt, s_cap
    finally:
        L.close()


def test_friction_grows_with_kt_caps_at_mu_fn_and_dissipates_mu_fn_slip():
    mu = 0.3
    ft, fn, work, du, kt, s_cap = _slide(mu)
    n_stick = s_cap / du
    k = int(0.8 * n_stick)
    # stick: two springs kt u t
    np.testing.assert_allclose(ft[:k], 2 * kt * du * np.arange(1, k + 1), rtol=1e-9)
    # slip: capped at mu Fn
    np.testing.assert_allclose(ft[int(1.2 * n_stick):], mu * fn, rtol=1e-12)
    # dissipation: work of the drive - energy kept in the two springs = mu Fn x slip
    spring = 2 * 0.5 * kt * s_cap**2
    slip = len(ft) * du - s_cap
    assert work - spring == pytest.approx(mu * fn * slip, rel=2e-3)


def test_frictionless_setting_gives_no_tangential_force():
    ft, fn, *_ = _slide(0.3, friction="no", nsteps=50)
    assert np.all(ft == 0.0)


# ----------------------------------------------------------------- (4) cylinder
def test_zcylinder_pushes_toward_the_axis_with_kn_delta():
    """A sphere and a clump (radial axis: only its outer sphere touches) pressed outward
    against a zcylinder of radius Rc centred at (xc, yc) feel kn delta toward the axis."""
    L = new_lammps()
    try:
        scene(L, "f f f")
        xc, yc, Rc = 0.001, -0.002, 0.006
        delta = 3e-6
        # sphere at angle 30 degrees from x, distance Rc - R + delta from the axis
        th = np.radians(30)
        rr = Rc - R + delta
        L.command(f"create_atoms 1 single {xc + rr * np.cos(th)} {yc + rr * np.sin(th)} 0.01")
        # clump with axis y below the axis point: its sphere at -a e is the outer one
        rr2 = Rc - R - A + delta
        L.command(f"create_atoms 1 single {xc} {yc - rr2} 0.01")
        L.command("group s id 1")
        L.command("group c id 2")
        L.command(f"set_clump s diameter {D} single density {RHO}")
        L.command(f"set_clump c diameter {D} overlap {OV} axis 0 1 0 density {RHO}")
        L.command(f"fix w all wall/clump kn {KN} kt {KN} mu 0.5 zcylinder {Rc} centre {xc} {yc} "
                  "height 0.01")
        L.command("fix nve all nve/clump")
        L.command("thermo_style custom step f_w[4] f_w[6] f_w[7] f_w[8]")
        L.command("run 0")
        f = atoms(L, "f")
        t = atoms(L, "torque")
        np.testing.assert_allclose(f[0], -KN * delta * np.array([np.cos(th), np.sin(th), 0]),
                                   rtol=1e-6, atol=1e-12)
        np.testing.assert_allclose(f[1], [0, KN * delta, 0], rtol=1e-6, atol=1e-12)
        np.testing.assert_allclose(t, 0.0, atol=1e-14)    # normal through the centre
        pos, nc, fnw, sig = thermo_of(L, ["f_w[4]", "f_w[6]", "f_w[7]", "f_w[8]"])
        assert (pos, nc) == (Rc, 2)
        assert fnw == pytest.approx(2 * KN * delta, rel=1e-6)
        assert sig == pytest.approx(fnw / (2 * np.pi * Rc * 0.01), rel=1e-12)
    finally:
        L.close()


# ----------------------------------------------------------------- (5) motion
def test_velocity_motion_moves_planes_and_cylinder_outward_at_v():
    L = new_lammps()
    try:
        scene(L)
        L.command("create_atoms 1 single 0 0 0.01")
        L.command(f"set_clump all diameter {D} single density {RHO}")
        L.command(f"fix p all wall/clump kn {KN} kt 0 mu 0 zplane 0.001 0.019 motion velocity -0.02")
        L.command(f"fix c all wall/clump kn {KN} kt 0 mu 0 zcylinder 0.008 motion velocity 0.01")
        L.command("fix nve all nve/clump")
        L.command("timestep 1e-6")
        L.command("thermo_style custom step f_p[4] f_p[5] f_p[12] f_p[13] f_c[4] f_c[5]")
        L.command("run 1000")
        lo, vlo, hi, vhi, rc, vc = thermo_of(L, ["f_p[4]", "f_p[5]", "f_p[12]", "f_p[13]",
                                               "f_c[4]", "f_c[5]"])
        t = 1000 * 1e-6
        # V < 0: into the grains: the lo wall rises, the hi wall sinks
        assert lo == pytest.approx(0.001 + 0.02 * t, rel=1e-12) and vlo == pytest.approx(0.02)
        assert hi == pytest.approx(0.019 - 0.02 * t, rel=1e-12) and vhi == pytest.approx(-0.02)
        assert rc == pytest.approx(0.008 + 0.01 * t, rel=1e-12) and vc == pytest.approx(0.01)
    finally:
        L.close()


def test_fix_modify_motion_switches_from_the_current_position():
    """fix_modify ID motion: fixed for 200 steps, velocity -0.02 for 500, fixed again: the hi
    wall ends at 0.019 - 0.02 x 500 dt; a servo without an area is refused."""
    L = new_lammps()
    try:
        scene(L)
        L.command("create_atoms 1 single 0 0 0.01")
        L.command(f"set_clump all diameter {D} single density {RHO}")
        L.command(f"fix p all wall/clump kn {KN} kt 0 mu 0 zplane 0.001 0.019")
        L.command("fix nve all nve/clump")
        L.command("timestep 1e-6")
        L.command("thermo_style custom step f_p[12] f_p[13]")
        L.command("run 200")
        L.command("fix_modify p motion velocity -0.02")
        L.command("run 500")
        hi, vhi = thermo_of(L, ["f_p[12]", "f_p[13]"])
        assert hi == pytest.approx(0.019 - 0.02 * 500e-6, rel=1e-12) and vhi == pytest.approx(-0.02)
        L.command("fix_modify p motion fixed")
        L.command("run 100")
        hi2, vhi2 = thermo_of(L, ["f_p[12]", "f_p[13]"])
        assert hi2 == pytest.approx(hi, rel=1e-15) and vhi2 == 0.0
        with pytest.raises(Exception, match="motion servo needs the area"):
            L.command("fix_modify p motion servo 1e3 0.5 0.01")
    finally:
        L.close()


def test_moving_wall_pushes_with_relative_velocity():
    """A frictionless wall approaching a resting sphere at speed V is the elastic impact in
    the wall's frame: the sphere leaves at 2 V."""
    L = new_lammps()
    try:
        scene(L)
        L.command(f"create_atoms 1 single 0 0 {R + 1e-6}")
        L.command(f"set_clump all diameter {D} single density {RHO}")
        L.command(f"fix w all wall/clump kn {KN} kt 0 mu 0 zplane 0 NULL motion velocity -0.05")
        L.command("fix nve all nve/clump")
        L.command("timestep 1e-7")
        L.command("variable vz equal vz[1]")
        L.command("thermo_style custom step v_vz f_w[6]")
        L.command("run 2000")
        assert thermo_of(L, ["f_w[6]"])[0] == 0
        assert thermo_of(L, ["v_vz"])[0] == pytest.approx(0.1, rel=1e-5)
    finally:
        L.close()


def test_servo_converges_to_the_target_stress():
    """A 4 x 4 x 3 lattice of touching spheres (periodic in x, y) between a fixed floor and a
    servo top wall: the mean normal stress on the top (and, in equilibrium without gravity,
    on the floor) converges to P.  Tolerance 0.5 %."""
    P = 1.0e4
    Lx = 4 * D
    L = new_lammps()
    try:
        L.commands_string(f"""
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary p p f
fix cl all property/atom d2_clump 4 ghost yes
region box block 0 {Lx} 0 {Lx} 0 0.03 units box
create_box 1 box
lattice sc {D} origin 0.5 0.5 0.5
region b block 0 {Lx} 0 {Lx} 0 {3 * D} units box
create_atoms 1 region b
set_clump all diameter {D} single density {RHO}
pair_style granular/clump
pair_coeff * * kn {KN} kt {KN} mu 0.5
fix bot all wall/clump kn {KN} kt {KN} mu 0.5 zplane 0 NULL
fix top all wall/clump kn {KN} kt {KN} mu 0.5 zplane NULL {3 * D + 1e-5} motion servo {P} 0.5 0.05 area {Lx * Lx}
fix nve all nve/clump damp 0.7
timestep 1.2e-6
thermo_style custom step f_top[12] f_top[14] f_top[15] f_top[16] f_bot[7] f_bot[8]
thermo 500
run 7500
""")
        ztop, nc, fn, sig, sig_bot = thermo_of(L, ["f_top[12]", "f_top[14]", "f_top[15]",
                                                  "f_top[16]", "f_bot[8]"])
        assert nc == 16
        assert sig == pytest.approx(P, rel=5e-3)
        assert fn / (Lx * Lx) == pytest.approx(P, rel=5e-3)
        # the bottom wall (area not given: stress 0) carries the same force
        assert sig_bot == 0.0
        assert thermo_of(L, ["f_bot[7]"])[0] == pytest.approx(P * Lx * Lx, rel=5e-3)
        # the top wall sits where 3 columns of 3 contacts... the overlap: column force / kn
        fcol = P * Lx * Lx / 16
        assert ztop == pytest.approx(3 * D - 4 * fcol / KN, rel=1e-6)
    finally:
        L.close()


def test_virial_of_the_wall_forces():
    """Two walls squeezing one sphere: the wall virial sum r (x) F enters compute pressure
    (r from the wall's foot point to the centre); fix_modify virial no removes it."""
    L = new_lammps()
    try:
        scene(L, "f f f")
        delta = 1e-6
        L.command("create_atoms 1 single 0 0 0.01")
        L.command(f"set_clump all diameter {D} single density {RHO}")
        L.command(f"fix w all wall/clump kn {KN} kt 0 mu 0 zplane {0.01 - R + delta} {0.01 + R - delta}")
        L.command("fix nve all nve/clump")
        L.command("compute pv all pressure NULL virial")
        L.command("thermo_style custom step c_pv[3]")
        L.command("run 0")
        vol = 0.02**3
        # each wall: r = R - delta along n, F = kn delta along n
        expected = 2 * (R - delta) * KN * delta / vol
        assert thermo_of(L, ["c_pv[3]"])[0] == pytest.approx(expected, rel=1e-9)
        L.command("fix_modify w virial no")
        L.command("run 0")
        assert thermo_of(L, ["c_pv[3]"])[0] == 0.0
    finally:
        L.close()


# ----------------------------------------------------------------- (6) MPI and restart
BED = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary f f f
newton on
fix cl all property/atom d2_clump 4 ghost yes
region box block -0.001 0.023 -0.001 0.023 -0.001 0.03 units box
create_box 1 box
lattice sc 5.6e-3 origin 0.5 0.5 0.5
region ins block 0 0.022 0 0.022 0 0.0168 units box
create_atoms 1 region ins
set_clump all diameter 4.5e-3 overlap 0.8 axis random 77 density 2650
variable ux atom 0.5*(x-0.0112)/0.0084+0.1*sin(id*12.9898)
variable uy atom 0.5*(y-0.0112)/0.0084+0.1*sin(id*78.233)
variable uz atom 0.1*sin(id*37.719)-0.5
variable wx atom 300*sin(id*3.1)
variable wy atom 300*sin(id*5.7)
variable wz atom 300*sin(id*9.3)
velocity all set v_ux v_uy v_uz
set group all omega v_wx v_wy v_wz
"""

DYN = """
pair_style granular/clump
pair_coeff * * kn 5e6 kt 5e6 mu 0.5
fix walls all wall/clump kn 5e6 kt 4e6 mu 0.4 zplane 0 NULL
fix sides all wall/clump file khalili2024.demsph grain xplane 0 0.0224
fix sidey all wall/clump kn 5e6 kt 4e6 mu 0.4 yplane 0 0.0224
fix g all gravity 2000 vector 0.3 -0.3 -1
fix nve all nve/clump damp 0.7
timestep 1.5e-6
thermo_style custom step f_walls[6] f_sides[6] f_sides[14] f_sidey[6] f_sidey[14]
thermo 50
"""

DUMPC = ("write_dump all custom {name} id x y z vx vy vz omegax omegay omegaz fx fy fz "
         "modify sort id format float %22.17g\n")


def _compare(a, b, xtol, vtol):
    for k in ("x", "y", "z"):
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=xtol)
    for ks in (("vx", "vy", "vz"), ("omegax", "omegay", "omegaz")):
        scale = max(np.abs(a[ks[0]]).max(), 1e-30)
        for k in ks:
            np.testing.assert_allclose(a[k], b[k], rtol=0, atol=vtol * scale)


RESTART = """
read_restart {restart}
fix cl all property/atom d2_clump 4 ghost yes
""" + DYN.replace("pair_style granular/clump\npair_coeff * * kn 5e6 kt 5e6 mu 0.5\n", "")


@pytest.fixture(scope="module")
def bed(tmp_path_factory):
    """The clumps are thrown at the floor and the side walls and spun (1 rank, 3000 steps):
    the restart file pre.restart holds a bed pressed against the walls with sliding wall
    contacts, the start of the MPI and restart comparisons."""
    wd = tmp_path_factory.mktemp("wcbed")
    log = run_lmp(BED + DYN + "run 3000\nwrite_restart pre.restart\n", wd, 1)
    return wd, log


def test_bed_has_wall_contacts(bed):
    _, log = bed
    last = parse_thermo(log)[-1]
    # the body force (0.3, -0.3, -1) x 2000 m/s^2 presses the bed onto the floor, the hi x
    # wall and the lo y wall
    assert last["f_walls[6]"] >= 10
    assert min(last["f_sides[14]"], last["f_sidey[6]"]) >= 4


def _cont(wd, nprocs, before, after=0, name="final.dump", tag="", extra="", after_plain=0):
    """From pre.restart: run before steps [write_restart mid.restart, run after]."""
    text = "newton on\n" + RESTART.format(restart="pre.restart") + extra + f"run {before}\n"
    if after_plain:
        text += f"run {after_plain}\n"
    if after:
        text += f"write_restart mid{tag}.restart\nrun {after}\n"
    run_lmp(text + DUMPC.format(name=name), wd, nprocs)
    return read_dump(wd / name)


def test_one_and_two_ranks_agree(bed):
    """From the same restart file, 100 + 50 steps on 1 rank and on 2 ranks, the 2-rank run
    moving its processor boundary between the runs (balance: 12 atoms migrate with their
    wall springs).  Measured (max over atoms, relative to the largest value): unsplit runs
    are bitwise identical for 100 steps; after the split, which reorders the ghost atoms,
    round-off appears at once (velocities 4e-13, spins 4e-13 one step later) and grows by
    about x10 per 25 steps in this stiff, pressed bed (velocities 1.2e-11, spins 4e-11 at 50
    steps; 2e-9 and 1.4e-8 at 100).  Lost or misplaced wall springs would change the
    tangential forces by their whole size."""
    wd, _ = bed
    # both split at step 100: with local damping (nve/clump damp) "run 100; run 100" is not
    # "run 200" (the first step of a run integrates the undamped setup force)
    one = _cont(wd, 1, 100, name="np1.dump", after_plain=50)
    text = ("newton on\nprocessors * 1 1\n" + RESTART.format(restart="pre.restart") +
            "run 100\nbalance 1.0 x 0.3\nrun 50\n")
    log = run_lmp(text + DUMPC.format(name="np2.dump"), wd, 2)
    nloc = [l.split() for l in log.splitlines() if l.startswith("Nlocal:")]
    assert nloc[0][3] != nloc[1][3], "the balance step moved no atom"
    _compare(one, read_dump(wd / "np2.dump"), 1e-10 * D, 1e-8)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_restart_continues_with_wall_friction_history(bed, nprocs):
    """run 150 + write_restart + run 150 equals read_restart + run 150 (the wall springs and
    the wall positions come back); control: the walls re-created without history (a new fix
    ID) continue differently."""
    wd, _ = bed
    full = _cont(wd, nprocs, 150, 150, name=f"full{nprocs}.dump", tag=str(nprocs))
    text = "newton on\n" + RESTART.format(restart=f"mid{nprocs}.restart") + "run 150\n"
    run_lmp(text + DUMPC.format(name=f"cont{nprocs}.dump"), wd, nprocs)
    cont = read_dump(wd / f"cont{nprocs}.dump")
    _compare(full, cont, 1e-10 * D, 1e-8)
    lost = text.replace("fix walls all", "fix walls2 all").replace("f_walls[6]", "f_walls2[6]")
    run_lmp(lost + DUMPC.format(name=f"lost{nprocs}.dump"), wd, nprocs)
    lostd = read_dump(wd / f"lost{nprocs}.dump")
    dv = np.abs(lostd["vx"] - full["vx"]).max() / np.abs(full["vx"]).max()
    assert dv > 1e-6, "losing the wall history should change the continuation"


def test_servo_restart_continues(bed):
    """The servo wall's position and velocity are in the restart file: "run 150; run 150"
    and write_restart + read_restart + run 150 end with the same wall and bed."""
    wd, _ = bed
    servo = ("fix top all wall/clump kn 5e6 kt 0 mu 0 zplane NULL 0.0168 motion servo 2e3 0.5 "
             "0.5 area 5.0176e-4\n"
             "thermo_style custom step f_top[12] f_top[13] f_top[14]\n")
    ztop = 'print "ZTOP $(f_top[12]:%.17g) $(f_top[13]:%.17g) $(f_top[14])"\n'

    def zline():
        return [l for l in (wd / "log.test").read_text().splitlines()
                if l.startswith("ZTOP")][-1].split()

    text = ("newton on\n" + RESTART.format(restart="pre.restart") + servo +
            "run 150\nwrite_restart mids.restart\nrun 150\n")
    run_lmp(text + DUMPC.format(name="sfull.dump") + ztop, wd, 1)
    z1 = zline()
    text = "newton on\n" + RESTART.format(restart="mids.restart") + servo + "run 150\n"
    run_lmp(text + DUMPC.format(name="scont.dump") + ztop, wd, 1)
    z2 = zline()
    _compare(read_dump(wd / "sfull.dump"), read_dump(wd / "scont.dump"), 1e-10 * D, 1e-8)
    assert z1 == z2
    assert float(z1[1]) < 0.0168     # it moved down


# ----------------------------------------------------------------- (7) bad input
BAD = [
    ("kn 5e6 kt 5e6 mu 0.5 zwall 0 NULL", "Unknown fix wall/clump wallstyle zwall"),
    ("kn 5e6 kt 5e6 zplane 0 NULL", "missing mu"),
    ("kt 5e6 mu 0.5 zplane 0 NULL", "missing kn"),
    ("kn -1 kt 5e6 mu 0.5 zplane 0 NULL", "value -1 for kn"),
    ("zplane 0 NULL", "expected the contact coefficients"),
    ("kn 5e6 kt 5e6 mu 0.5 zplane NULL NULL", "NULL NULL"),
    ("kn 5e6 kt 5e6 mu 0.5 zplane 0.01 0.005", "HI must be above LO"),
    ("kn 5e6 kt 5e6 mu 0.5 zcylinder -0.01", "zcylinder radius -0.01"),
    ("kn 5e6 kt 5e6 mu 0.5 zplane 0 NULL motion wobble", "motion wobble"),
    ("kn 5e6 kt 5e6 mu 0.5 zplane 0 NULL motion servo 1e4 0.5 0.1", "needs the area"),
    ("kn 5e6 kt 5e6 mu 0.5 zplane 0 NULL motion servo 1e4 1.5 0.1 area 1", "ALPHA 1.5"),
    ("kn 5e6 kt 5e6 mu 0.5 zplane 0 NULL centre 0 0", "zcylinder only"),
    ("kn 5e6 kt 5e6 mu 0.5 zplane 0 NULL dtcheck maybe", "dtcheck value maybe"),
    ("kn 5e6 kt 5e6 mu 0.5 zplane 0 NULL dtsafety 1.5", "dtsafety value 1.5"),
    ("kn 5e6 kt 5e6 mu 0.5 zplane 0 NULL dtsafety 0", "dtsafety value 0"),
    ("kn 5e6 kt 5e6 mu 0.5 zplane 0 NULL bogus 1", "Unknown fix wall/clump keyword bogus"),
    ("file khalili2024.demsph sand zplane 0 NULL", "Material sand not found"),
]


@pytest.mark.parametrize("args,msg", BAD, ids=[b[1] for b in BAD])
def test_bad_input_names_the_argument(args, msg):
    L = new_lammps()
    try:
        scene(L)
        with pytest.raises(Exception, match=msg):
            L.command(f"fix w all wall/clump {args}")
    finally:
        L.close()


def test_missing_clump_array_and_time_step_guard():
    """Without d2_clump (and no property none) the fix stops at init; a too large time step
    stops the run with the fix's limit (kn x 100)."""
    L = new_lammps()
    try:
        L.commands_string("""
units si
atom_style sphere
boundary p p f
region box block -0.01 0.01 -0.01 0.01 0 0.02
create_box 1 box
create_atoms 1 single 0 0 0.005
set type 1 diameter 4.5e-3
set type 1 density 2650
fix w all wall/clump kn 5e6 kt 5e6 mu 0.5 zplane 0 NULL
fix nve all nve/integrate
""".replace("fix nve all nve/integrate", "fix nve all nve/sphere"))
        with pytest.raises(Exception, match="no clump geometry array d2_clump"):
            L.command("run 0")
        L.command("fix w all wall/clump kn 5e8 kt 5e8 mu 0.5 zplane 0 NULL property none")
        L.command("timestep 1.5e-6")
        with pytest.raises(Exception, match="wall/clump"):
            L.command("run 0")
        L.command("fix w all wall/clump kn 5e8 kt 5e8 mu 0.5 zplane 0 NULL property none dtcheck warn")
        L.command("run 0")
    finally:
        L.close()


def test_dtsafety_scales_the_wall_limit():
    """The wall's limit is dtsafety x 2/sqrt(k w) (doc/fix_wall_clump.rst): for one sphere
    (w = 1/m + r^2/I = 3.5/m for a solid sphere, k = kn) the guard's binding limit
    f_DEMSPH_DTGUARD is 0.5 x 2 sqrt(m / 3.5 kn) by default and 0.8 x the same with
    dtsafety 0.8; a time step between the two runs only with dtsafety 0.8."""
    import math
    L = new_lammps()
    try:
        L.commands_string("""
units si
atom_style sphere
boundary p p f
region box block -0.01 0.01 -0.01 0.01 0 0.02
create_box 1 box
create_atoms 1 single 0 0 0.005
set type 1 diameter 4.5e-3
set type 1 density 2650
fix nve all nve/sphere
fix w all wall/clump kn 5e8 kt 5e8 mu 0.5 zplane 0 NULL property none
thermo_style custom step f_DEMSPH_DTGUARD
thermo_modify format float %.17g
""")
        m = 2650 * math.pi / 6 * 4.5e-3 ** 3
        crit = 2 * math.sqrt(m / (3.5 * 5e8))
        L.command("timestep 1e-9")
        L.command("run 0")
        assert thermo_of(L, ["f_DEMSPH_DTGUARD"])[0] == pytest.approx(0.5 * crit, rel=1e-12)
        L.command(f"timestep {0.65 * crit}")
        with pytest.raises(Exception, match="wall/clump"):
            L.command("run 0")
        L.command("fix w all wall/clump kn 5e8 kt 5e8 mu 0.5 zplane 0 NULL property none dtsafety 0.8")
        L.command("run 0")
        assert thermo_of(L, ["f_DEMSPH_DTGUARD"])[0] == pytest.approx(0.8 * crit, rel=1e-12)
    finally:
        L.close()
