"""One clump geometry for every style (issue 10): the property name, property none, errors
instead of silent bounding spheres, fix nve/clump with dynamic groups and fix adapt,
set_clump without a density, settings() resets of pair granular/clump.

Each test fails on the code before the change (stated in its docstring)."""
import numpy as np
import pytest

from conftest import new_lammps

KN = 5.0e6
A = 0.45e-3
D = 4.5e-3


def subcontact_energy(gap):
    """Two facing sphere pairs overlap by gap; the two diagonal pairs (centres 2a apart along
    x, D - gap along y) by D - sqrt(4 a^2 + (D - gap)^2)."""
    d2 = D - np.sqrt(4 * A**2 + (D - gap) ** 2)
    return 2 * 0.5 * KN * gap**2 + 2 * 0.5 * KN * max(d2, 0.0) ** 2


PAIR = f"pair_style granular/clump {{extra}}\npair_coeff * * kn {KN} kt {KN} mu 0.5\n"


def two_parallel_clumps(L, prop="clump", pair_extra="", nve_extra="", gap=0.2e-3):
    """Two 80 % clumps (spheres D = 4.5 mm, a = 0.45 mm) with parallel axes along x, side by
    side along y at centre distance D - gap: each pair of facing spheres overlaps by gap, the
    bounding spheres (R + a) by gap + 2a."""
    L.commands_string(f"""
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary f f f
fix cl all property/atom d2_{prop} 4 ghost yes
region box block -0.02 0.02 -0.02 0.02 -0.02 0.02
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single 0 {D - gap} 0
set_clump all diameter {D} overlap 0.8 axis 1 0 0 density 2650 property {prop}
""" + PAIR.format(extra=pair_extra) + f"""
fix nve all nve/clump {nve_extra}
timestep 1e-7
thermo_style custom step pe
""")
    return D, gap


def test_property_name_given_once_is_used_by_all():
    """d2_geom named only in pair granular/clump: fix nve/clump adopts it, and the energy is
    that of the real sub-contacts (subcontact_energy).  Before: the doc example's
    'property geom' without the array warned and counted the bounding spheres (0.9 J)."""
    L = new_lammps()
    _, gap = two_parallel_clumps(L, prop="geom", pair_extra="property geom")
    L.command("run 0")
    pe = L.get_thermo("pe")
    assert pe == pytest.approx(subcontact_energy(gap), rel=1e-9)
    # the integrator works on the same geometry: rotational KE uses the union inertia
    L.command("run 10")
    L.close()


def test_property_d2_prefix_accepted():
    L = new_lammps()
    _, gap = two_parallel_clumps(L, prop="geom", pair_extra="property d2_geom",
                                 nve_extra="property geom")
    L.command("run 0")
    assert L.get_thermo("pe") == pytest.approx(subcontact_energy(gap), rel=1e-9)
    L.close()


def test_disagreeing_names_are_an_error():
    L = new_lammps()
    two_parallel_clumps(L, prop="geom", pair_extra="property geom", nve_extra="property clump")
    with pytest.raises(Exception, match="disagree on the clump geometry"):
        L.command("run 0")
    L.close()


def test_missing_array_is_an_error_naming_it():
    """'property geom' without fix property/atom d2_geom: an ERROR naming d2_geom (was a
    warning, then every atom a bounding sphere)."""
    L = new_lammps()
    two_parallel_clumps(L, prop="clump", pair_extra="property geom", nve_extra="")
    with pytest.raises(Exception, match="no clump geometry array d2_geom"):
        L.command("run 0")
    L.close()


def test_no_array_at_all_is_an_error():
    L = new_lammps()
    L.commands_string("""
units si
atom_style sphere
comm_modify vel yes
region box block -0.02 0.02 -0.02 0.02 -0.02 0.02
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single 0 0.004 0
set type 1 diameter 4.5e-3
pair_style granular/clump
pair_coeff * * kn 5e6 kt 5e6 mu 0.5
""")
    with pytest.raises(Exception, match="no clump geometry array d2_clump"):
        L.command("run 0")
    L.close()


