"""pair sph/porous and fix sph/drag: set-up checks of issue 10 (clump geometry property, ghost
velocities, re-issued pair_style, fluid particle radius, time-step guard).  Each test fails
on the code before the issue (unknown keyword, silent wrong result, or no error)."""
import numpy as np
import pytest

from conftest import new_lammps, run_lmp, union_volume

H = 2.0e-3


def _commands(text):
    L = new_lammps()
    try:
        L.commands_string(text)
        return L
    except Exception:
        L.close()
        raise


def _error(text, tmp_path):
    """The output of lmp on an input that must fail (the whole ERROR line: the Python module
    cuts error messages at 100 characters)."""
    with pytest.raises(RuntimeError) as err:
        run_lmp(text, tmp_path, 1)
    out = str(err.value)
    assert "ERROR" in out, out[-2000:]
    return out[out.index("ERROR"):]


# ------------------------------------------------------------------ clump geometry property
def clump_lattice(prop_fix, pair_extra="", more=""):
    """Clumps (spheres R = 0.5 mm, half length a = 0.1 mm, axis z) on a periodic simple cubic
    lattice of spacing s = 1.33 mm, one fluid probe; the clump array is set with 'set' (no
    DEMSPH command writes it)."""
    s, n = 1.33e-3, 8
    R, a = 0.5e-3, 0.1e-3
    return f"""
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
{prop_fix}
region box block 0 {n * s} 0 {n * s} 0 {n * s}
create_box 2 box
lattice sc {s}
create_atoms 2 box
create_atoms 1 single 3.1e-3 2.7e-3 4.3e-3 units box
set type 2 diameter {2 * (R + a)}
set type 2 density 2650
set type 1 diameter 1e-4
set type 1 mass 1e-6
{more}
pair_style sph/porous h {H} rho0 1000 c0 10 mu 1e-3 {pair_extra}
pair_coeff * * fluid solid
""", s, R, a


def _set_axis(name):
    return (f"set type 2 {name}[1] 0.0\nset type 2 {name}[2] 0.0\nset type 2 {name}[3] 1.0\n"
            f"set type 2 {name}[4] 1e-4\n")


@pytest.mark.parametrize("given", ["geom", "d2_geom"])
def test_porosity_with_a_named_clump_array(given):
    """The clump array is d2_geom and pair sph/porous says 'property geom' (or d2_geom): the
    porosity uses the union volume of the clumps, eps = 1 - V_union / s^3 = 0.711 within 1 %
    (h / s = 1.5, see test_sph_porous).  Before, the style looked for d2_clump only and
    silently took the bounding sphere (eps = 0.615 here)."""
    text, s, R, a = clump_lattice("fix g all property/atom d2_geom 4 ghost yes",
                                  f"property {given}", _set_axis("d2_geom"))
    L = _commands(text + "run 0\n")
    try:
        t = L.numpy.extract_atom("type")
        eps = L.numpy.extract_atom("d_demsph_eps")[t == 1][0]
    finally:
        L.close()
    expected = 1 - union_volume(R, a) / s**3
    bounding = 1 - np.pi / 6 * (2 * (R + a)) ** 3 / s**3
    print("eps", eps, "union", expected, "bounding sphere", bounding)
    assert eps == pytest.approx(expected, rel=0.01)
    assert abs(eps - bounding) > 0.05


def test_property_given_to_the_drag_fix_is_used_by_the_pair():
    """A name given to one DEMSPH style is used by all: 'fix sph/drag ... property geom' alone
    makes the pair read d2_geom too (same porosity as above)."""
    text, s, R, a = clump_lattice("fix g all property/atom d2_geom 4 ghost yes", "",
                                  _set_axis("d2_geom"))
    L = _commands(text + "group grains type 2\nfix d grains sph/drag property geom\nrun 0\n")
    try:
        t = L.numpy.extract_atom("type")
        eps = L.numpy.extract_atom("d_demsph_eps")[t == 1][0]
    finally:
        L.close()
    assert eps == pytest.approx(1 - union_volume(R, a) / s**3, rel=0.01)


def test_disagreeing_property_names_are_an_error(tmp_path):
    text, *_ = clump_lattice("fix g all property/atom d2_geom 4 ghost yes\n"
                             "fix c all property/atom d2_clump 4 ghost yes", "property geom")
    msg = _error(text + "group grains type 2\nfix d grains sph/drag property clump\nrun 0\n", tmp_path)
    assert "disagree on the clump geometry" in msg and "geom" in msg and "clump" in msg, msg


