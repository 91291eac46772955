"""fix membrane/boundary: ghost SPH boundary particles on the membrane of fix membrane and on
the platens, two zplane walls of fix wall/clump (doc/model.rst, section 5: they move with
the membrane nodes and platens, carry their velocity, and enter the SPH sums, so that the
fluid stays inside and feels the walls' motion).  Ported from the tests of the retired fix
membrane/wall ... boundary GROUP: the same checks and tolerances.

Scenes: the membrane grid of test_membrane.py (28 x 45 nodes, inner radius 12.5 mm, 48 mm
high), filled with pore fluid and wrapped in boundary layers by demsph.specimen.sph_particles
(rings about the axis; read_data ... add append)."""
import numpy as np
import pytest

from conftest import read_dump, run_lmp
from test_membrane import DM, H, NCOL, NROW, R_IN, write_scene


def write_sph(path, dx, layers):
    from demsph.specimen import sph_particles, write_sph_particles
    fl, vf, bd, vb = sph_particles(R_IN, H, dx, layers=layers)
    write_sph_particles(path, fl, vf, bd, vb)
    return len(fl), len(bd)


SCENE = r"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes cutoff {cut}
fix cl all property/atom d2_clump 4 ghost yes
read_data scene.data fix cl NULL Clumps extra/atom/types 2
read_data sph.data add append
group memb type 2
group grains type 1
group fluid type 3
group bnd type 4
set type 2 density 5e5
pair_style sph/porous h {h} rho0 1000 c0 10 lambda 0.1 wall extrapolate pback 2000
pair_coeff * * solid none fluid boundary
neighbor 0.5e-3 bin
timestep 2e-5
"""
# bottom platen fixed, top one moving at vtop; the boundary fix keeps the ID mw of the old
# fix, so f_mw[1..4] are the per-atom anchors (code, offsets) as before
FIX = ("fix bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no\n"
       "fix top grains wall/clump file khalili2024.demsph grain zplane NULL 0.048 friction no "
       "motion velocity {vtop}\n"
       "fix mb memb membrane grid 28 45 1 axis 0 0 pressure {p} kspring 3000 walls bot top\n"
       "fix mw bnd membrane/boundary membrane mb walls bot top")


def scene(tmp_path, dx=3e-3, layers=2, h=3.9e-3, cut=14e-3, p=0, vtop=-0.05):
    tmp_path.mkdir(parents=True, exist_ok=True)
    write_scene(tmp_path / "scene.data")
    n = write_sph(tmp_path / "sph.data", dx, layers)
    return SCENE.format(cut=cut, h=h) + FIX.format(p=p, vtop=vtop) + "\n", n


# the membrane bulges: radial velocity 0.2 sin(pi z / H) m/s, integrated with its springs
MOVE = r"""
variable vr atom 0.2*sin(PI*z/0.048)
variable vx atom v_vr*x/sqrt(x*x+y*y)
variable vy atom v_vr*y/sqrt(x*x+y*y)
velocity memb set v_vx v_vy NULL
fix im memb nve
fix if fluid nve
dump d all custom {every} motion.*.dump id type x y z vx vy vz fx fy fz mass f_mw[1] f_mw[2] f_mw[3] f_mw[4]
dump_modify d sort id format float %.17g
thermo_style custom step f_top[12]
thermo_modify format float %.17g
run {n}
"""


def frame(nodes, k):
    """(e_n, e_t, e_b) of grid node k from its ring and axial neighbours (as fix membrane/boundary)."""
    r, c = divmod(k, NCOL)
    node = lambda rr, cc: nodes[rr * NCOL + cc % NCOL]
    tt = node(r, c + 1) - node(r, c - 1)
    tz = node(min(r + 1, NROW - 1), c) - node(max(r - 1, 0), c)
    n = np.cross(tt, tz)
    n /= np.linalg.norm(n)
    t = tt / np.linalg.norm(tt)
    return n, t, np.cross(n, t)


def test_boundary_particles_follow_the_membrane_and_the_platens(tmp_path):
    """Attachment at setup: below / above a platen to that platen (f_mw[1] = -1 / -2, o1 = z -
    z_platen), else to the nearest membrane node (f_mw[1] = its ID, (o1, o2, o3) the offset in
    the node's frame).  After 300 steps of a bulging membrane (radial speed 0.2 m/s at
    mid-height, 1.4 mm of bulge) and a top platen moving at -0.05 m/s, every boundary atom
    sits at x_k + o1 e_n + o2 e_t + o3 e_b and moves with v_k (membrane) or at z_platen + o1
    with (0, 0, v_platen) (platens), as recomputed here from the dumped node positions; the
    velocity is the node's at the force computation (half step)."""
    body, (nf, nb) = scene(tmp_path)
    run_lmp(body + MOVE.format(every=300, n=300), tmp_path, 2)
    d0 = read_dump(tmp_path / "motion.0.dump")
    d1 = read_dump(tmp_path / "motion.300.dump")
    mem = d0["type"] == 2
    bnd = d0["type"] == 4
    assert bnd.sum() == nb and nb > 1000
    nodes0 = np.column_stack([d0[k][mem] for k in "xyz"])
    nodes1 = np.column_stack([d1[k][mem] for k in "xyz"])
    # the boundary atoms move with the nodes' velocity at the force computation: the half-step
    # velocity of velocity Verlet, v(t - dt/2) = v(t) - dt/2 f(t) / m
    vnodes1 = np.column_stack([d1[k][mem] - 1e-5 * d1["f" + k[1]][mem] / d1["mass"][mem]
                               for k in ("vx", "vy", "vz")])
    xb0 = np.column_stack([d0[k][bnd] for k in "xyz"])
    xb1 = np.column_stack([d1[k][bnd] for k in "xyz"])
    vb1 = np.column_stack([d1[k][bnd] for k in ("vx", "vy", "vz")])
    code = d0["f_mw[1]"][bnd]
    off = np.column_stack([d0[f"f_mw[{k}]"][bnd] for k in (2, 3, 4)])
    np.testing.assert_array_equal(code, d1["f_mw[1]"][bnd])    # anchors do not change
    ztop = 0.048 - 0.05 * 300 * 2e-5
    bulge = np.hypot(nodes1[:, 0], nodes1[:, 1]) - np.hypot(nodes0[:, 0], nodes0[:, 1])
    assert bulge.max() > 1e-3    # the membrane really moved
    nmem = 0
    for b in range(nb):
        if code[b] < 0:
            top = code[b] < -1.5
            assert (xb0[b, 2] > 0.048) if top else (xb0[b, 2] < 0.0)
            assert off[b, 0] == pytest.approx(xb0[b, 2] - (0.048 if top else 0.0), abs=1e-15)
            assert xb1[b, 2] == pytest.approx((ztop if top else 0.0) + off[b, 0], abs=1e-13)
            np.testing.assert_allclose(xb1[b, :2], xb0[b, :2], rtol=0, atol=1e-15)
            np.testing.assert_allclose(vb1[b], [0, 0, -0.05 if top else 0.0], rtol=0, atol=1e-15)
            continue
        nmem += 1
        k = int(code[b]) - 1
        assert 0.0 <= xb0[b, 2] <= 0.048
        # the nearest node at setup
        dist = np.linalg.norm(nodes0 - xb0[b], axis=1)
        assert dist[k] <= dist.min() * (1 + 1e-12)
        e0 = frame(nodes0, k)
        np.testing.assert_allclose([np.dot(xb0[b] - nodes0[k], e) for e in e0], off[b], rtol=0, atol=1e-14)
        e1 = frame(nodes1, k)
        want = nodes1[k] + sum(o * e for o, e in zip(off[b], e1))
        np.testing.assert_allclose(xb1[b], want, rtol=0, atol=1e-13)
        np.testing.assert_allclose(vb1[b], vnodes1[k], rtol=0, atol=1e-14)
    assert nmem > 500 and nb - nmem > 200


