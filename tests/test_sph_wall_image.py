"""pair sph/porous *wall image*: the boundary particles stand for the fluid and the packing
continued into the wall.  Each boundary particle b counts in the fluid's number density with
the weight s_b = v_b <sigma>_b (v_b its lattice volume) and in its porosity with the solid fraction
phi_b = 1 - <eps>_b (Shepard averages over the fluid in reach of b; four sweeps of that fixed
point per evaluation), so that a fluid compressed next to a wall is compressed in its image
too.  With fixed boundary particles (wall extrapolate) the part of a wall particle's kernel
that reaches into the wall is not compressed: the fluid stores too much there
(doc/pair_sph_porous.rst, "Walls as an image of the fluid").

The walled lattice scene (moving grains next to walls, several ranks, restart) is
test_sph_porosity_normalized.py's; the storage check is the Terzaghi column of
bench/terzaghi.py."""
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import assert_same_run, new_lammps
from test_sph_porosity_normalized import check_newton_off, continue_walled, walled

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))


def column_input(wall, nc=6):
    """bench/terzaghi.py's column at rest (grains, fluid dx = L / nc, h = 6 mm, boundary
    particles 2h thick below the wall, set_sph saturate) with pair sph/porous wall WALL;
    returns (input, geometry, dx, pback)."""
    import terzaghi as T
    g = T.geometry()
    L = g["L"]
    dx, h = L / nc, T.H_SPH
    pback = T.RHO0 * T.C0**2 / 7
    inp = T.HEAD.format(zb="f", L=L, zlo=-2 * h - 0.2 * dx, zhi=g["ztop"] + 6 * h).replace(
        "create_box 3 box", "create_box 4 box")
    inp += T.GRAINS.format(a=g["a"], z0=g["z0"], L=L, nl=T.NL, D=T.D, rhos=T.RHO_S, zmon=g["zmon"])
    sph = T.SPH.format(h=h, rho0=T.RHO0, c0=T.C0, mu=T.MU, pback=pback, kn=T.KN, dx=dx,
                       roles="fluid boundary solid solid", ws=0, wall=wall)
    inp += T.CONS_SETUP.format(image="", zp=g["H"], dx=dx, L=L, zf=g["ztop"] + h, h=h, rho0=T.RHO0, sph=sph)
    return inp + "run 0\n", g, dx, pback


def column_storage(wall, nc=6, e=1e-3):
    """bench/terzaghi.py's column (4 x 4 x 12 spheres on a simple-cubic lattice on a wall,
    fluid dx = L / nc, h = 6 mm, boundary particles 2h thick below the wall, set_sph
    saturate) compressed about its base: every grain and fluid particle moved by -e z (run 0
    before and after).  No fluid moves relative to the grains, so with incompressible grains
    the fluid's density rises by n / (n - e) everywhere and the Tait pressure by
    dp = B [(n / (n - e))^7 - 1] (n: the lattice porosity), as in the periodic bed of
    test_terzaghi.py's affine storage check.  Returns the mean rise / dp of the first eight
    fluid layers above the wall and of the middle of the column."""
    inp, g, dx, pback = column_input(wall, nc)
    H = g["H"]
    L_ = new_lammps()
    try:
        L_.commands_string(inp)
        n = L_.extract_global("nlocal")

        def state():
            return (np.array(L_.numpy.extract_atom("x")[:n]), np.array(L_.numpy.extract_atom("type")[:n]),
                    np.array(L_.numpy.extract_atom("d_demsph_pf")[:n]))
        x0, t0, p0 = state()
        L_.commands_string(f"variable dz atom -{e!r}*z\ngroup mov type 1 3\n"
                           "displace_atoms mov move 0 0 v_dz units box\nrun 0\n")
        _, _, p1 = state()
    finally:
        L_.close()
    nf = g["n"]
    dp = pback * ((nf / (nf - e))**7 - 1)
    fl = (t0 == 1) & (x0[:, 2] < H)
    k = np.round(x0[:, 2] / dx - 0.5).astype(int)
    lay = np.array([(p1 - p0)[fl & (k == j)].mean() / dp for j in range(8)])
    mid = fl & (x0[:, 2] > 0.35 * H) & (x0[:, 2] < 0.65 * H)
    return lay, (p1 - p0)[mid].mean() / dp


def test_wall_image_stores_the_fluid_at_a_compressed_wall():
    """The pressure rise of each fluid layer over the Tait value of the affine compression.
    Measured 25 Dec 2026 (nc 6, layers 1.5 / 4.5 / 7.5 mm above the wall): wall extrapolate
    0.500 / 0.784 / 0.990 (the first layer stores twice the fluid it should), wall image
    0.967 / 0.994 / 1.002; the middle of the column 0.998 and 0.999 (the fluid's storage
    n / K_f, as in the periodic bed).  Sweeps of the fixed point: 2 give 0.923 in the first
    layer, 4 (the code's) 0.967, 8 0.970."""
    img, mid_i = column_storage("image")
    ext, mid_e = column_storage("extrapolate")
    print("image", img.round(3).tolist(), mid_i, "extrapolate", ext.round(3).tolist(), mid_e)
    assert abs(mid_i - 1) < 0.005 and abs(mid_e - 1) < 0.005
    assert img[0] > 0.95 and img[1] > 0.98
    assert np.abs(img[2:] - 1).max() < 0.01
    # the fixed wall's error this option removes (the test would pass without the option if
    # the scene had no wall effect)
    assert ext[0] < 0.6 and ext[1] < 0.85