def test_missing_clump_array_with_solid_types_is_an_error(tmp_path):
    """Grains (role solid) but no clump array: an error naming the property, not a silent
    fall-back to spheres (which would make a mistyped name invisible)."""
    text, *_ = clump_lattice("")
    msg = _error(text + "run 0\n", tmp_path)
    assert "Pair sph/porous" in msg and "d2_clump" in msg and "property" in msg, msg
    text, *_ = clump_lattice("fix c all property/atom d2_clump 4 ghost yes", "property geom")
    msg = _error(text + "run 0\n", tmp_path)
    assert "Pair sph/porous" in msg and "d2_geom" in msg, msg


def test_property_none_means_single_spheres():
    """'property none': no array needed, every grain is a sphere of its radius."""
    text, s, R, a = clump_lattice("", "property none")
    L = _commands(text + "run 0\n")
    try:
        t = L.numpy.extract_atom("type")
        eps = L.numpy.extract_atom("d_demsph_eps")[t == 1][0]
    finally:
        L.close()
    assert eps == pytest.approx(1 - np.pi / 6 * (2 * (R + a)) ** 3 / s**3, rel=0.01)


def test_pure_fluid_needs_no_clump_array():
    text, *_ = clump_lattice("")
    text = text.replace("pair_coeff * * fluid solid", "pair_coeff * * fluid none")
    L = _commands(text + "run 0\n")
    L.close()


# ------------------------------------------------------------------ small checks
FLUID_BOX = """
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel {vel}
region box block 0 8e-3 0 8e-3 0 8e-3
create_box 2 box
lattice sc 1e-3 origin 0.5 0.5 0.5
create_atoms 1 box
{diameter}
set type 1 mass 1e-6
pair_style sph/porous h 1.5e-3 rho0 1000 c0 {c0} mu 1e-3 {extra}
pair_coeff * * fluid boundary
fix nve all nve
timestep 1e-5
"""


def fluid_box(vel="yes", diameter="set type 1 diameter 1e-4", c0=10, extra=""):
    return FLUID_BOX.format(vel=vel, diameter=diameter, c0=c0, extra=extra)


def test_ghost_velocities_are_required(tmp_path):
    msg = _error(fluid_box(vel="no") + "run 0\n", tmp_path)
    assert "Pair sph/porous requires comm_modify vel yes" in msg, msg


@pytest.mark.parametrize("role", ["fluid", "boundary"])
def test_fluid_particles_with_the_default_diameter_are_refused(role, tmp_path):
    """create_atoms gives diameter 1 (radius 0.5 m): a fluid or boundary particle that large
    would inflate every size-based neighbor list; the error names the type, the radius, and
    the fix."""
    if role == "fluid":
        text, t = fluid_box(diameter=""), 1
    else:    # type 1 fluid of diameter 1e-4, one boundary particle of type 2 with the default
        text, t = fluid_box(), 2
        text += "create_atoms 2 single 4.2e-3 4.1e-3 4.3e-3 units box\nset type 2 mass 1e-6\n"
    msg = _error(text + "run 0\n", tmp_path)
    assert f"type {t} ({role})" in msg and "radius 0.5" in msg and f"set type {t} diameter 0" in msg, msg


def test_fluid_particles_of_diameter_zero_run():
    L = _commands(fluid_box(diameter="set type 1 diameter 0") + "run 0\n")
    L.close()