def placed(nodes, code, off):
    """Where fix membrane/boundary places the membrane-attached boundary atoms (code > 0)
    for the given node positions: x_k + o1 e_n + o2 e_t + o3 e_b."""
    out = np.full((len(code), 3), np.nan)
    for b in np.nonzero(code > 0)[0]:
        k = int(code[b]) - 1
        out[b] = nodes[k] + sum(o * e for o, e in zip(off[b], frame(nodes, k)))
    return out


def test_with_pair_every_n_the_atoms_are_placed_before_its_full_evaluations(tmp_path):
    """With pair sph/porous every 4 (a hold of 0.82 of its acoustic limit at this scene's
    2e-5 s) the boundary atoms take part in its full evaluations only (steps 0, 4, 8, ...):
    the fix places them before those and on the steps that rebuild the neighbor lists, not on
    the steps in between.  Bulging membrane of the first test: at step 8 every
    membrane-attached boundary atom sits where the nodes of step 8 put it (to 1e-13 m); at
    step 11 it is still there exactly, behind the nodes of step 11 (measured: 1.2e-5 m), no neighbor
    list having been rebuilt in between (skin 0.5 mm).  Fails if the fix placed the atoms
    every step (step 11 would match the nodes of step 11) or skipped the full evaluations'
    steps."""
    body, (nf, nb) = scene(tmp_path)
    body = body.replace("wall extrapolate pback 2000", "wall extrapolate pback 2000 every 4")
    run_lmp(body + MOVE.format(every=1, n=11), tmp_path, 2)
    d0, d20, d25 = (read_dump(tmp_path / f"motion.{n}.dump") for n in (0, 8, 11))
    mem, bnd = d0["type"] == 2, d0["type"] == 4
    code = d0["f_mw[1]"][bnd]
    off = np.column_stack([d0[f"f_mw[{k}]"][bnd] for k in (2, 3, 4)])
    on = code > 0
    nodes = {n: np.column_stack([d[k][mem] for k in "xyz"]) for n, d in ((20, d20), (25, d25))}
    xb = {n: np.column_stack([d[k][bnd] for k in "xyz"]) for n, d in ((20, d20), (25, d25))}
    np.testing.assert_allclose(xb[20][on], placed(nodes[20], code, off)[on], rtol=0, atol=1e-13)
    np.testing.assert_array_equal(xb[25], xb[20])
    lag = np.linalg.norm(placed(nodes[25], code, off)[on] - xb[25][on], axis=1).max()
    print("largest lag of a boundary atom at step 11:", lag)
    assert lag > 1e-6