def test_wall_image_at_rest_is_the_lattice_state():
    """Before the compression the column is at rest: set_sph saturate's masses absorb the
    image weights, so every fluid particle's pressure is pback to 1e-6 of it with either
    wall (the image changes nothing for a fluid at rest)."""
    inp, _, _, pback = column_input("image")
    L_ = new_lammps()
    try:
        L_.commands_string(inp)
        n = L_.extract_global("nlocal")
        t = np.array(L_.numpy.extract_atom("type")[:n])
        p = np.array(L_.numpy.extract_atom("d_demsph_pf")[:n])
    finally:
        L_.close()
    assert np.abs(p[t == 1] / pback - 1).max() < 1e-6


def test_wall_image_forces_sum_to_zero(tmp_path):
    """The image's solid takes its share phi_b (m_b / rho0) W_ib V_i G_i of a fluid particle's
    mixture pressure force, as wallsolid's constant fraction does: every exchange is one
    antisymmetric pair force, so the pair forces on all atoms sum to zero to 1e-12 of the sum
    of their magnitudes at the first step."""
    _, a = walled(tmp_path, "wall image")
    scale = sum(np.abs(a[k]).sum() for k in ("fx", "fy", "fz"))
    for k in ("fx", "fy", "fz"):
        assert abs(a[k].sum()) < 1e-12 * scale, k


def test_wall_image_same_on_ranks(tmp_path):
    """Moving grains next to the walls, 40 steps, 1 and 3 ranks (each sweep forward-
    communicates the boundary particles' weights and the fluid's fields to the ghosts; 2
    ranks are in the newton-off check below): the same to round-off."""
    _, a = walled(tmp_path / "np1", "wall image", "run 40")
    _, b = walled(tmp_path / "npn", "wall image", "run 40", 3)
    assert_same_run(a, b)
    np.testing.assert_allclose(a["d_demsph_eps"], b["d_demsph_eps"], rtol=0, atol=1e-12)
    # and the option changes the run (the scene has walls and grains next to them)
    _, c = walled(tmp_path / "ext", "", "run 40")
    assert np.abs(c["d_demsph_eps"] - a["d_demsph_eps"]).max() > 1e-3


def test_wall_image_newton_off_gives_the_newton_on_forces(tmp_path):
    """newton off: 1, 2 and 3 ranks give the newton on forces to round-off."""
    check_newton_off(tmp_path, "wall image")


def test_restart_keeps_wall_image(tmp_path, monkeypatch):
    """write_restart / read_restart in the middle of a run: wall image is part of the pair's
    restart settings and the boundary particles' lattice volumes d_demsph_bvol are per-atom
    data of its fix property/atom (the sweeps themselves start afresh at every evaluation),
    so the continued run equals the uninterrupted one to 1e-12.  The volumes are set to
    3.36e-9 instead of m_b / rho0 = 3.375e-9, so a lost value would show (checked below:
    the run differs from one with the fallback)."""
    _, ref = walled(tmp_path, "wall image",
                    "set type 3 d_demsph_bvol 3.36e-9\nrun 20\nwrite_restart mid.restart\nrun 20")
    out = continue_walled(tmp_path, monkeypatch, steps=20)
    for k in ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "d_demsph_eps"):
        np.testing.assert_allclose(out[k], ref[k], rtol=0, atol=1e-12 * max(np.abs(ref[k]).max(), 1e-30))
    _, fb = walled(tmp_path / "fallback", "wall image", "run 40")
    assert np.abs(fb["fz"] - ref["fz"]).max() > 1e-6 * np.abs(ref["fz"]).max()


def test_random_bed_in_a_cylinder_at_rest_with_wall_image():
    """tests/test_sph_rest.py's random bed (seed 1, nominal porosity 0.45, 1877 spheres) in a
    vertical cylinder of boundary particles (radius 8 mm, plates below and above; gravity, c0
    3 m/s, so the hydrostatic density varies by 4.6 % over the column), 150 damped + 100
    steps, with wall image: the fluid rests hydrostatically and the grains get Archimedes'
    force.  Measured 25 Dec 2026: slabs 0.998-1.007, total 1.0043, the grains within 1.5 D of
    the curved wall 1.0040 and a radial force of +0.018 % of their Archimedes force (wallsolid
    0.607: 1.7 %, plain -0.4 %, over 600 + 400 steps; with image over 600 + 400 steps
    -0.012 %), gradients 1.0049 / 1.0007, kinetic energy 2.8e-12 -> 9.8e-13 J.  Asserted:
    the bounds of the plain test with the radial force below 0.5 %.  The
    boundary particles' image weight uses their lattice volume VOL of set_sph ... boundary
    VOL (d_demsph_bvol): with m_b / rho0 instead, whose hydrostatic masses rho_f(z) VOL are
    4.6 % heavier at the base, the near-wall fluid's volumes no longer tile the space and the
    grains there got 1.6-1.9 times Archimedes' force (measured before the fix; this test
    fails then)."""
    import sph_rest
    from test_sph_rest import check_bed_in_a_cylinder
    check_bed_in_a_cylinder(sph_rest.bed(seed=1, eps=0.45, n1=150, n2=100, every=50, free=False,
                                         R=8e-3, extra="wall image"), radial=0.005)