def test_reissued_pair_style_starts_from_the_defaults():
    """pair_style sph/porous issued twice: the second command (h, rho0, c0, mu only) must not
    keep lambda, alpha, pback, epsmin or dtcheck of the first (pback returns to its default auto,
    alpha to 1).  Checked through extract (lambda from
    mu: 10 mu / (rho0 h c0)) and through the time-step guard (dtcheck back to error)."""
    L = _commands(fluid_box(extra="lambda 0.5 alpha 0.3 pback 5000 epsmin 0.5 dtcheck warn wall extrapolate "
                            "gravity 0 0 -9.81 viscosity approaching"))
    try:
        assert L.extract_pair("lambda") == pytest.approx(0.5)
        assert L.extract_pair("alpha") == pytest.approx(0.3)
        assert L.extract_pair("pback") == pytest.approx(5000.0)
        L.command("pair_style sph/porous h 1.5e-3 rho0 1000 c0 10 mu 1e-3")
        assert L.extract_pair("lambda") == pytest.approx(10 * 1e-3 / (1000 * 1.5e-3 * 10))
        assert L.extract_pair("pback") == pytest.approx(1000 * 100 / 7)    # default auto: B
        assert L.extract_pair("alpha") == 1.0                              # default
        assert L.extract_pair("epsmin") == pytest.approx(0.2)
        L.command("run 0")
        n = L.extract_global("nlocal")
        pf = L.numpy.extract_atom("d_demsph_pf")[:n]
        rb = L.numpy.extract_atom("d_demsph_rhobar")[:n]
        # pback back to auto (B): p is B (rho/rho0)^7 of the summation density
        np.testing.assert_allclose(pf, 1000 * 100 / 7 * (rb / 1000) ** 7, rtol=1e-10)
        # dtcheck: the first said warn, the default is error
        L.command("timestep 1e-4")
        with pytest.raises(Exception) as err:
            L.command("run 1")
        assert "acoustic limit" in str(err.value)
    finally:
        L.close()


# ------------------------------------------------------------------ time-step guard
def test_acoustic_limit_stops_at_run_start(tmp_path):
    """c0 x 10 (100 m/s) at the time step of c0 = 10: 0.25 h / c0 = 3.75e-6 s < 1e-5 s.  The run
    stops at its start with an error naming the time step and the acoustic limit (before,
    the default only warned and the run went on until atoms were lost)."""
    msg = _error(fluid_box(c0=100) + "run 100\n", tmp_path)
    assert "Lost atoms" not in msg
    assert "Time step 1e-05 exceeds the stable limit 3.75e-06" in msg, msg
    assert "acoustic limit" in msg and "pair sph/porous" in msg, msg
    L = _commands(fluid_box(c0=10) + "run 10\n")    # the same at c0 = 10 runs
    L.close()


def test_acoustic_limit_dtcheck_warn_runs():
    L = new_lammps()
    try:
        L.commands_string(fluid_box(c0=100, extra="dtcheck warn") + "run 2\n")
        assert L.extract_global("ntimestep") == 2
    finally:
        L.close()


DRAG = """
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
region box block 0 12e-3 0 12e-3 0 12e-3 units box
create_box 2 box
lattice sc 2e-3 origin 0.5 0.5 0.5
create_atoms 1 box
create_atoms 2 single 6.3e-3 5.8e-3 6.1e-3 units box
group fluid type 1
group grain type 2
set type 1 diameter 1e-4
set type 1 mass 8e-6
set type 2 diameter 0.5e-3
set type 2 density 2650
pair_style sph/porous h 4e-3 rho0 1000 c0 3 mu 1e-3 property none
pair_coeff * * fluid solid
fix drag grain sph/drag mu 10 {extra}
fix nf all nve
timestep 1e-4
run 3
"""


def test_drag_limit_is_an_error_by_default(tmp_path):
    """A grain of 0.5 mm in a drag viscosity of 10 Pa s relaxes in ~4e-6 s: dt = 1e-4 (inside
    the pair's acoustic limit 3.3e-4) exceeds the explicit drag limit; the default dtcheck
    of fix sph/drag is now error, with the time step and the limit in the message."""
    msg = _error(DRAG.format(extra=""), tmp_path)
    assert "Fix sph/drag: timestep 0.0001 exceeds the explicit drag limit" in msg, msg
    L = new_lammps()
    try:
        L.commands_string(DRAG.format(extra="dtcheck warn"))
        assert L.extract_global("ntimestep") == 3
    finally:
        L.close()


def test_guard_fix_is_created_once():
    """ensure_dtguard from the pair constructor and from the fix's post_constructor: one guard."""
    L = _commands(DRAG.format(extra="dtcheck warn").replace("run 3", "fix drag2 grain sph/drag mu 1e-3\n"))
    try:
        ids = L.available_ids("fix")
        assert ids.count("DEMSPH_DTGUARD") == 1, ids
    finally:
        L.close()


