"""pair sph/porous (issue 3, in development): porosity from the grains, exact momentum
exchange between the phases, MPI invariance, bad input.  The hydrostatic and Poiseuille
validations are still open (see the issue)."""
import numpy as np
import pytest

from conftest import assert_same_run, new_lammps, read_dump, run_lmp, union_volume

H = 2.0e-3          # smoothing length (support 2h = 4 mm)
RHO0 = 1000.0


def lattice_porosity(L, spacing, D, clump=False, probes=((3.1e-3, 2.7e-3, 4.3e-3),)):
    """Grains on a periodic simple cubic lattice, fluid probe particles inside; run 0."""
    n = 8
    box = n * spacing
    L.commands_string(f"""
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
fix cl all property/atom d2_clump 4 ghost yes
region box block 0 {box} 0 {box} 0 {box}
create_box 2 box
lattice sc {spacing}
create_atoms 2 box
""")
    if clump:
        L.command(f"set_clump all diameter {D} overlap 0.8 axis random 5 density 2650")
    else:
        L.command(f"set_clump all diameter {D} single density 2650")
    for k, p in enumerate(probes):
        L.command(f"create_atoms 1 single {p[0]} {p[1]} {p[2]} units box")
    L.commands_string(f"""
set type 1 diameter 1e-4
set type 1 mass 1e-6
pair_style sph/porous h {H} rho0 {RHO0} c0 10 mu 1e-3
pair_coeff * * fluid solid
run 0
""")
    t = L.numpy.extract_atom("type")
    eps = L.numpy.extract_atom("d_demsph_eps")
    return eps[t == 1].copy(), box


@pytest.mark.parametrize("probe", [(3.1e-3, 2.7e-3, 4.3e-3), (5.0e-3, 5.0e-3, 5.0e-3),
                                   (2.33e-3, 6.1e-3, 0.7e-3)])
def test_porosity_of_sphere_lattice(probe):
    """eps = 1 - sum_k V_k W(x - x_k) (eq. 21) for spheres of D = 1.2 mm on a lattice of
    spacing s = 1.33 mm: the true porosity is 1 - pi D^3 / (6 s^3) = 0.615.  With h / s = 1.5
    the kernel sum over a lattice is 1 to 0.3 % (see the kernel tests), so eps is within 1 %
    anywhere in the bed (there are no edges: the box is periodic)."""
    s, D = 1.33e-3, 1.2e-3
    L = new_lammps()
    try:
        eps, _ = lattice_porosity(L, s, D, probes=(probe,))
    finally:
        L.close()
    expected = 1 - np.pi * D**3 / (6 * s**3)
    assert eps[0] == pytest.approx(expected, rel=0.01)


def test_porosity_of_clump_lattice_uses_union_volume():
    """Clumps (80 %, D = 1.0 mm spheres) on the same lattice: the solid volume per cell is the
    union volume (doc/model.rst, section 1), not the volume of two spheres."""
    s, D = 1.33e-3, 1.0e-3
    L = new_lammps()
    try:
        eps, _ = lattice_porosity(L, s, D, clump=True)
    finally:
        L.close()
    a = 0.5 * (1 - 0.8) * D
    expected = 1 - union_volume(D / 2, a) / s**3
    wrong = 1 - 2 * (np.pi * D**3 / 6) / s**3
    assert eps[0] == pytest.approx(expected, rel=0.01)
    assert abs(eps[0] - wrong) > 0.05


MOMENTUM = """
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
variable ux atom 0.05*sin(id*12.9898)
variable uy atom 0.05*sin(id*78.233)
variable uz atom 0.05*sin(id*37.719)
velocity all set v_ux v_uy v_uz
pair_style sph/porous h 1.5e-3 rho0 1000 c0 10 mu 1e-3 pback 1000 property none
pair_coeff * * fluid solid
neighbor 0.3e-3 bin
fix nve all nve
compute p all pair sph/porous
variable px equal mass(all)*vcm(all,x)
variable py equal mass(all)*vcm(all,y)
variable pz equal mass(all)*vcm(all,z)
thermo_style custom step v_px v_py v_pz ke
thermo_modify format float %.17g
thermo 50
timestep 1e-5
run 200
write_dump all custom final.dump id x y z vx vy vz fx fy fz d_demsph_pf d_demsph_eps modify sort id format float %.17g
"""


