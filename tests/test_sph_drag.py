"""fix sph/drag: the drag law in LAMMPS runs (doc/model.rst, section 3 and the table of section 6).

Ergun and settling are physics checks against closed forms; momentum, MPI, restart and bad
input check the implementation.  The pure law is unit-tested in tests/cpp (demsph_drag.h)."""
import numpy as np
import pytest

from conftest import parse_thermo, read_dump, run_lmp

G = 9.81
MU_W = 1e-3


def ergun_gradient(eps, U, d, mu=MU_W, rho=1000.0):
    """Ergun (1952): -dp/dx = 150 (1-eps)^2 mu U / (eps^3 d^2) + 1.75 (1-eps) rho U^2 / (eps^3 d)."""
    return (150 * (1 - eps) ** 2 * mu * U / (eps**3 * d * d)
            + 1.75 * (1 - eps) * rho * U * abs(U) / (eps**3 * d))


def wenyu_coef(eps, w, d, mu, rho=1000.0):
    """beta / (1 - eps) of Wen & Yu with Cd = 24/Re (1 + 0.15 Re^0.687), Re < 1000."""
    re = eps * rho * d * w / mu
    return 18 * mu / d**2 * eps**-2.65 * (1 + 0.15 * re**0.687)


# ------------------------------------------------------------------ Ergun: fixed bed
ERGUN = r"""
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
region box block 0 12e-3 0 12e-3 0 12e-3 units box
create_box 2 box
lattice sc 2e-3 origin 0.5 0.5 0.5
create_atoms 1 box
lattice sc 1.5e-3 origin 0.5 0.5 0.5
create_atoms 2 box
group fluid type 1
group grains type 2
set type 1 diameter 1e-4
set type 1 mass 8e-6
set type 2 diameter ${D}
set type 2 density 2650
pair_style sph/porous h 4e-3 rho0 1000 c0 3 mu 1e-3 property none
pair_coeff * * fluid solid
neighbor 4e-4 bin
run 0
variable mg atom mass*d_demsph_eps*1000/(d_demsph_rhobar+(type==2))
label it
variable k loop 4
set type 1 mass v_mg
run 0
next k
jump SELF it
fix drag grains sph/drag
variable fb atom mass*${gx}
fix body fluid addforce v_fb 0.0 0.0
fix nf fluid nve
compute ux fluid reduce ave vx
compute fb fluid reduce sum v_fb
thermo_style custom step c_ux c_fb f_drag[1] f_drag[4]
thermo_modify format float %.12g
thermo 100
timestep 1e-4
run 1000
"""


@pytest.mark.parametrize("D,gx", [(1.5245e-3, 10.0), (1.2459e-3, 3.0)])
def test_ergun_fixed_bed(tmp_path, D, gx):
    """A fixed simple cubic bed (s = 1.5 mm; D = 1.5245 mm: eps = 1 - (pi/6)(D/s)^3 = 0.450,
    D = 1.2459 mm: eps = 0.700), fully periodic, water (mu = 1e-3), fluid driven by a body
    force gx per unit mass.  At steady state the body force per unit fluid volume, rho_f gx,
    plays the part of Ergun's -dp/dx (the fluid carries eps of the pressure gradient and the
    drag per unit bed volume is beta w = eps (-dp/dx) with w = U / eps), so
    Ergun(eps, U = eps <u_x>) must equal rho_f gx.  Both of Ergun's terms matter (viscous share
    55 % and 34 %).  Measured after 1000 steps: 0.9995 and 0.9990; drag on the grains equals
    the body force on the fluid and minus the reaction to 1e-6."""
    log = run_lmp(ERGUN, tmp_path, 1, variables={"D": D, "gx": gx})
    rows = [r for r in parse_thermo(log) if "c_ux" in r]
    last = rows[-1]
    eps = 1 - np.pi / 6 * (D / 1.5e-3) ** 3
    U = eps * last["c_ux"]
    ratio = ergun_gradient(eps, U, D) / (1000.0 * gx)
    print("Ergun / (rho g):", ratio, "u =", last["c_ux"])
    assert ratio == pytest.approx(1.0, abs=0.05)          # the 5 %
    assert ratio == pytest.approx(1.0, abs=0.005)         # what it does (0.1 %)
    assert last["f_drag[1]"] == pytest.approx(last["c_fb"], rel=1e-3)   # steady: drag = drive
    assert last["f_drag[4]"] == pytest.approx(-last["f_drag[1]"], rel=1e-12)
    # steady: the last two outputs agree
    assert rows[-2]["c_ux"] == pytest.approx(last["c_ux"], rel=2e-3)