def test_same_motion_on_1_2_and_4_ranks(tmp_path):
    """Fluid, boundary and membrane positions after 100 steps agree on 1, 2 and 4 ranks
    (the boundary atoms' ghost copies get their positions by the fix's forward comm)."""
    out = {}
    for n in (1, 2, 4):
        body, _ = scene(tmp_path / f"np{n}")
        run_lmp(body + MOVE.format(every=100, n=100), tmp_path / f"np{n}", n)
        out[n] = read_dump(tmp_path / f"np{n}" / "motion.100.dump")
    for n in (2, 4):
        for k in ("x", "y", "z", "vx", "vy", "vz"):
            np.testing.assert_allclose(out[n][k], out[1][k], rtol=0, atol=1e-12 * max(np.abs(out[1][k]).max(), 1e-3))


def test_restart_keeps_the_anchors(tmp_path):
    """write_restart after 100 steps, read_restart and 100 more steps give the positions of
    the uninterrupted run (the anchors are per-atom restart data)."""
    body, _ = scene(tmp_path)
    run_lmp(body + MOVE.format(every=100, n=100) + "write_restart half.restart\nrun 100\n", tmp_path, 2)
    ref = read_dump(tmp_path / "motion.200.dump")
    cont = r"""
units si
atom_style sphere
comm_modify vel yes cutoff 14e-3
read_restart half.restart
fix cl all property/atom d2_clump 4 ghost yes   # re-specified: restores the clump data
neighbor 0.5e-3 bin
timestep 2e-5
""" + FIX.format(p=0, vtop=-0.05) + r"""
fix im memb nve
fix if fluid nve
dump d all custom 100 cont.*.dump id type x y z vx vy vz f_mw[1] f_mw[2] f_mw[3] f_mw[4]
dump_modify d sort id format float %.17g
run 100
"""
    run_lmp(cont, tmp_path, 2)
    out = read_dump(tmp_path / "cont.200.dump")
    for k in ("x", "y", "z", "vx", "vy", "vz", "f_mw[1]", "f_mw[2]"):
        np.testing.assert_allclose(out[k], ref[k], rtol=0, atol=1e-13 * max(np.abs(ref[k]).max(), 1e-3))