def test_property_none_is_a_scene_of_spheres():
    """Plain spheres said explicitly: overlap energy of two spheres of D = 4.5 mm at
    d = 4.3 mm is kn (0.2 mm)^2 / 2, and the integrator moves them."""
    L = new_lammps()
    L.commands_string("""
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
region box block -0.02 0.02 -0.02 0.02 -0.02 0.02
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single 0 4.3e-3 0
set type 1 diameter 4.5e-3
set type 1 density 2650
pair_style granular/clump property none
pair_coeff * * kn 5e6 kt 5e6 mu 0.5
fix nve all nve/clump
timestep 1e-7
thermo_style custom step pe
run 0
""")
    assert L.get_thermo("pe") == pytest.approx(0.5 * KN * 0.2e-3**2, rel=1e-9)
    L.command("run 20")
    y = L.numpy.extract_atom("x")[:, 1]
    assert abs(y[1] - y[0]) > 4.3e-3    # repelled
    L.close()


def test_property_none_with_a_clump_array_ignores_it():
    """property none is a choice: the array may exist, the styles treat atoms as spheres of
    the atom radius (bounding radius): energy kn (gap + 2a)^2 / 2."""
    L = new_lammps()
    _, gap = two_parallel_clumps(L, prop="clump", pair_extra="property none")
    L.command("run 0")
    assert L.get_thermo("pe") == pytest.approx(0.5 * KN * (gap + 0.9e-3) ** 2, rel=1e-9)
    L.close()


def test_settings_reset_on_reissue():
    """Re-issued pair_style granular/clump forgets dtcheck / dtsafety / property of the last
    one: the guard's binding limit (f_DEMSPH_DTGUARD) scales with dtsafety 0.2 -> 0.5 (default)."""
    L = new_lammps()
    two_parallel_clumps(L, prop="clump", pair_extra="dtsafety 0.2 dtcheck warn")
    L.command("run 0")
    lim1 = L.extract_fix("DEMSPH_DTGUARD", 0, 0)
    L.commands_string(PAIR.format(extra=""))
    L.command("run 0")
    lim2 = L.extract_fix("DEMSPH_DTGUARD", 0, 0)
    assert lim2 / lim1 == pytest.approx(0.5 / 0.2, rel=1e-12)
    # and the default is back to error
    L.command("timestep 1e-4")
    with pytest.raises(Exception, match="exceeds the stable limit"):
        L.command("run 0")
    L.close()


def test_set_clump_diameter_needs_density():
    """set_clump diameter without density kept the placeholder mass of create_atoms
    (pi/6 kg = 0.52 kg for diameter 1 m, density 1): now an ERROR."""
    L = new_lammps()
    L.commands_string("""
units si
atom_style sphere
fix cl all property/atom d2_clump 4 ghost yes
region box block -0.02 0.02 -0.02 0.02 -0.02 0.02
create_box 1 box
create_atoms 1 single 0 0 0
""")
    with pytest.raises(Exception, match="diameter needs density RHO or material"):
        L.command("set_clump all diameter 4.5e-3 overlap 0.8 axis 1 0 0")
    L.close()


def _falling(L, dyn):
    L.commands_string(f"""
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
fix cl all property/atom d2_clump 4 ghost yes
region box block -0.05 0.05 -0.05 0.05 -0.2 0.05
create_box 1 box
create_atoms 1 single 0 0 0.001
create_atoms 1 single 0.02 0 0.003
set_clump all diameter 4.5e-3 overlap 0.8 axis 0 1 0 density 2650
pair_style granular/clump dtcheck no   # no contacts: free flight at a large step
pair_coeff * * kn 5e6 kt 5e6 mu 0.5
region upper block INF INF INF INF 0 INF
region lower block INF INF INF INF INF 0
group up dynamic all region upper every 1
group down dynamic all region lower every 1
fix i1 up nve/clump
fix i2 down nve/clump
fix g all gravity 9.81 vector 0 0 -1
neigh_modify every 1 delay 0 check no
timestep 1e-4
""")