# ------------------------------------------------------------------ settling
SETTLE = r"""
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
region box block 0 16e-3 0 16e-3 0 16e-3 units box
create_box 2 box
lattice sc 2e-3 origin 0.5 0.5 0.5
create_atoms 1 box
create_atoms 2 single 8.3e-3 7.8e-3 8.1e-3 units box
group fluid type 1
group grain type 2
set type 1 diameter 1e-4
set type 1 mass 8e-6
set type 2 diameter 0.5e-3
set type 2 density 2650
pair_style sph/porous h 4e-3 rho0 1000 c0 3 mu ${mu} property none
pair_coeff * * fluid solid
neighbor 4e-4 bin
run 0
variable mg atom mass*d_demsph_eps*1000/(d_demsph_rhobar+(type==2))
set type 1 mass v_mg
run 0
set type 1 mass v_mg
fix drag grain sph/drag
# reduced weight (m - rho_f V) g on the grain; the opposite force spread over the fluid
# stands for the hydrostatic pressure gradient of a closed column (no net external force)
variable mp equal mass(grain)
variable gp equal 9.81*(1-1000/2650)
fix gg grain addforce 0 0 $(-v_mp*v_gp)
fix gf fluid addforce 0 0 $(v_mp*v_gp/count(fluid))
fix nf fluid nve
fix ng grain nve
compute vg grain reduce ave vz
compute eg grain reduce ave f_drag[4]
thermo_style custom step time c_vg f_drag[7] c_eg f_drag[9]
thermo_modify format float %.12g
thermo 10
timestep ${dt}
run ${n}
"""


def _settling_ode(t_out, mu, eps, d=0.5e-3, rhop=2650.0, rho=1000.0, nsub=200):
    """m dv/dt = -(m - rho V) g + V coef(eps, |v|) (-v) (fluid at rest), RK4."""
    V = np.pi / 6 * d**3
    m = rhop * V
    gp = G * (1 - rho / rhop)

    def acc(v):
        return -gp - V * wenyu_coef(eps, abs(v), d, mu) * v / m

    out, v, t = [], 0.0, 0.0
    for tt in t_out:
        h = (tt - t) / nsub
        for _ in range(nsub):
            k1 = acc(v); k2 = acc(v + 0.5 * h * k1); k3 = acc(v + 0.5 * h * k2); k4 = acc(v + h * k3)
            v += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6
        t = tt
        out.append(v)
    return np.array(out)


@pytest.mark.parametrize("mu,dt,n", [(0.05, 2e-5, 400), (2e-3, 2e-4, 500)])
def test_settling_terminal_velocity_and_history(tmp_path, mu, dt, n):
    """One sphere (d = 0.5 mm, 2650 kg/m3) released from rest in still fluid (h = 4 mm,
    dx = 2 mm).  Terminal slip: V coef(eps, w) w = (m - rho_f V) g with Wen-Yu at the
    interpolated eps (0.99985) solved for w; Stokes regime (mu = 0.05, Re = 0.044) and an
    intermediate one (mu = 2e-3, Re = 14.5).  The grain's velocity history follows the ODE
    m dv/dt = -(m - rho V) g - V coef v (RK4).  Measured: terminal slip within 0.04 % and
    0.03 %; history within 0.5 % and 0.4 % of the terminal velocity."""
    log = run_lmp(SETTLE, tmp_path, 1, variables={"mu": mu, "dt": dt, "n": n})
    rows = [r for r in parse_thermo(log) if "c_vg" in r]
    t = np.array([r["Time"] for r in rows])
    v = np.array([r["c_vg"] for r in rows])
    eps = rows[-1]["c_eg"]
    assert 0.999 < eps < 1.0
    # terminal slip from the law (bisection on the force balance)
    d, V = 0.5e-3, np.pi / 6 * 0.5e-3**3
    weight = (2650 - 1000) * V * G
    lo, hi = 0.0, 1.0
    for _ in range(100):
        w = 0.5 * (lo + hi)
        lo, hi = (w, hi) if V * wenyu_coef(eps, w, d, mu) * w < weight else (lo, w)
    re = 1000 * d * w * eps / mu
    slip = rows[-1]["f_drag[7]"]
    print(f"mu {mu}: terminal slip {slip:.6g}, law {w:.6g}, Re {re:.3g}, v_grain {v[-1]:.6g}")
    assert slip == pytest.approx(w, rel=0.05)      # the 5 %
    assert slip == pytest.approx(w, rel=0.005)     # what it does
    ode = _settling_ode(t[1:], mu, eps)
    err = np.abs(v[1:] - ode).max() / w
    print("max |v - v_ode| / v_terminal:", err)
    assert err < 0.02
    assert rows[-1]["f_drag[9]"] > 10 * dt   # the explicit drag limit: well inside


