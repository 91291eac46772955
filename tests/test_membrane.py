"""The triaxial specimen boundary, fix membrane + two zplane walls of fix wall/clump (the
platens) + compute triaxial (the measurements): geometry, membrane forces, platen contact,
bad input (doc/model.rst, section 5: boundaries).  Ported from the tests of the retired fix
membrane/wall, which these styles replace: the same closed forms and tolerances.

The triaxial tests of the quick specimen (consolidation, drained shearing, MPI, restart)
are in test_triaxial.py."""
import numpy as np
import pytest

from conftest import parse_thermo, read_dump, run_lmp

R_IN, DM, H, NCOL, NROW = 12.5e-3, 0.87e-3, 48e-3, 45, 28
RC = R_IN + 0.5 * DM


def write_scene(path, grains=(), nodes=None):
    """Data file: membrane grid (type 2, IDs 1..NROW*NCOL, row-major, counterclockwise; the
    regular grid unless nodes are given) and grains (type 1) given as (x, y, z, D, a, ex, ey,
    ez)."""
    from demsph.specimen import membrane_grid
    if nodes is None:
        nodes = membrane_grid(R_IN, DM, H, NCOL, NROW)
    n = len(nodes) + len(grains)
    with open(path, "w") as fp:
        fp.write(f"membrane test scene\n\n{n} atoms\n2 atom types\n\n")
        fp.write("-0.03 0.03 xlo xhi\n-0.03 0.03 ylo yhi\n-0.01 0.06 zlo zhi\n\nAtoms # sphere\n\n")
        for k, x in enumerate(nodes):
            fp.write(f"{k + 1} 2 {DM} 1100 {x[0]:.15g} {x[1]:.15g} {x[2]:.15g}\n")
        for g, (x, y, z, D, a, *_) in enumerate(grains):
            fp.write(f"{len(nodes) + g + 1} 1 {D + 2 * a} 2650 {x:.17g} {y:.17g} {z:.17g}\n")
        fp.write("\nClumps\n\n")
        for k in range(len(nodes)):
            fp.write(f"{k + 1} 0 0 1 0\n")
        for g, (x, y, z, D, a, ex, ey, ez) in enumerate(grains):
            fp.write(f"{len(nodes) + g + 1} {ex} {ey} {ez} {a}\n")