def test_restart_keeps_an_explicit_property_name(tmp_path):
    """write_restart with 'property geom', read_restart, the property/atom fix re-specified:
    the pair reads d2_geom again (the name is part of the pair's restart settings) and the
    porosity is the same as before the restart.  Without the name the restarted pair would
    look for d2_clump and stop."""
    text, s, R, a = clump_lattice("fix g all property/atom d2_geom 4 ghost yes", "property geom",
                                  _set_axis("d2_geom"))
    run_lmp(text + "run 0\nwrite_dump all custom a.dump id d_demsph_eps modify sort id format float %.17g\n"
            "write_restart r.restart\n", tmp_path, 1)
    run_lmp("read_restart r.restart\nfix g all property/atom d2_geom 4 ghost yes\n"
            "run 0\nwrite_dump all custom b.dump id d_demsph_eps modify sort id format float %.17g\n",
            tmp_path, 1)
    from conftest import read_dump
    ea, eb = read_dump(tmp_path / "a.dump"), read_dump(tmp_path / "b.dump")
    np.testing.assert_allclose(eb["d_demsph_eps"], ea["d_demsph_eps"], rtol=1e-14)
    assert ea["d_demsph_eps"].max() == pytest.approx(1 - union_volume(R, a) / s**3, rel=0.01)


# ------------------------------------------------------------------ artificial viscosity
TWO = """
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
region box block 0 0.02 0 0.02 0 0.02
create_box 1 box
create_atoms 1 single 0.009 0.01 0.01 units box
create_atoms 1 single 0.011 0.01 0.01 units box
set type 1 diameter 0
set type 1 mass 1e-6
pair_style sph/porous h 1.5e-3 rho0 1000 c0 10 {visc}
pair_coeff * * fluid
velocity all set {vx} 0 0 sum no
velocity all set {vx2} 0 0 sum yes
group a id 1
velocity a set {va} 0 0
run 0
"""


def _fx(visc, va):
    L = _commands(TWO.format(visc=visc, vx=0.0, vx2=0.0, va=va))
    try:
        return float(L.numpy.extract_atom("f")[:L.extract_global("nlocal")][0, 0])
    finally:
        L.close()


def test_alpha_acts_on_approaching_pairs_only_and_linearly():
    """Two fluid particles 2 mm apart (h = 1.5 mm), atom 1 moving at +-0.01 m/s towards / away
    from atom 2.  With lambda 0 the viscous force is alpha's alone: zero when they recede
    (the force equals the pressure force of the same positions), and for approaching ones
    proportional to alpha (alpha 0.6 gives twice the extra force of 0.3) and opposed to the
    relative velocity (alpha 0 where only lambda is meant: the default alpha is 1)."""
    p0 = _fx("lambda 0 alpha 0", 0.0)
    assert _fx("lambda 0 alpha 0.3", -0.01) == pytest.approx(p0, rel=1e-14, abs=1e-18)   # receding
    d3 = _fx("lambda 0 alpha 0.3", 0.01) - p0
    d6 = _fx("lambda 0 alpha 0.6", 0.01) - p0
    assert d3 < 0.0                      # atom 1 moving +x towards atom 2 is slowed
    assert d6 == pytest.approx(2 * d3, rel=1e-12)
    # with a physical viscosity on all pairs alpha adds to it on approaching pairs only
    dl = _fx("lambda 0.1 alpha 0", 0.01) - p0
    assert _fx("lambda 0.1 alpha 0.3", 0.01) - p0 == pytest.approx(dl + d3, rel=1e-12)
    assert _fx("lambda 0.1 alpha 0.3", -0.01) - p0 == pytest.approx(-dl, rel=1e-12)


def test_alpha_enters_the_viscous_time_step_limit(tmp_path):
    """nu = (lambda + alpha) h c0 / 10: alpha 100 (and lambda 6.7e-4 from mu 1e-3) gives
    nu = 0.150001 m2/s and the viscous limit 0.125 h^2 / nu = 1.87499e-6 s < 1e-5 s: the run
    stops at its start naming it (without alpha the limit would be 0.42 s)."""
    msg = _error(fluid_box(extra="alpha 100") + "run 10\n", tmp_path)
    assert "viscous limit" in msg and "1.87499e-06" in msg and "(lambda + alpha)" in msg, msg
    msg = _error(fluid_box(extra="alpha -1") + "run 10\n", tmp_path)
    assert "alpha -1" in msg, msg