# ------------------------------------------------------------------ buoyancy with the fix on
def test_buoyancy_of_a_fixed_grain_with_drag_on(tmp_path):
    """A fixed grain (D = 3 mm) at mid-height of the closed hydrostatic column of
    test_sph_validation (h = 4 mm, c0 = 3 m/s) with fix sph/drag on: the fluid is at rest, so
    the drag is ~0, and the grain's total vertical force is V rho_f(z) g (Archimedes; the
    pressure part comes from pair sph/porous).  Measured: 0.992-0.994 from step 600 to
    1200 (h = 1.3 D here: one large grain), drag 1.6e-4 of it."""
    from test_sph_validation import GRAIN_COLUMN, _tait_hydrostatic_density
    inp = GRAIN_COLUMN.replace("region gr block 0 ${L} 0 ${L} ${hh} $(v_H-v_hh) units box\n"
                               "create_atoms 3 region gr\n",
                               "create_atoms 3 single 6.2e-3 5.9e-3 24.3e-3 units box\n")
    inp = inp.replace("set type 3 diameter ${D}", "set type 3 diameter 3e-3")
    inp = inp.replace("compute gf grains reduce sum fz",
                      "fix drag grains sph/drag\ncompute gf grains reduce sum fz")
    inp = inp.replace("thermo_style custom step c_gf", "thermo_style custom step c_gf f_drag[3]")
    assert "sph/drag" in inp and "single" in inp
    log = run_lmp(inp, tmp_path, 2)
    rows = [r for r in parse_thermo(log) if "c_gf" in r and r["Step"] >= 600]
    arch = np.pi / 6 * 3e-3**3 * G * _tait_hydrostatic_density(24.3e-3)
    ratio = np.array([r["c_gf"] for r in rows]) / arch
    print("grain force / (V rho_f g):", ratio, "drag/arch:", rows[-1]["f_drag[3]"] / arch)
    assert np.abs(ratio - 1).max() < 0.02
    assert abs(rows[-1]["f_drag[3]"]) < 0.01 * arch


OPEN_SCENE = r"""
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
region box block 0 8e-3 0 8e-3 -1e-3 25e-3 units box
create_box 2 box
lattice sc 1e-3 origin 0.5 0.5 0.5
region fl block 0 8e-3 0 8e-3 0 24e-3 units box
create_atoms 1 region fl
create_atoms 2 single 4.1e-3 3.9e-3 8.2e-3 units box
create_atoms 2 single 4.2e-3 4.0e-3 16.3e-3 units box
group fluid type 1
group grains type 2
set type 1 diameter 1e-4
set type 1 mass 1e-6
set type 2 diameter 1e-3
set type 2 density 2650
velocity grains set 0 0 -1e-4 units box
pair_style sph/porous h 2e-3 rho0 1000 c0 10 mu 1e-3 property none
pair_coeff * * fluid solid
neighbor 3e-4 bin
fix drag grains sph/drag ${open}
fix open fluid sph/open plane z 12e-3 side above pressure $(1000*10^2/7)
dump d grains custom 1 grains.dump id z f_drag[1] f_drag[2] f_drag[3] f_drag[4]
thermo_style custom step f_drag[3] f_drag[6] f_drag[10]
thermo_modify format float %.12g
run 0
"""


