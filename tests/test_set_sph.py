"""set_sph saturate (doc/set_sph.rst): the saturated start of a pore fluid.

Scene: fixed spheres (D = 1.5 mm) at random positions in the lower 12 mm of a periodic
8 x 8 x 24 mm column, fluid on a 2 mm lattice, h = 4 mm, walls 2h thick (wall extrapolate).
After set_sph the pair's superficial density of every fluid particle must equal
eps_i rho_f(z_i), with rho_f the hydrostatic Tait density rho^6 = rho0^6 + 6 rho0^7 g (H - z)/(7 B)
(rho(H) = rho0, B = rho0 c0^2 / 7), and every boundary particle's mass rho_f(z) dx^3.
"""
import numpy as np
import pytest

from conftest import read_dump, run_lmp

G, RHO0, C0, H, DX = 9.81, 1000.0, 3.0, 24e-3, 2e-3

SCENE = r"""
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
region box block 0 8e-3 0 8e-3 -8.6e-3 32.6e-3 units box
create_box 3 box
lattice sc 2e-3 origin 0.5 0.5 0.5
region fl block 0 8e-3 0 8e-3 0 24e-3 units box
region wb block 0 8e-3 0 8e-3 -8.1e-3 0 units box
region wt block 0 8e-3 0 8e-3 24e-3 32.1e-3 units box
create_atoms 1 region fl
create_atoms 2 region wb
create_atoms 2 region wt
set group all diameter 1e-4
set group all mass 8e-6
region gr block 0 8e-3 0 8e-3 0.75e-3 11.25e-3 units box
create_atoms 3 random 220 7 gr
set type 3 diameter 1.5e-3
set type 3 density 2650
group fluid type 1
pair_style sph/porous h 4e-3 rho0 1000 c0 3 mu 0.05 wall extrapolate gravity 0 0 -9.81 property none pback auto
pair_coeff * * fluid boundary solid
neighbor 4e-4 bin
"""


def tait_rho(z):
    B = C0 * C0 * RHO0 / 7.0
    return (RHO0**6 + 6.0 * RHO0**7 * G * (H - z) / (7.0 * B)) ** (1.0 / 6.0)


def saturate(tmp_path, cmd, nprocs=1):
    inp = SCENE + cmd + """
dump d all custom 1 out.dump id type z mass d_demsph_rhobar d_demsph_eps
dump_modify d sort id format float %.16g
run 0
"""
    log = run_lmp(inp, tmp_path, nprocs)
    return read_dump(tmp_path / "out.dump"), log


@pytest.mark.parametrize("nprocs", [1, 2])
def test_hydrostatic_saturation_of_a_random_bed(tmp_path, nprocs):
    """Every fluid particle: rhobar / (eps rho_f(z)) = 1 within 1e-12 (measured: 2e-16 after 2
    updates, one being exact since sigma does not depend on the masses); boundary masses
    rho_f(z) dx^3 to 1e-14; the same masses on 1 and 2 ranks.  Fails with the linearised
    density rho0 (1 + rho0 g (H - z)/B)^(1/7) (the bench's former recipe): 2.8e-4."""
    d, log = saturate(tmp_path, f"set_sph all saturate hydrostatic 0 0 {H} boundary $(2e-3^3)\n",
                      nprocs)
    assert "fluid particles saturated" in log
    fl, bd = d["type"] == 1, d["type"] == 2
    ratio = d["d_demsph_rhobar"][fl] / (d["d_demsph_eps"][fl] * tait_rho(d["z"][fl]))
    assert d["d_demsph_eps"][fl].min() < 0.6          # the bed is in the scene
    assert np.abs(ratio - 1).max() < 1e-12
    mb = tait_rho(d["z"][bd]) * DX**3
    assert np.abs(d["mass"][bd] / mb - 1).max() < 1e-14
    np.save(tmp_path.parent / f"set_sph_mass_{nprocs}.npy", d["mass"])
    if nprocs == 2:
        m1 = tmp_path.parent / "set_sph_mass_1.npy"
        if m1.exists():
            assert np.abs(np.load(m1) / d["mass"] - 1).max() < 1e-13


def test_uniform_density_and_no_boundary(tmp_path):
    """density RHO without hydrostatic: rhobar = eps RHO at every fluid particle; a group of
    fluid particles leaves the boundary masses alone; a group with boundary particles and no
    boundary VOL is an ERROR (their volume would be wrong silently)."""
    d, log = saturate(tmp_path, "set_sph fluid saturate density 1010\n")
    fl, bd = d["type"] == 1, d["type"] == 2
    assert np.abs(d["d_demsph_rhobar"][fl] / (1010 * d["d_demsph_eps"][fl]) - 1).max() < 1e-12
    assert np.all(d["mass"][bd] == 8e-6)
    with pytest.raises(RuntimeError, match="holds 128 boundary particles: give boundary VOL"):
        saturate(tmp_path, "set_sph all saturate density 1010\n")


@pytest.mark.parametrize("cmd,msg", [
    ("set_sph all saturate hydrostatic 0 0 0.024 gravity 0 0 -9.81 density -1", "density -1"),
    ("set_sph all fill", "mode fill"),
    ("set_sph all saturate foo 1", "keyword foo"),
    ("set_sph all saturate iterate 0", "iterate 0"),
    ("set_sph all saturate boundary 0", "boundary volume 0"),
    ("set_sph nobody saturate", "group ID nobody"),
    ("set_sph all saturate gravity 0 0 -9.81", "needs the keyword hydrostatic"),
    ("group g3 type 3\nset_sph g3 saturate", "no fluid particles"),
])
def test_bad_input(tmp_path, cmd, msg):
    with pytest.raises(RuntimeError, match=msg):
        saturate(tmp_path, cmd + "\n")


def test_needs_the_pair(tmp_path):
    inp = SCENE.split("pair_style")[0] + "pair_style zero 1e-3\npair_coeff * *\nset_sph all saturate\n"
    with pytest.raises(RuntimeError, match="needs pair_style sph/porous"):
        run_lmp(inp, tmp_path)