COMPRESS = r"""
fix if fluid nve
fix im memb nve/clump damp 0.7
variable rb atom d_demsph_rhobar
compute rho fluid reduce ave v_rb
thermo_style custom step f_top[12] c_rho
thermo_modify format float %.15g
thermo 100
run 500
fix_modify top motion velocity -0.15
dump d all custom 500 comp.*.dump id type x y z vx vy vz d_demsph_rhobar
dump_modify d sort id format float %.17g
run 500
compute ch fluid chunk/atom bin/1d z 0.0 0.00556 units box
variable zz atom z
fix av fluid ave/chunk 10 50 1500 ch v_zz vz file vz.txt
run 500
"""


def test_compressed_fluid_stays_inside_and_follows_the_platen(tmp_path):
    """Pore fluid (dx = 2 mm, h = 2.6 mm, c0 = 10 m/s, wall extrapolate) in a membrane without
    pressure (its nodes only keep their spacing), at rest for 500 steps, then compressed by
    the top platen at -0.15 m/s for 1000 steps of 2e-5 s (axial strain 6.25 %, four
    acoustic crossings; Mach 0.015):
    * no fluid particle leaves: all stay inside the membrane's inner face and between the
      platens;
    * the fluid feels the compression: its mean superficial density rises by 0.85-1.0 of the
      volume change V0 / V - 1 = 6.67 % (measured 0.895: the platen layers are rigid, so
      their share of the density sums near the platens does not compress; the membrane
      layers follow the membrane rows and do);
    * the wall velocity is imposed: the fluid's mean vertical velocity in height bins of 5.56 mm,
      averaged over the last 500 steps, follows the uniform-compression field
      v_z = v_top z / H (H = 45.75 mm, the mean height; slope within 15 %, measured 0.87 of
      it; the rest is the
      acoustic oscillation, of amplitude ~ v_top in a snapshot)."""
    body, (nf, nb) = scene(tmp_path, dx=2e-3, layers=3, h=2.6e-3, vtop=0)
    log = run_lmp(body + COMPRESS, tmp_path, 2)
    from conftest import parse_thermo
    rows = [r for r in parse_thermo(log) if "c_rho" in r]
    start = [r for r in rows if r["Step"] == 500][0]
    end = rows[-1]
    Hn = 0.048 - 0.15 * 1000 * 2e-5
    assert end["f_top[12]"] == pytest.approx(Hn, rel=1e-12)
    d = read_dump(tmp_path / "comp.1500.dump")
    # the membrane keeps its radius (no pressure, the fluid does not push it), so the volume
    # ratio is that of the heights (fix membrane/wall's volume output gave it to 1e-6; compute
    # triaxial needs pair granular/clump, which this fluid-only scene has not)
    mem = d["type"] == 2
    assert np.hypot(d["x"][mem], d["y"][mem]) == pytest.approx(R_IN + 0.5 * DM, rel=1e-6)
    vratio = 0.048 / Hn
    fl = d["type"] == 3
    assert fl.sum() == nf
    r = np.hypot(d["x"][fl], d["y"][fl])
    z, vz = d["z"][fl], d["vz"][fl]
    gain = (end["c_rho"] / start["c_rho"] - 1) / (vratio - 1)
    print("r max", r.max(), "z", z.min(), z.max(), "density gain / volume change", gain)
    assert r.max() < R_IN and z.min() > 0.0 and z.max() < Hn
    assert 0.85 < gain < 1.0
    # time average over the last 500 steps (ztop 46.5 -> 45 mm)
    prof = np.loadtxt(tmp_path / "vz.txt", comments="#", skiprows=4)
    prof = prof[prof[:, 2] > 0]    # the bins holding fluid
    zc, vc = prof[:, 3], prof[:, 4]    # mean height and vz of the fluid in each bin
    slope = np.polyfit(zc, vc, 1)[0]
    print("vz bins", vc, "slope", slope, "expected", -0.15 / 0.04575)
    assert slope == pytest.approx(-0.15 / 0.04575, rel=0.15)