@pytest.mark.parametrize("nprocs", [1, 2])
def test_no_drag_beyond_an_open_plane(tmp_path, nprocs):
    """Two grains (d = 1 mm) settling at 1e-4 m/s through fluid at rest, one below the plane of a
    fix sph/open (z = 12 mm, the outside above) and one beyond it.  The outside is the
    reservoir at the prescribed pressure, whose fluid is kinematic (its forces are discarded):
    with open skip (the default) the grain beyond the plane has no drag and is counted in
    output 10, the one inside has the drag of the law (Re = 0.1, eps ~ 0.97: Wen-Yu, within 10 % of
    Stokes' 3 pi mu d U; measured 1.06 times it); open keep gives
    both the drag (the behaviour before this keyword: in the Terzaghi column the platen grains
    above the drained plane then carried up to ~40 % of the load by drag against the buffer,
    doc/terzaghi.rst).  Drag and reaction add up to zero in both."""
    out = {}
    for mode in ("", "open keep"):
        wd = tmp_path / (mode.replace(" ", "_") or "skip")
        wd.mkdir()
        log = run_lmp(OPEN_SCENE.replace("${open}", mode), wd, nprocs)
        row = [r for r in parse_thermo(log) if "f_drag[10]" in r][-1]
        out[mode] = (row, read_dump(wd / "grains.dump"))
    row, d = out[""]
    z = np.asarray(d["z"])
    fz = np.asarray(d["f_drag[3]"])
    inside, beyond = fz[z < 12e-3][0], fz[z > 12e-3][0]
    print("skip: inside", inside, "beyond", beyond, row)
    stokes = 3 * np.pi * 1e-3 * 1e-3 * 1e-4
    assert inside == pytest.approx(stokes, rel=0.1)    # upward, on the settling grain
    assert beyond == 0.0
    assert row["f_drag[10]"] == 1.0
    assert row["f_drag[3]"] == pytest.approx(inside, rel=1e-12)
    assert row["f_drag[6]"] == pytest.approx(-row["f_drag[3]"], rel=1e-12, abs=1e-22)
    rowk, dk = out["open keep"]
    zk = np.asarray(dk["z"])
    fzk = np.asarray(dk["f_drag[3]"])
    print("keep:", fzk, rowk)
    assert rowk["f_drag[10]"] == 0.0
    assert fzk[zk < 12e-3][0] == pytest.approx(inside, rel=1e-12)
    assert fzk[zk > 12e-3][0] == pytest.approx(stokes, rel=0.1)
    assert rowk["f_drag[6]"] == pytest.approx(-rowk["f_drag[3]"], rel=1e-12)


# ------------------------------------------------------------------ momentum, MPI, restart
MOVING = r"""
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
fix cl all property/atom d2_clump 4 ghost yes
region box block 0 12e-3 0 12e-3 0 12e-3 units box
create_box 2 box
lattice sc 1.5e-3 origin 0.5 0.5 0.5
create_atoms 1 box
reset_atoms id sort yes
group fluid type 1
set type 1 diameter 1e-4
set type 1 mass 3.375e-6
variable rx atom 2e-4*sin(id*12.9898)
variable ry atom 2e-4*sin(id*78.233)
variable rz atom 2e-4*sin(id*37.719)
displace_atoms fluid move v_rx v_ry v_rz
velocity fluid create 1e30 4928 dist gaussian mom no loop geom
variable vs atom 0.02/sqrt(vx*vx+vy*vy+vz*vz+1e-30)
variable vx atom vx*v_vs
variable vy atom vy*v_vs
variable vz atom vz*v_vs
velocity fluid set v_vx v_vy v_vz
create_atoms 2 single 3.1e-3 3.3e-3 4.0e-3 units box
create_atoms 2 single 8.2e-3 7.9e-3 6.1e-3 units box
create_atoms 2 single 5.0e-3 9.4e-3 9.2e-3 units box
group grains type 2
set_clump grains diameter 1.5e-3 overlap 0.6 axis random 77 material khalili2024.demsph grain
velocity grains set 0.05 -0.03 0.04
set type 2 omega 300 -200 100
pair_style sph/porous h 3e-3 rho0 1000 c0 5 mu 1e-3
pair_coeff * * fluid solid
neighbor 3e-4 bin
fix drag grains sph/drag apply ${apply} mu 0.02
fix nf fluid nve
fix ng grains nve/clump
variable mvx atom mass*vx
variable mvy atom mass*vy
variable mvz atom mass*vz
compute px all reduce sum v_mvx v_mvy v_mvz
compute fsum all reduce sum fx fy fz
thermo_style custom step c_px[1] c_px[2] c_px[3] f_drag[1] f_drag[4] f_drag[2] f_drag[5] f_drag[3] f_drag[6] c_fsum[1] c_fsum[2] c_fsum[3]
thermo_modify format float %.17g
thermo 50
timestep 2e-5
run ${n1}
"""