BASE = r"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes cutoff 6e-3
fix cl all property/atom d2_clump 4 ghost yes
read_data scene.data fix cl NULL Clumps
group memb type 2
group grains type 1
set type 2 density 5e5
pair_style granular/clump
pair_coeff * * file khalili2024.demsph grain membrane
neigh_modify exclude type 2 2
"""
# the platens: frictionless walls of the grain material (kn 5e6 N/m, no dashpot), bottom
# fixed at z = 0, top at z = 0.048; FIX ends with the membrane's command (options are appended)
WALLS = ("fix bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no\n"
         "fix top grains wall/clump file khalili2024.demsph grain zplane NULL 0.048 friction no\n")
MEMB = "fix mb memb membrane grid 28 45 1 axis 0 0 pressure 50e3 kspring 3000 walls bot top"
FIX = WALLS + MEMB
CTX = "compute tx grains triaxial membrane mb walls bot top\n"


def run_scene(tmp_path, body, grains=(), nprocs=1):
    write_scene(tmp_path / "scene.data", grains)
    return run_lmp(BASE + body, tmp_path, nprocs)


def thermo_last(log):
    return [r for r in parse_thermo(log) if "c_tx[1]" in r][-1]


# V, H, top and bottom platen forces, escapes, porosity
OUT = (CTX + "thermo_style custom step c_tx[1] c_tx[2] c_tx[14] c_tx[15] c_tx[10] c_tx[9]\n"
       "thermo_modify format float %.15g\n")


def polygon_cylinder(rc, n, h, rm):
    """Exact volume of the discrete membrane: prism of the n-gon of circumradius rc minus
    rm times its lateral area."""
    return 0.5 * n * rc * rc * np.sin(2 * np.pi / n) * h - rm * n * 2 * rc * np.sin(np.pi / n) * h


def test_volume_of_the_undeformed_membrane(tmp_path):
    """Volume of the specimen inside an undeformed membrane: the analytic cylinder
    pi R_in^2 H (R_in = centre radius - particle radius) within 0.5 % (the 45-gon and the
    inner-face offset make 0.34 %), and the discrete prism value to 1e-12."""
    log = run_scene(tmp_path, FIX + "\n" + OUT + "run 0\n")
    V = thermo_last(log)["c_tx[1]"]
    cyl = np.pi * R_IN**2 * H
    print("V / cylinder:", V / cyl)
    assert V == pytest.approx(cyl, rel=5e-3)
    assert V == pytest.approx(polygon_cylinder(RC, NCOL, H, 0.5 * DM), rel=1e-12)
    assert thermo_last(log)["c_tx[2]"] == pytest.approx(H, rel=1e-14)


def test_volume_of_a_barrel_shaped_membrane(tmp_path):
    """Radial displacement u_r = alpha r sin(pi z / H), alpha = 0.1 (a 10 % bulge): the
    volume equals pi int_0^H (r(z) - r_m)^2 dz, r(z) = RC (1 + alpha sin(pi z/H)), within
    0.5 % (measured 0.9953: the 45-gon factor 0.9968 and the inner-face offset), and the
    value for 45-gon cross-sections within 0.1 %."""
    alpha = 0.1
    body = (f"variable bx atom x*(1+{alpha}*sin(PI*z/{H}))\nvariable by atom y*(1+{alpha}*sin(PI*z/{H}))\n"
            "set group memb x v_bx y v_by\n" + FIX + "\n" + OUT + "run 0\n")
    log = run_scene(tmp_path, body)
    V = thermo_last(log)["c_tx[1]"]
    z = np.linspace(0, H, 20001)
    r = RC * (1 + alpha * np.sin(np.pi * z / H)) - 0.5 * DM
    exact = np.pi * np.trapezoid(r * r, z) if hasattr(np, "trapezoid") else np.pi * np.trapz(r * r, z)
    print("V / exact:", V / exact)
    assert V == pytest.approx(exact, rel=5e-3)
    # the same with the 45-gon cross-sections: (n/2) sin(2 pi/n) int r_c^2 dz minus r_m times
    # the lateral area (n 2 sin(pi/n) int r_c dz, the slope of the rows neglected)
    rc = RC * (1 + alpha * np.sin(np.pi * z / H))
    trap = np.trapezoid if hasattr(np, "trapezoid") else np.trapz
    poly = 0.5 * NCOL * np.sin(2 * np.pi / NCOL) * trap(rc * rc, z) - 0.5 * DM * NCOL * 2 * np.sin(np.pi / NCOL) * trap(rc, z)
    print("V / polygonal:", V / poly)
    assert V == pytest.approx(poly, rel=1e-3)
    assert V > 1.10 * np.pi * R_IN**2 * H     # really deformed


def test_pressure_force_on_the_undeformed_membrane(tmp_path):
    """Without grains, at rest: every interior node gets -P A n with A = RC sin(2 pi/n) dz
    (the tributary area from the central differences) times (RC - r_m) / RC (the pressure
    acts on the inner face of the membrane particles) along the outward radius, end rows
    half of it radially and nothing axially; springs at rest length add nothing except the
    axial pretension, which cancels on interior nodes of a straight membrane."""
    log = run_scene(tmp_path, FIX + "\nrun 0\nwrite_dump memb custom f.dump id x y z fx fy fz modify sort id format float %.17g\n")
    d = read_dump(tmp_path / "f.dump")
    r = np.hypot(d["x"], d["y"])
    fr = (d["fx"] * d["x"] + d["fy"] * d["y"]) / r
    row = (d["id"] - 1) // NCOL
    dz = H / (NROW - 1)
    A = RC * np.sin(2 * np.pi / NCOL) * dz * (RC - 0.5 * DM) / RC
    inner = (row > 0) & (row < NROW - 1)
    np.testing.assert_allclose(fr[inner], -50e3 * A, rtol=1e-9)
    np.testing.assert_allclose(d["fz"][inner], 0.0, atol=1e-9 * 50e3 * A)
    ends = ~inner
    np.testing.assert_allclose(fr[ends], -0.5 * 50e3 * A, rtol=1e-9)
    np.testing.assert_allclose(d["fz"][ends], 0.0, atol=0)


@pytest.mark.parametrize("axis,nsph", [("0 0 1", 1), ("1 0 0", 2)])
def test_platen_contact_normal_force(tmp_path, axis, nsph):
    """A clump (4.5 mm spheres, a = 0.45 mm) overlapping the bottom platen by 1e-5 m with
    its lowest sphere(s): force kn delta per sphere (kn = 5e6 N/m of the grain material,
    frictionless, no dashpot), reported as the bottom platen force (compute triaxial 15,
    and fix wall/clump's total normal force, output 7); vertical
    axis: one sphere touches, horizontal: two.  No torque for these symmetric cases."""
    a, R = 0.45e-3, 2.25e-3
    delta = 1e-5
    zc = R - delta + (a if axis == "0 0 1" else 0.0)
    ex, ey, ez = map(float, axis.split())
    grains = [(0.0, 0.0, zc, 4.5e-3, a, ex, ey, ez)]
    body = ("set_clump grains material khalili2024.demsph grain\n" + FIX + "\n" + OUT +
            "run 0\nwrite_dump grains custom g.dump id fz tqx tqy modify format float %.17g\n")
    log = run_scene(tmp_path, body.replace("thermo_style custom step", "thermo_style custom step f_bot[7]"), grains)
    t = thermo_last(log)
    assert t["c_tx[15]"] == pytest.approx(nsph * 5e6 * delta, rel=1e-9)
    assert t["f_bot[7]"] == t["c_tx[15]"]
    assert t["c_tx[14]"] == 0.0
    g = read_dump(tmp_path / "g.dump")
    assert g["fz"][0] == pytest.approx(nsph * 5e6 * delta, rel=1e-9)
    assert abs(g["tqx"][0]) < 1e-15 and abs(g["tqy"][0]) < 1e-15


def test_tilted_clump_on_the_platen_gets_the_torque(tmp_path):
    """Axis tilted by 30 degrees in the x-z plane, only the lower sphere touches: the force
    kn delta acts at the sphere centre, offset by -a (sin 30, 0, cos 30) from the clump
    centre, so the torque about y is -r_x F = a sin 30 kn delta."""
    a, R, delta = 0.45e-3, 2.25e-3, 1e-5
    s, c = np.sin(np.pi / 6), np.cos(np.pi / 6)
    zc = R - delta + a * c
    grains = [(0.0, 0.0, zc, 4.5e-3, a, s, 0.0, c)]
    body = ("set_clump grains material khalili2024.demsph grain\n" + FIX + "\n" +
            "run 0\nwrite_dump grains custom g.dump id fz tqx tqy tqz modify format float %.17g\n")
    run_scene(tmp_path, body, grains)
    g = read_dump(tmp_path / "g.dump")
    F = 5e6 * delta
    assert g["fz"][0] == pytest.approx(F, rel=1e-9)
    assert g["tqy"][0] == pytest.approx(a * s * F, rel=1e-9)
    assert abs(g["tqx"][0]) < 1e-15


def test_escape_is_detected(tmp_path):
    """A grain placed outside the membrane is counted (compute triaxial output 10); the one
    inside is not.  (fix membrane/wall also warned with the atom ID; compute triaxial only
    counts.)"""
    grains = [(0.02, 0.0, 0.024, 4.5e-3, 0.0, 0, 0, 1), (0.0, 0.0, 0.024, 4.5e-3, 0.0, 0, 0, 1)]
    log = run_scene(tmp_path, FIX + "\n" + OUT + "run 0\n", grains)
    assert thermo_last(log)["c_tx[10]"] == 1


def _push_through(tmp_path, extra, nsteps, nprocs=1):
    """One grain (D = 4.5 mm) inside the membrane at mid-height, pushed outward by 20 N
    (fix addforce) against a membrane without confining pressure (pressure 0: its grid
    springs alone hold the grain), nodes and grain damped (Cundall 0.7)."""
    x0 = R_IN - 2.25e-3 - 0.05e-3
    tmp_path.mkdir()
    body = FIX.replace("pressure 50e3", "pressure 0") + " " + extra + "\n" + CTX + f"""
fix push grains addforce 20 0 0
fix ig grains nve/clump damp 0.7
fix im memb nve/clump damp 0.7
variable gx equal x[{NCOL * NROW + 1}]
compute fxa all reduce sum fx
thermo_style custom step v_gx c_tx[10] c_fxa {'f_mb[1] f_mb[2]' if extra else ''}
thermo_modify format float %.15g lost ignore
thermo 200
timestep 1e-6
run {nsteps}
# undamped steps (Cundall damping changes the forces in the integrator): the total force
unfix ig
unfix im
fix ig grains nve/clump
fix im memb nve/clump
thermo 1
run 5
"""
    return [r for r in parse_thermo(run_scene(tmp_path, body, [(x0, 0.0, 0.0241, 4.5e-3, 0.0, 0, 0, 1)], nprocs))
            if "v_gx" in r]


@pytest.mark.parametrize("nprocs", [1, 2])
def test_backstop_holds_a_grain_pushed_through_the_membrane(tmp_path, nprocs):
    """Without the backstop the 20 N push opens a cell of the grid (nodes 0.87 mm at 1.8 mm)
    and the grain goes through: compute triaxial counts it as escaped from step 3800-4200
    on (measured, 1 and 2 ranks), and it leaves the box.  With backstop grains 5e6 the sphere is held where
    it reaches beyond the membrane's outer face (one sphere held, overlap 1.5-3.5 um, i.e.
    7-18 N of the 20, from step ~3800 on): no escape in 8000 steps while the membrane
    tents outward around it.  The backstop's reactions on the nodes (shared by the three
    nodes of the triangle, ghosts by reverse communication) balance its force on the grain:
    the total force on all atoms is the applied 20 N to 1e-9 (the springs are internal
    forces; measured on undamped steps, since Cundall damping changes the forces)."""
    free = _push_through(tmp_path / "free", "", 4400, nprocs)
    assert any(r["c_tx[10]"] == 1 for r in free)
    held = _push_through(tmp_path / "held", "backstop grains 5e6", 8000, nprocs)
    assert all(r["c_tx[10]"] == 0 for r in held)
    late = [r for r in held if r["Step"] >= 5000]
    print([(r["Step"], r["f_mb[1]"], r["f_mb[2]"], r["c_fxa"], r["v_gx"]) for r in late])
    assert all(r["f_mb[1]"] == 1 for r in late)
    assert all(1e-6 < r["f_mb[2]"] < 6e-6 for r in late)
    # the undamped steps after the run: the backstop's force and reactions cancel
    for r in held[-6:]:
        assert r["c_fxa"] == pytest.approx(20.0, rel=1e-9)
    assert held[-1]["v_gx"] < RC + 15e-3


def test_backstop_does_nothing_in_ordinary_contact(tmp_path):
    """A grain pressed against the membrane by 2 N (ordinary contact with its nodes) never
    reaches beyond the outer face: the backstop holds nothing and the run is the same as
    without it, to the last bit of the positions."""
    x0 = R_IN - 2.25e-3 - 0.05e-3
    dumps = {}
    for name, extra in (("off", ""), ("on", "backstop grains 5e6")):
        body = FIX.replace("pressure 50e3", "pressure 0") + " " + extra + "\n" + f"""
