"""fix membrane/boundary (issue 11): the ghost SPH boundary particles of fix membrane/wall as
their own fix, reading fix membrane's shared state and the zplane walls of fix wall/clump.

The scene of tests/test_membrane_boundary.py (pore fluid and boundary particles in an empty
membrane, its nodes given a bulging radial velocity 0.2 sin(pi z / H) m/s, the top end
moving at -0.05 m/s) run (a) with fix membrane/wall ... boundary GROUP and (b) with fix
wall/clump (bottom fixed, top at -0.05 m/s) + fix membrane + fix membrane/boundary: after 300
steps of 2e-5 s every boundary atom has the same anchor, position and velocity (to round-off),
on 1 and 2 ranks; and a restart in the middle continues identically."""
import numpy as np
import pytest

from conftest import read_dump, run_lmp
from test_membrane_boundary import FIX, MOVE, SCENE, write_scene, write_sph

WALLS = ("fix bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no\n"
         "fix top grains wall/clump file khalili2024.demsph grain zplane NULL 0.048 friction no "
         "motion velocity -0.05\n"
         "fix mb memb membrane grid 28 45 1 axis 0 0 pressure 0 kspring 3000 walls bot top\n"
         "fix mw bnd membrane/boundary membrane mb walls bot top\n")


def _move(new, every, n):
    m = MOVE.format(every=every, n=n)
    # fix membrane/wall's vector output (the volume) has no equivalent in the boundary fix
    return m.replace("thermo_style custom step f_mw[9]", "thermo_style custom step") if new else m


def _scene(path, new):
    path.mkdir(parents=True, exist_ok=True)
    write_scene(path / "scene.data")
    n = write_sph(path / "sph.data", 3e-3, 2)
    body = SCENE.format(cut=14e-3, h=3.9e-3)
    body += (WALLS if new else FIX.format(p=0, vtop=-0.05) + "\n")
    return body, n


def _compare(a, b, tol):
    bnd = a["type"] == 4
    for k in ("f_mw[1]", "f_mw[2]", "f_mw[3]", "f_mw[4]"):
        np.testing.assert_allclose(b[k][bnd], a[k][bnd], rtol=0, atol=1e-12, err_msg=k)
    for k in ("x", "y", "z"):
        scale = max(np.abs(a[k][bnd]).max(), 1e-3)
        np.testing.assert_allclose(b[k][bnd], a[k][bnd], rtol=0, atol=tol * scale, err_msg=k)
    # velocities: the nodes' own forces come from two implementations of the same springs,
    # equal to round-off (measured 6e-14 m/s of velocities up to 0.2 m/s)
    vscale = max(np.abs(a[k][bnd]).max() for k in ("vx", "vy", "vz"))
    for k in ("vx", "vy", "vz"):
        np.testing.assert_allclose(b[k][bnd], a[k][bnd], rtol=0, atol=1e-11 * vscale, err_msg=k)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_same_motion_as_fix_membrane_wall_boundary(tmp_path, nprocs):
    body, (nf, nb) = _scene(tmp_path / "old", False)
    run_lmp(body + MOVE.format(every=300, n=300), tmp_path / "old", nprocs)
    body, _ = _scene(tmp_path / "new", True)
    run_lmp(body + _move(True, 300, 300), tmp_path / "new", nprocs)
    a = read_dump(tmp_path / "old" / "motion.300.dump")
    b = read_dump(tmp_path / "new" / "motion.300.dump")
    assert (a["type"] == 4).sum() == nb > 1000
    # the membrane moved (1.4 mm of bulge) and the top end by -0.3 mm
    a0 = read_dump(tmp_path / "old" / "motion.0.dump")
    assert np.abs(a["x"] - a0["x"]).max() > 1e-3
    _compare(a, b, 1e-12)


def test_restart_continues_identically(tmp_path):
    body, _ = _scene(tmp_path, True)
    run_lmp(body + _move(True, 100, 100) + "write_restart half.restart\nrun 100\n", tmp_path, 2)
    ref = read_dump(tmp_path / "motion.200.dump")
    cont = r"""
units si
atom_style sphere
atom_modify map array
comm_modify vel yes cutoff 14e-3
read_restart half.restart
fix cl all property/atom d2_clump 4 ghost yes
neighbor 0.5e-3 bin
timestep 2e-5
""" + WALLS + r"""
fix im memb nve
fix if fluid nve
dump d all custom 100 cont.*.dump id type x y z vx vy vz f_mw[1] f_mw[2] f_mw[3] f_mw[4]
dump_modify d sort id format float %.17g
run 100
"""
    run_lmp(cont, tmp_path, 2)
    out = read_dump(tmp_path / "cont.200.dump")
    _compare(ref, out, 1e-13)


BAD = [("membrane nosuch", "fix nosuch does not exist"),
       ("membrane bot", "is not a fix membrane"),
       ("membrane mb walls top bot", "has no zplane LO wall"),
       ("membrane mb walls bot nosuch", "fix nosuch does not exist"),
       ("walls bot top", "missing keyword membrane"),
       ("membrane mb foo 1", "Unknown fix membrane/boundary keyword foo")]


@pytest.mark.parametrize("args,msg", BAD)
def test_bad_input(tmp_path, args, msg):
    body, _ = _scene(tmp_path, True)
    body = body.replace("fix mw bnd membrane/boundary membrane mb walls bot top\n",
                        f"fix mw bnd membrane/boundary {args}\n")
    with pytest.raises(RuntimeError) as err:
        run_lmp(body + "fix if fluid nve\nrun 0\n", tmp_path)
    assert msg in str(err.value)