@pytest.mark.parametrize("apply", ["centre", "spheres"])
def test_momentum_exact_and_action_reaction(tmp_path, apply):
    """No gravity, no walls, fluid with random velocities and three clumps moving and spinning
    through it: the drag on the grains equals minus the reaction on the fluid to round-off,
    and the total momentum of fluid and grains stays constant to round-off over 300 steps
    (the pressure and viscous sums of sph/porous are antisymmetric too).  Measured: |drag +
    reaction| <= 4e-20 N against drag ~2e-6 N; momentum changes by <= 1e-20 kg m/s against
    9e-7 (1e-14 relative)."""
    log = run_lmp(MOVING, tmp_path, 1, variables={"apply": apply, "n1": 300})
    rows = [r for r in parse_thermo(log) if "c_px[1]" in r]
    scale_f = max(abs(rows[0][f"f_drag[{k}]"]) for k in (1, 2, 3))
    assert scale_f > 1e-6                            # the drag is really there
    for r in rows:
        for a, b in ((1, 4), (2, 5), (3, 6)):
            assert abs(r[f"f_drag[{a}]"] + r[f"f_drag[{b}]"]) < 1e-12 * scale_f
    p0 = np.array([rows[0][f"c_px[{k}]"] for k in (1, 2, 3)])
    scale_p = 3 * 1.5e-3**3 * 2650 * 0.07     # grain momentum scale
    for r in rows[1:]:
        p = np.array([r[f"c_px[{k}]"] for k in (1, 2, 3)])
        np.testing.assert_allclose(p, p0, rtol=0, atol=1e-10 * scale_p)
    # the slip really changes the grain momentum (the test is not trivial)
    assert abs(rows[-1]["f_drag[1]"] - rows[0]["f_drag[1]"]) > 1e-3 * scale_f


def _moving_dump(tmp_path, nprocs, apply="spheres", n1=200, extra=""):
    inp = MOVING + extra + "write_dump all custom out.dump id x y z vx vy vz fx fy fz f_drag[1] f_drag[2] f_drag[3] f_drag[4] f_drag[5] modify sort id format float %.17g\n"
    run_lmp(inp, tmp_path, nprocs, variables={"apply": apply, "n1": n1})
    return read_dump(tmp_path / "out.dump")


@pytest.mark.parametrize("nprocs", [2, 4])
def test_mpi_ranks_agree(tmp_path, nprocs):
    """The moving-clump scene on 1 and 2 (4) ranks: per-atom drag, forces and trajectories agree
    to round-off after 200 steps (ghost grains and ghost fluid particles, reverse
    communication of the reactions).  Measured: positions 1e-17 m, forces 1e-19 N."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    a = _moving_dump(tmp_path / "a", 1)
    b = _moving_dump(tmp_path / "b", nprocs)
    for k in ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "f_drag[1]", "f_drag[3]", "f_drag[4]"):
        scale = max(np.abs(a[k]).max(), 1e-30)
        np.testing.assert_allclose(b[k], a[k], rtol=0, atol=1e-10 * scale, err_msg=k)
    assert np.abs(a["f_drag[1]"]).max() > 0


def test_restart_continues(tmp_path):
    """write_restart after 100 steps, read_restart, the fix re-specified, 100 more steps,
    against 200 straight steps.  The fix has no state of its own (the pair's settings and the
    clump fields come back from the restart file).  The continuation is not bit-identical:
    LAMMPS's velocity Verlet evaluates velocity-dependent forces (this drag, like fix viscous
    or fix langevin) at the half-step velocity during a run but at the full-step velocity in
    the setup of the next run, an O(dt a) difference in the first step.  Measured: positions
    agree to 1.3e-8 of the box size after 100 more steps; leaving the fix out after the
    restart (the control) moves them by 5.8e-5, so the comparison does see the drag."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "c").mkdir()
    ref = _moving_dump(tmp_path / "a", 1, n1=200)
    part1 = MOVING.replace("run ${n1}", "run 100\nwrite_restart mid.restart\n")
    run_lmp(part1, tmp_path / "b", 1, variables={"apply": "spheres"})
    part2 = r"""
read_restart ../b/mid.restart
fix cl all property/atom d2_clump 4 ghost yes
comm_modify vel yes
neighbor 3e-4 bin
pair_coeff * * fluid solid
{drag}
fix nf fluid nve
fix ng grains nve/clump
timestep 2e-5
run 100
write_dump all custom out.dump id x y z vx vy vz fx fy fz modify sort id format float %.17g
"""
    run_lmp(part2.format(drag="fix drag grains sph/drag apply spheres mu 0.02"), tmp_path / "b", 1)
    run_lmp(part2.format(drag=""), tmp_path / "c", 1)
    out = read_dump(tmp_path / "b" / "out.dump")
    ctl = read_dump(tmp_path / "c" / "out.dump")
    err = max(np.abs(out[k] - ref[k]).max() for k in ("x", "y", "z")) / 12e-3
    err_ctl = max(np.abs(ctl[k] - ref[k]).max() for k in ("x", "y", "z")) / 12e-3
    print("restart position error / box:", err, "without the fix:", err_ctl)
    assert err < 1e-6
    assert err_ctl > 100 * err
    assert np.array_equal(out["id"], ref["id"])