fix push grains addforce 2 0 0
fix ig grains nve/clump damp 0.7
fix im memb nve/clump damp 0.7
thermo_style custom step {'f_mb[1]' if extra else ''}
thermo 500
timestep 1e-6
dump d all custom 2000 all.dump id x y z
dump_modify d sort id format float %.17g
run 2000
"""
        wd = tmp_path / name
        wd.mkdir()
        log = run_scene(wd, body, [(x0, 0.0, 0.0241, 4.5e-3, 0.0, 0, 0, 1)])
        if extra:
            assert all(r["f_mb[1]"] == 0 for r in parse_thermo(log) if "f_mb[1]" in r)
        dumps[name] = (wd / "all.dump").read_text().split("ITEM: ATOMS")[-1]
    assert dumps["on"] == dumps["off"]


def _ray_inside(p, tris):
    """Inside the closed membrane surface: a ray from p crosses the triangles (n, 3, 3) an
    odd number of times (Moller-Trumbore, vectorised); radial ray and a second direction."""
    t0, t1, t2 = tris[:, 0], tris[:, 1], tris[:, 2]
    e1, e2 = t1 - t0, t2 - t0
    res = []
    rad = np.array([p[0], p[1], 0.0]) / np.hypot(p[0], p[1])
    for d in (rad, np.array([np.cos(0.3) * rad[0] - np.sin(0.3) * rad[1],
                             np.sin(0.3) * rad[0] + np.cos(0.3) * rad[1], 0.1])):
        h = np.cross(d, e2)
        a = (e1 * h).sum(1)
        ok = np.abs(a) > 1e-20
        f = 1.0 / np.where(ok, a, 1.0)
        sv = p - t0
        u = f * (sv * h).sum(1)
        q = np.cross(sv, e1)
        v = f * (q * d).sum(1)
        t = f * (e2 * q).sum(1)
        res.append(int(np.sum(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0))) % 2 == 1)
    return res


@pytest.mark.parametrize("nprocs", [1, 2, 3])
def test_escapes_of_a_wrinkled_membrane_are_those_outside_its_surface(tmp_path, nprocs):
    """A wrinkled membrane (every node moved radially by up to +-1.5 mm and along the ring by
    up to 0.4 of a spacing, as the membrane draped over the dense Table-3 specimen, whose
    node radii vary by 4 mm over a few columns) and 400 test grains near it.  The truth: a
    grain is outside when its centre is outside the closed surface of the node triangles
    (ray casting over all triangles, two directions that agree).  The mean radius of the
    four nodes of the cell a grain lies in (compute triaxial's former test) is wrong for 27
    of the 400 (12 in folds counted as escaped, 15 next to dents missed; in the dense
    Table-3 test the one 'escape' at 3.8 % axial strain was a grain in a fold, touching four
    nodes); with the ray test of compute triaxial the count is the truth's (227), on 1, 2
    and 3 ranks."""
    from demsph.specimen import membrane_grid
    rng = np.random.default_rng(11)
    nodes = membrane_grid(R_IN, DM, H, NCOL, NROW)
    th = np.arctan2(nodes[:, 1], nodes[:, 0]) + 0.4 * (2 * np.pi / NCOL) * rng.uniform(-1, 1, len(nodes))
    rr = RC + 1.5e-3 * rng.uniform(-1, 1, len(nodes))
    nodes = np.c_[rr * np.cos(th), rr * np.sin(th), nodes[:, 2]]
    G = nodes.reshape(NROW, NCOL, 3)
    tris = []
    for r in range(NROW - 1):
        for c in range(NCOL):
            c1 = (c + 1) % NCOL
            tris += [(G[r, c], G[r, c1], G[r + 1, c1]), (G[r, c], G[r + 1, c1], G[r + 1, c])]
    tris = np.array(tris)
    grains, truth_out, old_wrong = [], 0, 0
    th0 = np.arctan2(G[:, 0, 1], G[:, 0, 0])
    while len(grains) < 400:
        a, z, rg = rng.uniform(0, 2 * np.pi), rng.uniform(3e-3, H - 3e-3), RC + rng.uniform(-2.5e-3, 2.5e-3)
        p = np.array([rg * np.cos(a), rg * np.sin(a), z])
        ins = _ray_inside(p, tris)
        if ins[0] != ins[1]:
            continue    # a ray through an edge: leave the point out
        grains.append((p[0], p[1], p[2], 1e-3, 0.0, 0, 0, 1))
        truth_out += not ins[0]
        r0 = min(NROW - 2, int(z * (NROW - 1) / H))
        u = (a - th0[r0]) * NCOL / (2 * np.pi)
        u -= NCOL * np.floor(u / NCOL)
        c0 = min(NCOL - 1, int(u))
        cell = [G[r0, c0], G[r0, (c0 + 1) % NCOL], G[r0 + 1, c0], G[r0 + 1, (c0 + 1) % NCOL]]
        old_wrong += (rg > np.mean([np.hypot(q[0], q[1]) for q in cell])) != (not ins[0])
    write_scene(tmp_path / "scene.data", grains, nodes)
    log = run_lmp(BASE + FIX + "\n" + OUT + "run 0\n", tmp_path, nprocs)
    got = thermo_last(log)["c_tx[10]"]
    print("outside (truth)", truth_out, "wrong by the former mean-radius test", old_wrong, "compute triaxial", got)
    assert old_wrong >= 10     # the case tells the two tests apart
    assert got == truth_out


def _membrane_dt_limit(log):
    """The membrane's stable time step as the code reports it: the fix's entry in the DEMSPH
    time step guard's report at the run start ("fix ID membrane membrane springs ...:
    value")."""
    import re
    m = re.search(r"DEMSPH time step [^\n]*?fix \S+ membrane membrane springs[^;\n]*: ([0-9.eE+-]+)", log)
    return float(m.group(1)) if m else None


def _free_membrane(tmp_path, dt, nsteps, check=""):
    """The bare membrane (no grains, no pressure, no dashpot, no local damping: a
    conservative spring net with its axial pretension) between the platens, every node
    displaced at random by up to 1 um, integrated nsteps at dt.  Returns the kinetic energy
    of the nodes every nsteps/10 steps, or None if the net blew up (nodes flew off: the fix
    loses its grid neighbours or LAMMPS its atoms).  The walls touch no grain (there are
    none) and are not part of the check."""
    body = (f"pair_style granular/clump dtcheck no\npair_coeff * * file khalili2024.demsph grain membrane\n"
            + FIX.replace("pressure 50e3", "pressure 0") + f" {check}\n"
            "displace_atoms memb random 1e-6 1e-6 1e-6 4711\nfix im memb nve/clump\n"
            "compute kem memb ke\nthermo_style custom step c_kem\nthermo_modify format float %.8g\n"
            f"thermo {max(1, nsteps // 10)}\ntimestep {dt:.10g}\nrun {nsteps}\n")
    try:
        log = run_scene(tmp_path, body)
    except RuntimeError as exc:
        text = str(exc)
        if "not on this rank or its ghosts" in text or "Lost atoms" in text or "Out of range" in text:
            return None
        raise
    return np.array([r["c_kem"] for r in parse_thermo(log) if "c_kem" in r])


def _free_membrane_over_limit(tmp_path, dt, nsteps):
    """_free_membrane above the reported limit: the fix's own check set to warn."""
    return _free_membrane(tmp_path, dt, nsteps, check="dtcheck warn")


def test_spring_time_step_limit_is_stable_and_not_far_from_the_true_one(tmp_path):
    """Empirical stability of the membrane spring net against the time step the code reports
    as its limit (dt_rep; the code's formula is 0.5 x 2 / omega_max, omega_max =
    2 sqrt(2 k / m) for the square net, the guard keeping a factor 2).  The bare membrane
    (conservative: no damping, no pressure, nodes displaced by up to 1 um) integrated by
    velocity Verlet keeps its kinetic energy bounded below the true critical step and blows
    up above it.  Checks: bounded for 3000 steps at 0.9 dt_rep (under the default guard) and
    at 1.9 dt_rep = 0.95 x 2 / omega_max (the code's omega_max bounds the real one); blown
    up within 1000 steps at 4 dt_rep = 2 x 2 / omega_max.  So the true critical step lies
    between 1.9 and 4 dt_rep: a limit reported ~1.4 x too large or 2 x too small fails.
    Measured (k = 3000 N/m, m = 1.72e-4 kg, dt_rep = 8.48e-5 s, 2 / omega_max = 1.70e-4 s):
    kinetic energy 1.0-1.4e-6 J over 4000 steps at 0.9 dt_rep, bounded up to 1.34 x
    2 / omega_max, blow-up from 1.38 x (the real omega_max, 2 sqrt(k/m) of the
    nearest-neighbour net stiffened by the pretension, is ~26 % below the formula's)."""
    log = run_scene(tmp_path, "pair_style granular/clump dtcheck no\npair_coeff * * file "
                    "khalili2024.demsph grain membrane\n" + FIX + "\nrun 0\n")
    dt_rep = _membrane_dt_limit(log)
    m = 5e5 * np.pi / 6 * DM**3
    print("reported limit", dt_rep, "2/omega_max", 1.0 / np.sqrt(2 * 3000 / m))
    assert dt_rep is not None and dt_rep > 0
    for f, nsteps in ((0.9, 3000), (1.9, 3000)):
        ke = _free_membrane(tmp_path, f * dt_rep, nsteps) if f < 1 else \
            _free_membrane_over_limit(tmp_path, f * dt_rep, nsteps)
        print(f"KE at {f} x reported:", ke)
        assert ke is not None, f"the membrane blew up at {f} x its reported stable time step"
        assert ke[1:].max() < 3.0 * ke[1:3].max() and ke[1:].min() > 0.2 * ke[1:3].max(), ke
    hot = _free_membrane_over_limit(tmp_path, 4.0 * dt_rep, 1000)
    print("KE at 4 x reported:", hot)
    assert hot is None or hot[-1] > 1e6 * hot[1], "no blow-up at 2 x 2/omega_max: is the scene sensitive?"


def _top(extra):
    """FIX with the top wall's command extended."""
    return FIX.replace("zplane NULL 0.048 friction no\n", f"zplane NULL 0.048 friction no {extra}\n")


# the cases of fix membrane/wall's bad-input test, on the styles that now take the argument
# (its grains GROUP and material FILE NAME keywords have no equivalent: the walls' group and
# coefficients are those of fix wall/clump, whose own bad input is in test_wall_clump.py)
BAD = [
    (WALLS + MEMB.replace("grid 28 45 1 ", ""), "missing keyword grid"),
    (WALLS + MEMB.replace("axis 0 0 ", ""), "missing keyword axis"),
    (WALLS + MEMB.replace("pressure 50e3 ", ""), "missing keyword pressure"),
    (WALLS + MEMB.replace("kspring 3000 ", ""), "missing keyword kspring"),
    (WALLS + MEMB.replace(" walls bot top", ""), "missing keyword walls"),
    (FIX.replace("grid 28 45 1", "grid 1 45 1"), "grid rows 1"),
    (FIX.replace("grid 28 45 1", "grid 28 3 1"), "grid columns 3"),
    (FIX.replace("kspring 3000", "kspring -1"), "kspring -1"),
    (FIX.replace("pressure 50e3", "pressure -5"), "pressure -5"),
    (WALLS + MEMB.replace("walls bot top", "planes 0.048 0"), "ZTOP must be above ZBOT"),
    (FIX.replace("walls bot top", "walls bot nosuch") + "\nrun 0", "fix nosuch does not exist"),
    (FIX.replace("file khalili2024.demsph grain zplane NULL", "file khalili2024.demsph granite zplane NULL"), "granite"),
    (_top("motion spin"), "motion spin"),
    (_top("motion servo 5e4 -1 0.1 area 1e-3"), "ALPHA -1"),
    (_top("motion servo 5e4 1.5 0.1 area 1e-3"), "ALPHA 1.5"),
    (FIX + " tension 0.7", "tension 0.7"),
    (FIX + " damping -2", "damping -2"),
    (FIX + " ends loose", "ends loose"),
    (FIX + " rest sometimes", "rest sometimes"),
    (FIX + " colour red", "Unknown fix membrane keyword colour"),
    (FIX.replace("grid 28 45 1", "grid 27 45 1") + "\nrun 0", "atoms break the grid"),
    (FIX.replace("grid 28 45 1", "grid 28 45 2") + "\nrun 0", "atoms break the grid"),
    (FIX.replace("pressure 50e3", "pressure v_nosuch") + "\nrun 0", "variable nosuch does not exist"),
    (FIX.replace("fix mb memb", "fix mb grains") + "\nrun 0", "atoms break the grid"),
    (FIX + " backstop grains 0", "backstop stiffness 0"),
    (FIX + " backstop grains", "backstop"),
    (FIX + " backstop nosuch 5e6\nrun 0", "group nosuch does not exist"),
    (FIX + " backstop all 5e6\nrun 0", "must not hold membrane atoms"),
]


@pytest.mark.parametrize("line,msg", BAD)
def test_bad_input_gives_clear_error(tmp_path, line, msg):
    with pytest.raises(RuntimeError) as exc:
        run_scene(tmp_path, line + "\n", [(0.0, 0.0, 0.024, 4.5e-3, 0.45e-3, 0, 0, 1)])
    text = str(exc.value)
    assert "ERROR" in text and msg in text, text[-1500:]


def test_clockwise_grid_is_refused(tmp_path):
    """The grid's columns must turn counterclockwise (outward normals); a mirrored grid stops."""
    write_scene(tmp_path / "scene.data")
    txt = (tmp_path / "scene.data").read_text().splitlines()
    out = []
    for line in txt:
        w = line.split()
        if len(w) == 7 and w[1] == "2":
            w[5] = repr(-float(w[5]))
            line = " ".join(w)
        out.append(line)
    (tmp_path / "scene.data").write_text("\n".join(out) + "\n")
    with pytest.raises(RuntimeError) as exc:
        run_lmp(BASE + FIX + "\nrun 0\n", tmp_path, 1)
    assert "counterclockwise" in str(exc.value)