def test_without_fluid_the_fix_adds_nothing(tmp_path):
    """A dry scene has no boundary fix, and fix membrane itself has no per-atom output (the
    boundary anchors belong to fix membrane/boundary): f_mb as a per-atom array is refused.
    (With fix membrane/wall this checked that its per-atom array existed only with the
    boundary keyword.)"""
    write_scene(tmp_path / "scene.data")
    base = SCENE.split("read_data sph.data")[0].format(cut=6e-3, h=1e-3)
    dry = base + "group memb type 2\ngroup grains type 1\npair_style zero 1e-3\npair_coeff * *\n" + \
        FIX.format(p=0, vtop=0).split("\nfix mw bnd")[0] + "\ndump d all custom 1 x.dump id f_mb[1]\nrun 0\n"
    with pytest.raises(RuntimeError) as exc:
        run_lmp(dry, tmp_path, 1)
    assert "does not calculate per-atom" in str(exc.value) or "per-atom" in str(exc.value)


BAD = [
    (lambda s: s.replace("fix mw bnd", "fix mw nosuch"), "Could not find fix group ID nosuch"),
    # the membrane nodes as boundary particles (their type made a boundary type, so that
    # the type check passes)
    (lambda s: s.replace("fix mw bnd", "fix mw memb").replace("solid none fluid boundary",
                                                               "solid boundary fluid boundary"),
     "atoms of group memb are membrane nodes"),
    (lambda s: s.replace("group bnd type 4", "group bnd type 3 4"), "type 3 is not a boundary type"),
    (lambda s: s + "fix ib bnd nve\n", "fix ib integrates"),
    (lambda s: s.replace("pair_style sph/porous h 0.0039 rho0 1000 c0 10 lambda 0.1 wall extrapolate pback 2000\n"
                         "pair_coeff * * solid none fluid boundary", "pair_style zero 4e-3\npair_coeff * *"),
     "needs pair_style sph/porous"),
    # 4 layers of 3.1 mm: offsets up to 10.5 mm, more than the ghost cutoff 2h + skin = 8.3 mm
    (lambda s: s.replace("cutoff 0.014", "cutoff 4e-3"), "use comm_modify cutoff"),
]


@pytest.mark.parametrize("edit,msg", BAD)
def test_boundary_bad_input(tmp_path, edit, msg):
    body, _ = scene(tmp_path, layers=4 if "cutoff" in msg else 2)
    with pytest.raises(RuntimeError) as exc:
        run_lmp(edit(body) + "run 0\n", tmp_path, 2)
    text = str(exc.value)
    assert "ERROR" in text and msg in text, text[-1500:]


KICK = r"""
variable vx atom {v}*x/sqrt(x*x+y*y+1e-12)
variable vy atom {v}*y/sqrt(x*x+y*y+1e-12)
velocity fluid set v_vx v_vy -{v}
fix if fluid nve
thermo_modify lost ignore
thermo 100
run 300
write_dump all custom out.dump id type x y z vx vy vz modify sort id format float %.17g
print "REFLECTED {{ref}}"
"""