def test_wall_image_with_a_massless_boundary_particle_is_an_error(tmp_path, monkeypatch):
    """A boundary particle without mass would silently be no wall (volume m_b / rho_b = 0 in
    every sum, no wall solid, and weight 0 where its lattice volume falls back to m_b /
    rho0).  The mass is zeroed through the Python API (set refuses 0); the next run stops
    with an error that names the atom."""
    from test_sph_porosity_normalized import D, WALLED
    monkeypatch.chdir(tmp_path)
    L = new_lammps()
    try:
        L.commands_string(WALLED.format(D=D, por="wall image", more="").split("write_dump")[0])
        nlocal = L.extract_global("nlocal")
        rmass = L.numpy.extract_atom("rmass")
        typ = L.numpy.extract_atom("type")[:nlocal]
        tag = L.numpy.extract_atom("id")[:nlocal]
        b = int(np.flatnonzero(typ == 3)[0])
        rmass[b] = 0.0
        with pytest.raises(Exception) as err:
            L.command("run 1")
        assert f"boundary atom {int(tag[b])} has mass 0" in str(err.value)
    finally:
        L.close()


def test_set_sph_keeps_the_lattice_volume_for_a_later_wall_image(tmp_path):
    """set_sph ... boundary VOL stores VOL in d_demsph_bvol whatever the pair's wall mode, so
    a scene saturated with wall extrapolate and switched to wall image afterwards (or
    restarted with it) has its boundary particles' lattice volumes: d_demsph_bvol = dx^3 on
    every boundary particle and 0 on the fluid, and the switched pair runs.  Then, with hydrostatic-like boundary masses (growing with depth) and
    d_demsph_bvol cleared, the fallback m_b / rho0 would be wrong: the run stops at its first
    step with an error naming the count and the mass range."""
    inp, _, dx, _ = column_input("extrapolate")
    log = tmp_path / "log.lammps"
    L_ = new_lammps(str(log))
    try:
        L_.commands_string(inp)
        n = L_.extract_global("nlocal")
        t = np.array(L_.numpy.extract_atom("type")[:n])
        bv = np.array(L_.numpy.extract_atom("d_demsph_bvol")[:n])
        assert (t == 2).sum() > 0
        np.testing.assert_allclose(bv[t == 2], dx**3, rtol=1e-12)
        assert np.all(bv[t == 1] == 0.0)
        # the pair re-issued with wall image (hybrid/overlay: its coefficients again)
        lines = inp.splitlines()
        k = next(i for i, ln in enumerate(lines) if ln.startswith("pair_style hybrid/overlay"))
        assert "wall extrapolate" in lines[k]
        L_.command(lines[k].replace("wall extrapolate", "wall image"))
        for ln in lines[k + 1:]:
            if ln.startswith("pair_coeff"):
                L_.command(ln)
        L_.command("run 1")
        assert "no lattice volume" not in log.read_text()
        L_.command("set type 2 d_demsph_bvol 0.0")
        L_.command(f"variable mb atom {1000 * dx**3}*(1-2*z)")
        L_.command("set type 2 mass v_mb")
        L_.command("run 0")    # a run 0 (as set_sph's evaluations) is let through
        with pytest.raises(Exception) as err:
            L_.command("run 1")
        assert f"{(t == 2).sum()} boundary particles have no lattice volume d_demsph_bvol" in str(err.value)
    finally:
        L_.close()


@pytest.mark.parametrize("wall, where", [("extrapolate", "set_sph"), ("image", "Pair sph/porous wall image")])
def test_a_bvol_of_the_wrong_kind_is_an_error(wall, where):
    """d_demsph_bvol is found by name: a user's i_demsph_bvol (an integer vector) would be
    written through as doubles by set_sph and read as doubles by the pair.  Both stop with an
    error that names the property (set_sph in any wall mode, the pair's init with wall
    image)."""
    inp, _, _, _ = column_input(wall)
    k = inp.index("set_sph")
    inp = inp[:k] + "fix ibv all property/atom i_demsph_bvol\n" + inp[k:]
    L_ = new_lammps()
    try:
        with pytest.raises(Exception) as err:
            L_.commands_string(inp)
        assert where in str(err.value) and "demsph_bvol" in str(err.value), str(err.value)
    finally:
        L_.close()
