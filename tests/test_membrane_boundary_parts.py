"""fix membrane/boundary (issue 11) against the retired fix membrane/wall ... boundary GROUP.

The scene of tests/test_membrane_boundary.py (pore fluid and boundary particles in an empty
membrane, its nodes given a bulging radial velocity 0.2 sin(pi z / H) m/s, the top end
moving at -0.05 m/s), run with fix wall/clump (bottom fixed, top at -0.05 m/s) + fix
membrane + fix membrane/boundary: after 300 steps of 2e-5 s every boundary atom has the
anchor, position and velocity that fix membrane/wall gave (to round-off), on 1 and 2 ranks;
and a restart in the middle continues identically.

fix membrane/wall has been deleted; its result is kept here as a fingerprint of its
300-step dump of the boundary atoms (type 4), OLD_FIX_300 below: recorded with fix
membrane/wall at git commit fdc97a8 (the build of that commit, 1 and 2 ranks gave the same
digits), as sums over the boundary atoms of each column, of its square and of sin(ID) times
it.  The tolerances are those of the per-atom comparison this test made while both fixes
existed (anchors and offsets 1e-12, positions 1e-12 of the largest coordinate, velocities
1e-11 of the largest), summed over the atoms."""
import numpy as np
import pytest

from conftest import read_dump, run_lmp
from test_membrane_boundary import MOVE, SCENE, write_scene, write_sph

WALLS = ("fix bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no\n"
         "fix top grains wall/clump file khalili2024.demsph grain zplane NULL 0.048 friction no "
         "motion velocity -0.05\n"
         "fix mb memb membrane grid 28 45 1 axis 0 0 pressure 0 kspring 3000 walls bot top\n"
         "fix mw bnd membrane/boundary membrane mb walls bot top\n")

# fix membrane/wall ... boundary bnd, git commit fdc97a8, motion.300.dump of this scene:
# [sum, sum of squares, sum of sin(ID) x] over the boundary atoms
OLD_FIX_300 = {
    "n": 1508, "n_bottom": 234, "n_top": 234, "sum_code": 655178.0,
    "f_mw[2]": [2.959769533779613, 0.0161953333538032, -0.00600295721007233],
    "f_mw[3]": [1.9715132304476413e-15, 0.0004076973072276602, 0.002734321903624485],
    "f_mw[4]": [-1.609823385706477e-15, 0.0002728395061728326, 0.002397138455034865],
    "x": [-0.001004413114026964, 0.1841641176872132, 0.026370945686366734],
    "y": [7.077671781985373e-16, 0.18413744285686087, 0.001210037559113919],
    "z": [36.07843675923254, 1.4006100820892522, -0.04732277119069565],
    "vx": [-0.16326261715475304, 7.808977665718504, 0.2828084489634536],
    "vy": [-1.7634782523145986e-12, 7.772994570910268, -0.040598202085999124],
    "vz": [-26.275168705783923, 1.2815220458227357, -0.002776852967934543],
}


def fingerprint(d):
    b = d["type"] == 4
    w = np.sin(d["id"][b])
    fp = {"n": int(b.sum()), "n_bottom": int((d["f_mw[1]"][b] == -1).sum()),
          "n_top": int((d["f_mw[1]"][b] == -2).sum()), "sum_code": float(d["f_mw[1]"][b].sum())}
    for k in ("f_mw[2]", "f_mw[3]", "f_mw[4]", "x", "y", "z", "vx", "vy", "vz"):
        fp[k] = [float(d[k][b].sum()), float((d[k][b] ** 2).sum()), float((w * d[k][b]).sum())]
    return fp, b


def _scene(path):
    path.mkdir(parents=True, exist_ok=True)
    write_scene(path / "scene.data")
    n = write_sph(path / "sph.data", 3e-3, 2)
    return SCENE.format(cut=14e-3, h=3.9e-3) + WALLS, n


def _compare_with_old_fix(d):
    """The fingerprint of dump d against OLD_FIX_300: counts and anchor codes exactly,
    each sum within N x (the per-atom tolerance) x (the scale of the column)."""
    fp, b = fingerprint(d)
    for k in ("n", "n_bottom", "n_top", "sum_code"):
        assert fp[k] == OLD_FIX_300[k], k
    n = fp["n"]
    vscale = max(np.abs(d[k][b]).max() for k in ("vx", "vy", "vz"))
    for k in ("f_mw[2]", "f_mw[3]", "f_mw[4]", "x", "y", "z", "vx", "vy", "vz"):
        if k.startswith("f_mw"):
            tol, scale = 1e-12, 1.0
        elif k in "xyz":
            tol, scale = 1e-12, max(np.abs(d[k][b]).max(), 1e-3)
        else:
            tol, scale = 1e-11, vscale
        mx = np.abs(d[k][b]).max()
        for got, want, atol in zip(fp[k], OLD_FIX_300[k], (n * tol * scale, 2 * n * mx * tol * scale,
                                                          n * tol * scale)):
            assert got == pytest.approx(want, rel=0, abs=atol), (k, got, want)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_same_motion_as_fix_membrane_wall_boundary(tmp_path, nprocs):
    body, (nf, nb) = _scene(tmp_path)
    run_lmp(body + MOVE.format(every=300, n=300), tmp_path, nprocs)
    d0 = read_dump(tmp_path / "motion.0.dump")
    d = read_dump(tmp_path / "motion.300.dump")
    assert (d["type"] == 4).sum() == nb > 1000
    # the membrane moved (1.4 mm of bulge) and the top end by -0.3 mm
    assert np.abs(d["x"] - d0["x"]).max() > 1e-3
    _compare_with_old_fix(d)


def _compare(a, b, tol):
    bnd = a["type"] == 4
    for k in ("f_mw[1]", "f_mw[2]", "f_mw[3]", "f_mw[4]"):
        np.testing.assert_allclose(b[k][bnd], a[k][bnd], rtol=0, atol=1e-12, err_msg=k)
    for k in ("x", "y", "z"):
        scale = max(np.abs(a[k][bnd]).max(), 1e-3)
        np.testing.assert_allclose(b[k][bnd], a[k][bnd], rtol=0, atol=tol * scale, err_msg=k)
    vscale = max(np.abs(a[k][bnd]).max() for k in ("vx", "vy", "vz"))
    for k in ("vx", "vy", "vz"):
        np.testing.assert_allclose(b[k][bnd], a[k][bnd], rtol=0, atol=1e-11 * vscale, err_msg=k)


def test_restart_continues_identically(tmp_path):
    body, _ = _scene(tmp_path)
    run_lmp(body + MOVE.format(every=100, n=100) + "write_restart half.restart\nrun 100\n", tmp_path, 2)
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
       ("membrane mb foo 1", "Unknown fix membrane/boundary keyword foo"),
       ("membrane mb walls bot top open bottom", "open: needs contain FLUID"),
       ("membrane mb open sideways", "open sideways: must be bottom, top, both or none"),
       ("membrane mb open", "fix membrane/boundary open")]


@pytest.mark.parametrize("args,msg", BAD)
def test_bad_input(tmp_path, args, msg):
    body, _ = _scene(tmp_path)
    body = body.replace("fix mw bnd membrane/boundary membrane mb walls bot top\n",
                        f"fix mw bnd membrane/boundary {args}\n")
    with pytest.raises(RuntimeError) as err:
        run_lmp(body + "fix if fluid nve\nrun 0\n", tmp_path)
    assert msg in str(err.value)