def test_total_momentum_of_fluid_and_grains_is_conserved(tmp_path):
    """No gravity, no walls, moving grains in a periodic fluid: every fluid-fluid and
    fluid-grain force is one half of an exactly antisymmetric pair (the grain's pressure force
    -V grad p is the reaction of the fluid's p grad(eps) term), so the total momentum of
    fluid + grains stays at its initial value up to round-off."""
    from conftest import parse_thermo
    log = run_lmp(MOMENTUM, tmp_path, 1)
    rows = parse_thermo(log)
    P = np.array([[r["v_px"], r["v_py"], r["v_pz"]] for r in rows])
    ke = np.array([r["KinEng"] for r in rows])
    # momentum scale: sqrt(2 KE M_fluid) with M_fluid = 1728 particles x 1e-6 kg, i.e. the
    # magnitude of the total momentum if all kinetic energy moved the fluid one way
    scale = np.sqrt(2 * ke[0] * 1e-6 * 1728)
    assert np.abs(P - P[0]).max() < 1e-12 * scale
    assert abs(ke[-1] - ke[0]) > 1e-3 * ke[0], "forces must act (kinetic energy changes)"
    d = read_dump(tmp_path / "final.dump")
    assert d["d_demsph_eps"].min() < 0.97, "grains must lower the porosity somewhere"


@pytest.mark.parametrize("nprocs", [2, 4])
def test_ranks_give_same_result(tmp_path, nprocs):
    """Same input on 1 and N ranks: the fluid is not chaotic over 200 steps, so the results
    agree to round-off.  Measured (2 and 4 ranks): positions 2e-17 m, forces 5e-14 of the
    largest force, pressures 2e-13 relative; the tolerances are 1e-15 m, 1e-9 and 1e-10."""
    (tmp_path / "np1").mkdir()
    (tmp_path / "npn").mkdir()
    run_lmp(MOMENTUM, tmp_path / "np1", 1)
    run_lmp(MOMENTUM, tmp_path / "npn", nprocs)
    a = read_dump(tmp_path / "np1" / "final.dump")
    b = read_dump(tmp_path / "npn" / "final.dump")
    assert_same_run(a, b)


BASE = """
units si
atom_style sphere
region box block 0 0.01 0 0.01 0 0.01
create_box 2 box
create_atoms 1 single 0.005 0.005 0.005
"""

WS = "pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3 wall extrapolate "    # wallsolid cases
BAD = {
    "h <= 0": ("pair_style sph/porous h 0 rho0 1000 c0 10 mu 1e-3\n", "h 0: must be > 0"),
    "c0 <= 0": ("pair_style sph/porous h 1e-3 rho0 1000 c0 -1 mu 1e-3\n", "c0 -1: must be > 0"),
    "rho0 missing": ("pair_style sph/porous h 1e-3 c0 10 mu 1e-3\n", "missing rho0"),
    "mu negative": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu -1\n", "mu -1"),
    "porosity bad value": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3 porosity shepard\n",
                           "porosity shepard: must be normalized or plain"),
    "wallsolid 1": (WS + "wallsolid 1\n", "wallsolid 1: must be in [0,1)"),
    "wallsolid negative": (WS + "wallsolid -0.1\n", "wallsolid -0.1: must be in [0,1)"),
    "wallsolid with wall summation": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3 wallsolid 0.6\n",
                                      "wallsolid 0.6 requires wall extrapolate"),
    "wallsolid with porosity normalized": (WS + "porosity normalized wallsolid 0.6\n",
                                           "wallsolid 0.6 cannot be combined with porosity normalized"),
    "wallsolid no value": (WS + "wallsolid\n", "keyword wallsolid needs a value"),
    "wallsolid not a number": (WS + "wallsolid lots\n", "lots"),
    "wall bad value": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3 wall mirror\n",
                       "wall mirror: must be summation, extrapolate or image"),
    "wall image with wallsolid": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3 wall image wallsolid 0.5\n",
                                  "wallsolid 0.5 cannot be combined with wall image"),
    "wall image with porosity normalized": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3 wall image "
                                            "porosity normalized\n",
                                            "wall image cannot be combined with porosity normalized"),
    "unknown keyword": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3 gamma 7\n",
                        "Unknown pair_style sph/porous keyword gamma"),
    "bad role": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3\npair_coeff * * fluid water\n",
                 "role water for type 2"),
    "missing roles": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3\npair_coeff * * fluid\n",
                      "one role per atom type (2), got 1"),
    "no fluid type": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3\npair_coeff * * solid solid\nrun 0\n",
                      "no atom type has the role fluid"),
    "missing coefficients": ("pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3\nrun 0\n",
                             "pair coeffs are not set"),
    "time step too large": ("comm_modify vel yes\nset type 1 diameter 1e-4\n"
                            "pair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3 property none\n"
                            "pair_coeff * * fluid solid\nset type 1 mass 1e-6\ntimestep 1e-4\nrun 0\n",
                            "exceeds the stable limit 2.5e-05 of pair sph/porous (acoustic limit"),
}


