"""pair sph/porous *porosity normalized*: each grain's volume spread over the fluid particles
in its reach with weights that sum to one (eps_f = 1 - sum_k V_k W_kf / A_k, A_k = sum_f
V_f W_kf), so that a wall, which holds no grains, no longer counts as pore space in the
kernel of the fluid next to it (doc/pair_sph_porous.rst, "Porosity next to walls": an
experimental option, unstable in the undrained triaxial shear; these tests check what it
promises: the solid volume, the porosity at a wall, momentum, ranks, newton, restart; its bad
value is in test_sph_porous.py's BAD).

Scene: spheres D = 2.4 mm on a simple cubic lattice of spacing 3 mm (porosity 1 - pi D^3 /
(6 s^3) = 0.7319), the bottom layer touching a wall of boundary particles; fluid dx = 1.5 mm,
h = 4.5 mm (h/s = 1.5: the kernel sum over the lattice is uniform to 0.3 % in the bulk),
walls 2h thick below z = 0 and above z = 18 mm, periodic in x and y."""
import numpy as np
import pytest

from conftest import assert_same_run, new_lammps, read_dump, run_lmp

D = 2.4e-3
S = 3.0e-3
TRUE_EPS = 1 - np.pi * D**3 / (6 * S**3)

WALLED = """
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
region box block 0 0.018 0 0.018 -0.009 0.027
create_box 3 box
region fl block INF INF INF INF 0 0.018
region wb block INF INF INF INF -0.009 0
region wt block INF INF INF INF 0.018 0.027
lattice sc 1.5e-3 origin 0.5 0.5 0.5
create_atoms 1 region fl
create_atoms 3 region wb
create_atoms 3 region wt
lattice sc 3.0e-3 origin 0.5 0.5 0.4
create_atoms 2 region fl
reset_atoms id sort yes
set type 1 diameter 1e-4
set type 3 diameter 1e-4
set type 1 mass 3.375e-6
set type 3 mass 3.375e-6
set type 2 diameter {D}
set type 2 density 2650
variable ux atom 0.05*sin(id*12.9898)*(type==2)
variable uy atom 0.05*sin(id*78.233)*(type==2)
variable uz atom 0.05*sin(id*37.719)*(type==2)
velocity all set v_ux v_uy v_uz
pair_style sph/porous h 4.5e-3 rho0 1000 c0 10 mu 1e-3 property none wall extrapolate {por}
pair_coeff * * fluid solid boundary
neighbor 0.3e-3 bin
group mob type 1 2
fix nve mob nve
timestep 1e-5
run 0
write_dump all custom start.dump id type x y z mass d_demsph_rhobar d_demsph_eps modify sort id format float %.17g
{more}
write_dump all custom final.dump id type x y z vx vy vz fx fy fz d_demsph_pf d_demsph_eps modify sort id format float %.17g
"""


def walled(tmp_path, por, more="", nprocs=1):
    tmp_path.mkdir(parents=True, exist_ok=True)
    run_lmp(WALLED.format(D=D, por=por, more=more), tmp_path, nprocs)
    return read_dump(tmp_path / "start.dump"), read_dump(tmp_path / "final.dump")


def layers(d):
    f = d["type"] == 1
    e, z = d["d_demsph_eps"][f], d["z"][f]
    return np.array([e[(z > lo) & (z < lo + 1.5e-3)].mean() for lo in np.arange(0, 9e-3, 1.5e-3)])


def test_normalized_porosity_keeps_the_solid_volume_and_the_bed_porosity_at_a_wall(tmp_path):
    """The fluid's porosity field holds the grains' volume, sum_f V_f (1 - eps_f) = sum_k V_k,
    to round-off with *porosity normalized* (the weights V_f W_kf / A_k sum to one for every
    grain); *plain* loses the part of each kernel that reaches into the wall (measured 9.6 %
    of the solid volume in this scene).  Next to the wall, the layer-averaged porosity of the
    fluid (layers 1.5 mm thick from the wall to 2h) against the lattice's 0.7319: plain
    0.8172 / 0.7655 / 0.7397 / 0.7327 / 0.7318 / 0.7320 (the wall counted as pore space, up
    to 11.7 % off), normalized 0.7578 / 0.7087 / 0.7013 / 0.7141 / 0.7257 / 0.7304 (up to
    4.2 % off: the solid is kept but redistributed within the reach 2h of the grains next to
    the wall; this box has no bulk beyond that reach)."""
    out = {}
    for por in ("plain", "normalized"):
        d, _ = walled(tmp_path / por, f"porosity {por}")
        f, g = d["type"] == 1, d["type"] == 2
        V = d["mass"][f] / d["d_demsph_rhobar"][f]
        solid = np.sum(V * (1 - d["d_demsph_eps"][f])) / (np.pi * D**3 / 6 * g.sum())
        out[por] = (solid, layers(d))
        print(por, solid, out[por][1].round(4).tolist())
    solid, lay = out["normalized"]
    assert solid == pytest.approx(1.0, rel=1e-12, abs=0)
    assert np.abs(lay / TRUE_EPS - 1).max() < 0.06
    solid_p, lay_p = out["plain"]
    assert solid_p < 0.95
    assert np.abs(lay_p / TRUE_EPS - 1).max() > 0.09


