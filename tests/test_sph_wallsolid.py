"""pair sph/porous *wallsolid PHI*: the boundary particles' volumes count as solid with the
fraction PHI in the fluid's porosity, eps_i = 1 - sum_k V_k W_ik - PHI sum_b (m_b / rho0) W_ib,
and that wall solid takes its share PHI (m_b / rho0) W_ib V_i G_i of the mixture pressure
force of fluid particle i, as a grain does (doc/pair_sph_porous.rst, "Porosity next to walls").
With PHI = 1 - n (the packing continued into the wall) the fluid next to a wall sees the
packing's porosity instead of counting the kernel's reach into the wall as pore space.

The walled lattice scene is test_sph_porosity_normalized.py's (spheres D = 2.4 mm on a simple
cubic lattice of spacing 3 mm, porosity 0.7319, the bottom layer touching a wall of boundary
particles, fluid dx = 1.5 mm, h = 4.5 mm, walls 2h thick, periodic in x and y, boundary
masses rho0 dx^3, so m_b / rho0 is the lattice volume dx^3)."""
import numpy as np
import pytest

from conftest import assert_same_run, new_lammps
from test_sph_porosity_normalized import TRUE_EPS, WALLED, D, check_newton_off, continue_walled, layers, walled

PHI = f"{1 - TRUE_EPS:.10f}"


def test_wallsolid_gives_the_lattice_porosity_next_to_the_wall(tmp_path):
    """Layer-averaged porosity of the fluid (layers 1.5 mm thick from the wall up to 2h)
    against the lattice's 0.7319, measured: plain 0.8172 / 0.7655 / 0.7397 / 0.7327 /
    0.7318 / 0.7320 (the wall counted as pore space: 11.7 % off next to it), wallsolid 1 - n
    0.7167 / 0.7203 / 0.7259 / 0.7304 / 0.7317 / 0.7320 (2.1 % off: the lattice's first
    layer touches the wall, so the grains next to it are denser than the wall's uniform
    continuation).  Fails if the wall solid were not counted (plain) or counted with the wrong
    volume (PHI m_b instead of PHI m_b / rho0 gives eps < 0, clamped to epsmin)."""
    d0, _ = walled(tmp_path / "plain", "porosity plain")
    d1, _ = walled(tmp_path / "ws", f"wallsolid {PHI}")
    l0, l1 = layers(d0), layers(d1)
    print("plain", l0.round(4).tolist(), "wallsolid", l1.round(4).tolist())
    assert np.abs(l1 / TRUE_EPS - 1).max() < 0.03
    assert np.abs(l0 / TRUE_EPS - 1).max() > 0.09


def test_wallsolid_forces_sum_to_zero(tmp_path):
    """Every exchange is one antisymmetric pair force (the wall solid's share goes to the
    boundary particle, its reaction to the fluid particle): the pair forces on all atoms sum
    to zero to round-off at the first step (1e-12 of the sum of their magnitudes over all
    components), and the
    boundary particles' total differs from the plain run's by the wall solid's share (so the
    test fails if the share were applied to the fluid alone)."""
    _, a = walled(tmp_path / "ws", f"wallsolid {PHI}")
    _, p = walled(tmp_path / "plain", "porosity plain")
    scale = sum(np.abs(a[k]).sum() for k in ("fx", "fy", "fz"))
    for k in ("fx", "fy", "fz"):
        assert abs(a[k].sum()) < 1e-12 * scale, k
    b = a["type"] == 3
    assert abs(a["fz"][b].sum() - p["fz"][b].sum()) > 1e-3 * np.abs(p["fz"][b]).sum()


@pytest.mark.parametrize("nprocs", [2, 3])
def test_wallsolid_same_on_ranks(tmp_path, nprocs):
    """Moving grains next to the walls, 100 steps, 1 and N ranks (the wall share uses the
    ghosts' gradients, forward-communicated): the same to round-off."""
    _, a = walled(tmp_path / "np1", f"wallsolid {PHI}", "run 100")
    _, b = walled(tmp_path / "npn", f"wallsolid {PHI}", "run 100", nprocs)
    assert_same_run(a, b)
    np.testing.assert_allclose(a["d_demsph_eps"], b["d_demsph_eps"], rtol=0, atol=1e-12)