# ------------------------------------------------------------------ bad input
BAD_BASE = r"""
units si
atom_style sphere
boundary p p p
comm_modify vel yes
region box block 0 8e-3 0 8e-3 0 8e-3 units box
create_box 2 box
lattice sc 2e-3 origin 0.5 0.5 0.5
create_atoms 1 box
create_atoms 2 single 4.1e-3 4.1e-3 4.1e-3 units box
group fluid type 1
group grains type 2
set type 1 diameter 1e-4
set type 1 mass 8e-6
set type 2 diameter 1e-3
set type 2 density 2650
neighbor 4e-4 bin
"""
SPH = "pair_style sph/porous h 2e-3 rho0 1000 c0 3 mu 1e-3 property none\npair_coeff * * fluid solid\n"


@pytest.mark.parametrize("body,msg", [
    ("pair_style zero 4e-3\npair_coeff * *\nfix d grains sph/drag\nrun 0\n", "requires pair_style sph/porous"),
    (SPH + "fix d all sph/drag\nrun 0\n", "not a solid of pair sph/porous"),
    (SPH + "fix d fluid sph/drag\nrun 0\n", "not a solid of pair sph/porous"),
    (SPH + "group none empty\nfix d none sph/drag\nrun 0\n", "contains no grains"),
    (SPH + "fix d grains sph/drag mu 0\n", "mu 0: must be > 0"),
    (SPH + "fix d grains sph/drag mu -1e-3\n", "must be > 0"),
    ("pair_style sph/porous h 2e-3 rho0 1000 c0 3 lambda 0.1 property none\npair_coeff * * fluid solid\n"
     "fix d grains sph/drag\nrun 0\n", "set fix sph/drag mu > 0"),
    (SPH + "fix d grains sph/drag rhof -5\n", "rhof -5"),
    (SPH + "fix d grains sph/drag epsclamp 1.5\n", "epsclamp 1.5"),
    (SPH + "fix d grains sph/drag apply middle\n", "apply middle"),
    (SPH + "fix d grains sph/drag diameter big\n", "diameter big"),
    (SPH + "fix d grains sph/drag transition soft\n", "transition soft"),
    (SPH + "fix d grains sph/drag dtcheck maybe\n", "dtcheck maybe"),
    (SPH + "fix d grains sph/drag open close\n", "open close: must be skip or keep"),
    (SPH + "fix d grains sph/drag colour red\n", "Unknown fix sph/drag keyword colour"),
    (SPH + "fix d grains sph/drag mu\n", "needs a value"),
    (SPH.replace("comm_modify", "") + "comm_modify vel no\nfix d grains sph/drag\nrun 0\n", "comm_modify vel yes"),
    (SPH + "fix d grains sph/drag mu 10\ntimestep 1e-4\nrun 0\n", "exceeds the explicit drag limit"),
])
def test_bad_input_gives_clear_error(tmp_path, body, msg):
    with pytest.raises(RuntimeError) as exc:
        run_lmp(BAD_BASE + body, tmp_path, 1)
    text = str(exc.value)
    assert "ERROR" in text and msg in text, text[-1500:]


def test_atom_style_without_omega_is_refused(tmp_path):
    inp = BAD_BASE.replace("atom_style sphere", "atom_style atomic").replace(
        "set type 1 diameter 1e-4\nset type 1 mass 8e-6\nset type 2 diameter 1e-3\n"
        "set type 2 density 2650\n", "mass * 1e-6\n")
    inp += "fix d grains sph/drag\n"
    with pytest.raises(RuntimeError) as exc:
        run_lmp(inp, tmp_path, 1)
    assert "requires atom_style sphere" in str(exc.value)