def test_default_is_plain(tmp_path):
    """No *porosity* keyword: the plain kernel sum (the figures of the other tests)."""
    d0, _ = walled(tmp_path / "default", "")
    d1, _ = walled(tmp_path / "plain", "porosity plain")
    np.testing.assert_array_equal(d0["d_demsph_eps"], d1["d_demsph_eps"])


@pytest.mark.parametrize("nprocs", [2, 3])
def test_normalized_porosity_same_on_ranks(tmp_path, nprocs):
    """Moving grains next to the walls, 100 steps, on 1 and N ranks (the grains' 1/A_k and the
    fluid volumes are forward-communicated to the ghosts): the same to round-off.  Measured
    (2 and 3 ranks): positions 2e-17 m, forces 3.4e-12 of the largest, pressures 1.2e-9 Pa,
    porosities 1.1e-15."""
    _, a = walled(tmp_path / "np1", "porosity normalized", "run 100")
    _, b = walled(tmp_path / "npn", "porosity normalized", "run 100", nprocs)
    assert_same_run(a, b)
    np.testing.assert_allclose(a["d_demsph_eps"], b["d_demsph_eps"], rtol=0, atol=1e-12)


def continue_walled(tmp_path, monkeypatch, steps=50):
    """The walled scene continued from tmp_path/mid.restart (written by walled(..., "run 50
    write_restart mid.restart run 50")) for STEPS steps; its final dump."""
    monkeypatch.chdir(tmp_path)
    L = new_lammps()
    try:
        L.commands_string(f"""
read_restart mid.restart
neighbor 0.3e-3 bin
group mob type 1 2
fix nve mob nve
timestep 1e-5
run {steps}
write_dump all custom cont.dump id type x y z vx vy vz fx fy fz d_demsph_pf d_demsph_eps modify sort id format float %.17g
""")
    finally:
        L.close()
    return read_dump(tmp_path / "cont.dump")


def test_restart_keeps_porosity_normalized(tmp_path, monkeypatch):
    """write_restart / read_restart in the middle of a run with *porosity normalized*: the
    continued run equals the uninterrupted one to 1e-12 (with the default plain restored
    instead the forces differ at the first step: checked below)."""
    _, ref = walled(tmp_path, "porosity normalized", "run 50\nwrite_restart mid.restart\nrun 50")
    _, plain = walled(tmp_path / "plain", "porosity plain", "run 100")
    out = continue_walled(tmp_path, monkeypatch)
    for k in ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"):
        np.testing.assert_allclose(out[k], ref[k], rtol=0, atol=1e-12 * max(np.abs(ref[k]).max(), 1e-30))
    assert np.abs(plain["fz"] - ref["fz"]).max() > 1e-3 * np.abs(ref["fz"]).max()


def test_normalized_porosity_conserves_momentum_in_a_periodic_fluid(tmp_path):
    """The MOMENTUM scene of test_sph_porous.py (moving grains in a periodic fluid, no walls)
    with *porosity normalized*: every grain-particle exchange V_k W_kf V_f G_f / A_k is still
    one antisymmetric pair force, so the total momentum stays at its initial value to
    round-off (1e-12 of the momentum scale), and the porosity field holds the grains' volume
    to round-off at the end of the run."""
    from conftest import parse_thermo
    from test_sph_porous import MOMENTUM
    src = MOMENTUM.replace("pback 1000 property none", "pback 1000 property none porosity normalized")
    assert "porosity normalized" in src
    src = src.replace("d_demsph_pf d_demsph_eps modify", "d_demsph_pf d_demsph_eps mass d_demsph_rhobar type modify")
    rows = parse_thermo(run_lmp(src, tmp_path, 1))
    P = np.array([[r["v_px"], r["v_py"], r["v_pz"]] for r in rows])
    ke = np.array([r["KinEng"] for r in rows])
    scale = np.sqrt(2 * ke[0] * 1e-6 * 1728)
    assert np.abs(P - P[0]).max() < 1e-12 * scale
    d = read_dump(tmp_path / "final.dump")
    f, g = d["type"] == 1, d["type"] == 2
    V = d["mass"][f] / d["d_demsph_rhobar"][f]
    solid = np.sum(V * (1 - d["d_demsph_eps"][f])) / (np.pi * 1.5e-3**3 / 6 * g.sum())
    assert solid == pytest.approx(1.0, rel=1e-12, abs=0)


def test_normalized_porosity_newton_off_gives_the_newton_on_forces(tmp_path):
    """With newton_pair off each rank adds the reactions of its ghost grains itself (pass 2b,
    with the ghosts' 1/A_k): the walled scene, 10 steps, newton off on 1, 2, 3 ranks against
    newton on, 1 rank: the same forces to round-off."""
    check_newton_off(tmp_path, "porosity normalized")


def check_newton_off(tmp_path, por, ranks=(1, 2, 3)):
    """The walled scene with the pair keywords POR, 10 steps, newton off on each rank count
    against newton on, 1 rank: the same forces to round-off (1e-9 of the largest)."""
    _, ref = walled(tmp_path / "ref", por, "run 10")
    for np_ in ranks:
        src = "newton off\n" + WALLED.format(D=D, por=por, more="run 10")
        wd = tmp_path / f"n{np_}off"
        wd.mkdir()
        run_lmp(src, wd, np_)
        out = read_dump(wd / "final.dump")
        for k in ("fx", "fy", "fz"):
            np.testing.assert_allclose(out[k], ref[k], rtol=0, atol=1e-9 * np.abs(ref[k]).max(),
                                       err_msg=f"{k}, {np_} ranks, newton off, {por}")