@pytest.mark.parametrize("name", list(BAD))
def test_bad_input(name):
    text, expected = BAD[name]
    L = new_lammps()
    try:
        with pytest.raises(Exception) as err:
            L.commands_string(BASE + text)
        assert expected in str(err.value), f"{name}: got {err.value}"
    finally:
        L.close()


def test_wrong_atom_style():
    L = new_lammps()
    try:
        with pytest.raises(Exception) as err:
            L.commands_string(BASE.replace("atom_style sphere", "atom_style atomic") +
                              "mass * 1.0\npair_style sph/porous h 1e-3 rho0 1000 c0 10 mu 1e-3\n"
                              "pair_coeff * * fluid solid\nrun 0\n")
        assert "requires atom attributes rmass and radius" in str(err.value)
    finally:
        L.close()


def test_restart_continues_identically(tmp_path):
    """write_restart after 100 steps, then 100 more, equals read_restart + 100 steps: the
    style's settings and roles come from the restart file, the per-atom fields are recomputed
    from the positions at setup (summation density), so nothing else must be carried."""
    full = MOMENTUM.replace("run 200\n", "run 100\nwrite_restart mid.restart\nrun 100\n")
    run_lmp(full, tmp_path, 1)
    ref = read_dump(tmp_path / "final.dump")
    cont = """
read_restart mid.restart
neighbor 0.3e-3 bin
fix nve all nve
timestep 1e-5
run 100
write_dump all custom cont.dump id x y z vx vy vz fx fy fz d_demsph_pf d_demsph_eps modify sort id format float %.17g
"""
    run_lmp(cont, tmp_path, 1)
    out = read_dump(tmp_path / "cont.dump")
    for k in ("x", "y", "z", "vx", "vy", "vz"):
        np.testing.assert_allclose(out[k], ref[k], rtol=0, atol=1e-14 * max(np.abs(ref[k]).max(), 1e-30))
    np.testing.assert_allclose(out["d_demsph_pf"], ref["d_demsph_pf"], rtol=1e-10, atol=1e-8)


def test_restart_keeps_alpha_and_the_other_settings(tmp_path, monkeypatch):
    """Settings away from their defaults (alpha 0.37, lambda 0.2, viscosity all, pback 777,
    epsmin 0.2) survive write_restart / read_restart: read back through extract(), and the
    continued run equals the uninterrupted one (with the defaults restored instead, alpha 1
    and pback B = rho0 c0^2/7, the forces would differ at the first step)."""
    src = MOMENTUM.replace("pback 1000 property none",
                           "pback 777 property none alpha 0.37 lambda 0.2 viscosity all epsmin 0.2")
    assert "alpha 0.37" in src
    run_lmp(src.replace("run 200\n", "run 100\nwrite_restart mid.restart\nrun 100\n"), tmp_path, 1)
    ref = read_dump(tmp_path / "final.dump")
    monkeypatch.chdir(tmp_path)
    L = new_lammps()
    try:
        L.command("read_restart mid.restart")
        assert L.extract_pair("alpha") == 0.37
        assert L.extract_pair("lambda") == 0.2
        assert L.extract_pair("pback") == 777.0
        assert L.extract_pair("epsmin") == 0.2
        L.commands_string("""
neighbor 0.3e-3 bin
fix nve all nve
timestep 1e-5
run 100
write_dump all custom cont.dump id x y z vx vy vz fx fy fz d_demsph_pf d_demsph_eps modify sort id format float %.17g
""")
    finally:
        L.close()
    out = read_dump(tmp_path / "cont.dump")
    for k in ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"):
        np.testing.assert_allclose(out[k], ref[k], rtol=0, atol=1e-12 * max(np.abs(ref[k]).max(), 1e-30))