def test_time_step_guard_warns(tmp_path):
    """dt above the explicit drag limit min(m_k / K_k, m_j / sum_k phi_jk K_k) warns (the
    settling grain of d = 0.5 mm in mu = 0.05: limit 7.1e-4 s, relaxation time 7.4e-4 s)."""
    inp = SETTLE.replace("run ${n}", "run 2\n").replace("sph/drag\n", "sph/drag dtcheck warn\n")
    inp = inp.replace("property none\n", "property none dtcheck warn\n")    # 2e-3 > 0.25 h/c0 too
    log = run_lmp(inp, tmp_path, 1, variables={"mu": 0.05, "dt": 2e-3, "n": 2})
    assert "exceeds the explicit drag limit" in log


SPIN = r"""
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
fix cl all property/atom d2_clump 4 ghost yes
region box block 0 16e-3 0 16e-3 0 16e-3 units box
create_box 2 box
lattice sc 2e-3 origin 0.5 0.5 0.5
create_atoms 1 box
create_atoms 2 single 8.3e-3 7.8e-3 8.1e-3 units box
group fluid type 1
group grain type 2
set type 1 diameter 1e-4
set type 1 mass 8e-6
set_clump grain diameter 1.5e-3 overlap 0.5 axis 1 0 0 material khalili2024.demsph grain
set type 2 omega 0 0 ${w}
pair_style sph/porous h 4e-3 rho0 1000 c0 3 mu 0.05
pair_coeff * * fluid solid
neighbor 4e-4 bin
fix drag grain sph/drag apply ${apply}
run 0
write_dump grain custom spin.dump id fx fy fz tqx tqy tqz f_drag[1] f_drag[2] f_drag[4] f_drag[5] d_clump[4] modify format float %.17g
"""


def test_spinning_clump_gets_the_drag_torque_of_its_two_spheres(tmp_path):
    """A clump (spheres of 1.5 mm, centres at +/- a = 0.375 mm along x) spins about z at
    omega in fluid at rest.  apply spheres: each sphere moves at omega a along +/- y and gets
    F = (V/2) coef(eps, omega a) (-omega a) from Wen-Yu (eps ~ 1), so the net force is zero (to the porosity difference
    of the two sphere positions, 6e-6 of F) and the torque is -2 a F = -V a^2 omega coef: the same magnitude from the formula and from the
    run (within 1e-9).  apply centre: the centre is at rest, no force and no torque."""
    omega = 20.0
    (tmp_path / "s").mkdir()
    (tmp_path / "c").mkdir()
    run_lmp(SPIN, tmp_path / "s", 1, variables={"w": omega, "apply": "spheres"})
    run_lmp(SPIN, tmp_path / "c", 1, variables={"w": omega, "apply": "centre"})
    s = read_dump(tmp_path / "s" / "spin.dump")
    c = read_dump(tmp_path / "c" / "spin.dump")
    a = s["d_clump[4]"][0]
    R = 0.75e-3
    V = 2 * np.pi * (2 / 3 * R**3 + R**2 * a - a**3 / 3)
    d_eq = (6 * V / np.pi) ** (1 / 3)
    eps = s["f_drag[4]"][0]
    assert 0.98 < eps <= 1.0
    w = omega * a
    tq = -V * a * a * omega * wenyu_coef(eps, w, d_eq, 0.05)
    print("torque", s["tqz"][0], "formula", tq, "slip", s["f_drag[5]"][0], "vs", w)
    assert s["tqz"][0] == pytest.approx(tq, rel=1e-9)
    assert s["f_drag[5]"][0] == pytest.approx(w, rel=1e-12)
    scale = abs(tq) / a
    # drag only (fx also holds the pair's pressure force on the grain); the two spheres see
    # porosities that differ by ~1e-5 (the fluid lattice is not symmetric about the clump)
    assert abs(s["f_drag[1]"][0]) < 1e-4 * scale and abs(s["f_drag[2]"][0]) < 1e-4 * scale
    assert c["tqz"][0] == 0.0 and c["f_drag[1]"][0] == 0.0 and c["f_drag[2]"][0] == 0.0