def test_wallsolid_newton_off_gives_the_newton_on_forces(tmp_path):
    """newton off (each rank applies a fluid-boundary pair's forces to its own atoms only):
    1, 2 and 3 ranks give the newton on forces to round-off."""
    check_newton_off(tmp_path, f"wallsolid {PHI}")


def test_restart_keeps_wallsolid(tmp_path, monkeypatch):
    """write_restart / read_restart in the middle of a run: the wallsolid value is part of the
    pair's restart settings, so the continued run equals the uninterrupted one to 1e-12."""
    _, ref = walled(tmp_path, f"wallsolid {PHI}", "run 50\nwrite_restart mid.restart\nrun 50")
    out = continue_walled(tmp_path, monkeypatch)
    for k in ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "d_demsph_eps"):
        np.testing.assert_allclose(out[k], ref[k], rtol=0, atol=1e-12 * max(np.abs(ref[k]).max(), 1e-30))


def test_wallsolid_default_is_zero(tmp_path):
    """wallsolid 0 is the plain porosity, bit for bit (a scene without it pays nothing)."""
    _, a = walled(tmp_path / "zero", "wallsolid 0", "run 20")
    _, b = walled(tmp_path / "none", "", "run 20")
    for k in ("x", "fx", "fy", "fz", "d_demsph_pf", "d_demsph_eps"):
        np.testing.assert_array_equal(a[k], b[k])


def test_random_bed_in_a_cylinder_at_rest_with_wallsolid():
    """tests/test_sph_rest.py's random bed (seed 1, nominal porosity 0.45) in a vertical
    cylinder of boundary particles (radius 8 mm, plates below and above), with wallsolid
    0.607 = 1 - n (n = 0.393, the bed's porosity as built): the fluid still rests
    hydrostatically (the fluid keeps eps V G, its porosity and its mass agree), the grains
    get Archimedes' force (their share comes from fluid and boundary particles as with
    plain), and the kinetic energy decays.  Measured: slabs 0.983-1.009, total 1.0001, the
    grains within 1.5 D of the curved wall 0.9991 of Archimedes, gradients 1.0023 / 1.0024,
    kinetic energy 2.1e-13 -> 9.6e-14 J, all within the plain test's bounds; but those
    grains get a radial (outward) force of 1.7 % of their Archimedes force (1.5 % with
    wallsolid 0.55; plain -0.4 %), above the plain test's 1 %: asserted below 2.5 % (a
    known cost of the option next to a curved staircase wall, doc/pair_sph_porous.rst)."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    import sph_rest
    from test_sph_rest import check_bed_in_a_cylinder
    check_bed_in_a_cylinder(sph_rest.bed(seed=1, eps=0.45, n1=600, n2=400, free=False, R=8e-3,
                                         extra="wallsolid 0.607"), radial=0.025)


# the bad values of wallsolid are in test_sph_porous.py's BAD


def test_wallsolid_with_a_massless_boundary_particle_is_an_error(tmp_path, monkeypatch):
    """The wall's solid is PHI m_b / rho0: a boundary particle without mass would silently
    carry none.  LAMMPS's set and read_data refuse a zero mass, so the mass is zeroed through
    the Python API; the next run stops with an error that names the atom.  A run 0 does not
    (set_sph evaluates the fields before it gives the boundary particles their masses)."""
    monkeypatch.chdir(tmp_path)
    L = new_lammps()
    try:
        L.commands_string(WALLED.format(D=D, por=f"wallsolid {PHI}", more="").split("write_dump")[0])
        nlocal = L.extract_global("nlocal")
        rmass = L.numpy.extract_atom("rmass")
        typ = L.numpy.extract_atom("type")
        tag = L.numpy.extract_atom("id")
        k = [i for i in range(nlocal) if typ[i] == 3][0]
        rmass[k] = 0.0
        L.command("run 0 post no")
        with pytest.raises(Exception, match=f"boundary atom {tag[k]} has mass 0"):
            L.command("run 1")
    finally:
        L.close()