def test_dynamic_group_clumps_entering_fall_freely():
    """Two clumps fall under gravity through z = 0 from a dynamic group 'up' into a dynamic
    group 'down', each integrated by its own fix nve/clump.  Velocity Verlet is exact for a
    constant force: z(t) = z0 - g t^2 / 2 (to round-off).  Before: the 'down' fix's cache only
    held atoms that were in the group at the last neighbor build (zero inverse mass): the
    clumps stopped (vz = 0) after crossing z = 0."""
    L = new_lammps()
    _falling(L, True)
    nsteps = 500
    L.command(f"run {nsteps}")
    t = nsteps * 1e-4
    z = L.numpy.extract_atom("x")[:2, 2].copy()
    vz = L.numpy.extract_atom("v")[:2, 2].copy()
    tag = L.numpy.extract_atom("id")[:2].copy()
    z0 = np.where(tag == 1, 0.001, 0.003)
    assert np.allclose(z, z0 - 0.5 * 9.81 * t**2, rtol=0, atol=1e-12)
    assert np.allclose(vz, -9.81 * t, rtol=1e-12)
    L.close()


def test_fix_adapt_mass_refreshes_cache():
    """fix adapt doubles the diameter (mass yes: the mass grows 8x) of a sphere pushed by a
    constant force F (fix addforce) at step 500 of 1000: v = F/m0 t1 + F/m1 t2 (one half-kick
    at the switch uses either mass: 0.2 % of the answer).  Before: the cached 1/m was the
    setup's, so the second half accelerated with F/m0 too (v 4.5x too large)."""
    L = new_lammps()
    L.commands_string("""
units si
atom_style sphere 1   # dynamic radius for fix adapt
atom_modify map array
comm_modify vel yes
region box block -0.5 0.5 -0.5 0.5 -0.5 0.5
create_box 1 box
create_atoms 1 single 0 0 0
set type 1 diameter 4.0e-3
set type 1 density 2650
pair_style granular/clump property none dtcheck no   # one sphere, no contacts
pair_coeff * * kn 5e6 kt 5e6 mu 0.5
fix nve all nve/clump
variable d equal "(step < 500) * 4.0e-3 + (step >= 500) * 8.0e-3"
fix ad all adapt 1 atom diameter v_d reset no mass yes
fix push all addforce 1e-4 0 0
timestep 1e-4
run 1000
""")
    m1 = L.numpy.extract_atom("rmass")[0]
    m0 = m1 / 8.0
    vx = L.numpy.extract_atom("v")[0, 0]
    expect = 1e-4 / m0 * 0.05 + 1e-4 / m1 * 0.05
    assert m0 == pytest.approx(2650 * np.pi / 6 * 4.0e-3**3, rel=1e-9)
    assert vx == pytest.approx(expect, rel=0.01)
    L.close()


def test_set_clump_mass_keep_is_explicit():
    """'mass keep' changes only the geometry (e.g. inflated grains for a contact count)."""
    L = new_lammps()
    L.commands_string("""
units si
atom_style sphere
fix cl all property/atom d2_clump 4 ghost yes
region box block -0.02 0.02 -0.02 0.02 -0.02 0.02
create_box 1 box
create_atoms 1 single 0 0 0
set_clump all diameter 4.5e-3 overlap 0.8 axis 1 0 0 density 2650
set_clump all diameter 5.0e-3 overlap 0.82 mass keep
""")
    assert L.numpy.extract_atom("rmass")[0] == pytest.approx(1.6387e-4, rel=1e-4)
    assert L.numpy.extract_atom("radius")[0] == pytest.approx(2.5e-3 + 0.45e-3, rel=1e-12)
    with pytest.raises(Exception, match="either mass keep or density"):
        L.command("set_clump all diameter 5.0e-3 overlap 0.82 mass keep density 2650")
    L.close()