def test_newton_off_gives_the_newton_on_forces(tmp_path):
    """The SPH pair forces are evaluated once per pair on a half list and the grain-particle
    forces once on the grains' lists; with newton_pair on, the reactions on ghosts are
    reverse-communicated, with it off each rank adds them itself (pass 2b for ghost grains).
    Both ways, on 1, 2 and 3 ranks, give the same forces to round-off (grains and fluid, with
    viscosity, 10 steps)."""
    src = MOMENTUM.replace("run 200", "run 10")
    run_lmp(src, tmp_path, 1)
    ref = read_dump(tmp_path / "final.dump")
    for np_, newton in ((1, "off"), (2, "off"), (2, "on"), (3, "on"), (3, "off")):
        run_lmp(f"newton {newton}\n" + src, tmp_path, np_)
        out = read_dump(tmp_path / "final.dump")
        for k in ("fx", "fy", "fz"):
            scale = np.abs(ref[k]).max()
            np.testing.assert_allclose(out[k], ref[k], rtol=0, atol=1e-9 * scale,
                                       err_msg=f"{k}, {np_} ranks, newton {newton}")
        np.testing.assert_allclose(out["d_demsph_pf"], ref["d_demsph_pf"], rtol=1e-12, atol=1e-9)


HYBRID = """
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
fix cl all property/atom d2_clump 4 ghost yes
region box block 0 0.016 0 0.016 0 0.016
create_box 2 box
lattice sc 1.0e-3 origin 0.5 0.5 0.5
create_atoms 1 box
create_atoms 2 single 0.0080 0.0080 0.0080 units box
create_atoms 2 single 0.0080 0.0080 0.01335 units box
reset_atoms id sort yes
group grains type 2
set type 1 diameter 1e-4
variable m atom 1e-6*(1+0.002*sin(id*12.9898))
set type 1 mass v_m
set_clump grains diameter 4.5e-3 overlap 0.8 axis 0 0 1 material khalili2024.demsph grain
{pair}
neighbor 0.3e-3 bin
run 0
write_dump all custom forces.dump id fx fy fz tqx tqy tqz modify sort id format float %.17g
"""


def test_hybrid_overlay_with_granular_clump_adds_the_two_styles(tmp_path):
    """pair_style hybrid/overlay granular/clump + sph/porous (contact cutoff 5.4 mm by size,
    SPH support 2h = 3 mm) on two touching clumps in a fluid with a perturbed density: the
    forces and torques of the hybrid run equal the sum of the runs with each sub-style alone
    (to round-off), so each sub-style gets its own complete neighbour list."""
    sph = "sph/porous h 1.5e-3 rho0 1000 c0 10 mu 1e-3"
    runs = {
        "both": f"pair_style hybrid/overlay granular/clump {sph}\n"
                "pair_coeff * * granular/clump file khalili2024.demsph NULL grain\n"
                "pair_coeff * * sph/porous fluid solid\n",
        "contact": "pair_style hybrid/overlay granular/clump zero 1e-3\n"
                   "pair_coeff * * granular/clump file khalili2024.demsph NULL grain\n"
                   "pair_coeff * * zero\n",
        "sph": f"pair_style {sph}\npair_coeff * * fluid solid\n",
    }
    out = {}
    for k, pair in runs.items():
        wd = tmp_path / k
        wd.mkdir()
        run_lmp(HYBRID.format(pair=pair), wd, 1)
        out[k] = read_dump(wd / "forces.dump")
    for key in ("fx", "fy", "fz", "tqx", "tqy", "tqz"):
        total = out["contact"][key] + out["sph"][key]
        scale = np.abs(total).max()
        np.testing.assert_allclose(out["both"][key], total, rtol=0, atol=1e-12 * scale)
    # both parts are really present: a contact force between the clumps and fluid forces
    assert np.abs(out["contact"]["fz"]).max() > 1.0
    assert np.abs(out["sph"]["fx"]).max() > 0.0
