"""fix membrane/wall: 'fix_modify ID rest fixed' followed by 'run N pre no' (issue 10).

Before the change the ring springs' rest lengths were frozen only in setup(); with
'run pre no' after the switch the force loop read past the end of the emptied rest-length
array.  Now the rest lengths are frozen at the first force evaluation after the switch, so
'run pre no' and 'run pre yes' continue the same way (the set-up force evaluation
recomputes what the last step left, and the membrane's forces do not depend on it)."""
import pytest

from conftest import parse_thermo, run_lmp
from test_membrane import BASE, FIX, write_scene

OUT = ("thermo_style custom step f_mw[1] f_mw[2]\nthermo_modify format float %.15g\n"
       "thermo 50\ntimestep 2e-6\n")


def _run(tmp_path, pre):
    tmp_path.mkdir()
    write_scene(tmp_path / "scene.data", ())
    body = (FIX + " damping 0.02\nfix nve memb nve/clump\n" + OUT +
            "run 200\nfix_modify mw rest fixed\n"
            f"run 300 pre {pre}\n")
    log = run_lmp(BASE + body, tmp_path)
    return [r for r in parse_thermo(log) if "f_mw[1]" in r]


def test_rest_fixed_with_run_pre_no(tmp_path):
    yes = _run(tmp_path / "yes", "yes")
    no = _run(tmp_path / "no", "no")
    # same continuation: the volume f_mw[1] of every output step (measured: 2e-7 relative
    # after 300 steps; 'pre yes' re-sorts atoms and re-neighbours, so sums change order and
    # the wrinkling membrane amplifies the round-off)
    vy = [r["f_mw[1]"] for r in yes if r["Step"] > 200]
    vn = [r["f_mw[1]"] for r in no if r["Step"] > 200]
    assert len(vy) == len(vn) > 3
    for a, b in zip(vy, vn):
        assert b == pytest.approx(a, rel=1e-5)
    # and the frozen rest lengths hold the membrane: 50 kPa on an empty membrane with hoop
    # springs at their frozen length compresses it by far less than it would collapse
    v0 = yes[0]["f_mw[1]"]
    assert 0.5 * v0 < vn[-1] < 1.1 * v0