@pytest.mark.parametrize("contain", [False, True])
def test_contain_keeps_a_kicked_fluid_inside(tmp_path, contain):
    """Every fluid particle (dx = 3 mm, h = 3.9 mm, c0 = 10 m/s, pback 2000, wall
    extrapolate, 2 boundary layers) kicked outward and down at 8 m/s (Mach 0.8), the membrane
    at rest, 300 steps of 2e-5 s (48 mm of travel).  The boundary particles alone do not stop
    it (at 3 m/s they do): fluid leaves the membrane's node surface (r > R_in + d_m/2) or the
    box (measured: 111 beyond, 83 lost of the 832).  With ``contain fluid`` none does: every
    fluid particle stays within the node surface and between the platens, none is lost, and
    the fix's scalar counts the reflections (measured 757)."""
    body, (nf, nb) = scene(tmp_path, vtop=0)
    if contain:
        body = body.replace("membrane/boundary membrane mb walls bot top",
                            "membrane/boundary membrane mb walls bot top contain fluid")
    ref = "$(f_mw)" if contain else "0"
    log = run_lmp(body + KICK.format(v=8.0).replace("{ref}", ref), tmp_path, 2)
    d = read_dump(tmp_path / "out.dump")
    fl = d["type"] == 3
    r = np.hypot(d["x"][fl], d["y"][fl])
    rnode = R_IN + 0.5 * DM
    beyond = int((r > rnode).sum() + ((d["z"][fl] < 0) | (d["z"][fl] > 0.048)).sum())
    lost = nf - int(fl.sum())
    nref = float(log.split("REFLECTED ")[-1].split()[0])
    print("fluid", nf, "beyond the node surface or the platens", beyond, "lost", lost, "reflected", nref)
    if contain:
        assert lost == 0 and beyond == 0
        assert r.max() <= rnode * (1 + 1e-9)
        assert nref >= 0.25 * nf
    else:
        assert beyond + lost > 0.05 * nf


def test_contain_open_bottom_lets_fluid_cross_the_bottom_plane_only(tmp_path):
    """``contain fluid open bottom`` (a drained base, fix sph/open's buffer below it): the
    kicked fluid of the test above (8 m/s outward and down) is no longer mirrored at the
    bottom plane, so some of it ends below z = 0, but it is still held radially (within the
    node surface, also below the plane: the bottom row's circle) and below the top plane.
    Measured: of the 832 fluid particles 82 left the box through its bottom (thermo_modify
    lost ignore) and 4 are below z = 0 at the end; none is beyond the node surface or the
    top; with plain ``contain fluid`` none is lost or below z = 0 (the test above)."""
    body, (nf, nb) = scene(tmp_path, vtop=0)
    body = body.replace("membrane/boundary membrane mb walls bot top",
                        "membrane/boundary membrane mb walls bot top contain fluid open bottom")
    run_lmp(body + KICK.format(v=8.0).replace("{ref}", "$(f_mw)"), tmp_path, 2)
    d = read_dump(tmp_path / "out.dump")
    fl = d["type"] == 3
    r = np.hypot(d["x"][fl], d["y"][fl])
    below = int((d["z"][fl] < 0).sum())
    lost = nf - int(fl.sum())
    print("fluid left", int(fl.sum()), "of", nf, "below the bottom plane", below, "lost", lost)
    assert below + lost > 0.05 * nf
    assert r.max() <= (R_IN + 0.5 * DM) * (1 + 1e-9)
    assert d["z"][fl].max() <= 0.048 * (1 + 1e-9)


def test_contain_bad_input(tmp_path):
    body, _ = scene(tmp_path)
    for grp, msg in (("nosuch", "group nosuch does not exist"), ("bnd", "not a fluid type")):
        text = body.replace("membrane/boundary membrane mb walls bot top",
                            f"membrane/boundary membrane mb walls bot top contain {grp}")
        with pytest.raises(RuntimeError) as exc:
            run_lmp(text + "run 0\n", tmp_path, 1)
        assert "ERROR" in str(exc.value) and msg in str(exc.value), str(exc.value)[-1500:]
