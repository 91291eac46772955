"""fix membrane: 'fix_modify ID rest fixed' followed by 'run N pre no' (issue 10), and the
restart of the frozen ring rest lengths.

Issue 10 (found in the retired fix membrane/wall, whose ring rest lengths were frozen only
in setup(): with 'run pre no' after the switch the force loop read past the end of the
emptied rest-length array).  fix membrane freezes them at the first force evaluation after
the switch, so 'run pre no' and 'run pre yes' continue the same way (the set-up force
evaluation recomputes what the last step left, and the membrane's forces do not depend on
it).

Restart: the frozen rest lengths are the only restart data of fix membrane (doc/fix_membrane.rst);
a continuation from read_restart with 'rest fixed' in the command uses the frozen lengths of
the file, not the lengths of its first step."""
import pytest

from conftest import parse_thermo, run_lmp
from test_membrane import BASE, CTX, FIX, write_scene

OUT = (CTX + "thermo_style custom step c_tx[1] c_tx[2]\nthermo_modify format float %.15g\n"
       "thermo 50\ntimestep 2e-6\n")


def _volumes(log, after=-1):
    return [r["c_tx[1]"] for r in parse_thermo(log) if "c_tx[1]" in r and r["Step"] > after]


def _run(tmp_path, pre):
    tmp_path.mkdir()
    write_scene(tmp_path / "scene.data", ())
    body = (FIX + " damping 0.02\nfix nve memb nve/clump\n" + OUT +
            "run 200\nfix_modify mb rest fixed\n"
            f"run 300 pre {pre}\n")
    log = run_lmp(BASE + body, tmp_path)
    return [r for r in parse_thermo(log) if "c_tx[1]" in r]


def test_rest_fixed_with_run_pre_no(tmp_path):
    yes = _run(tmp_path / "yes", "yes")
    no = _run(tmp_path / "no", "no")
    # same continuation: the volume c_tx[1] of every output step (measured with fix
    # membrane/wall: 2e-7 relative after 300 steps; 'pre yes' re-sorts atoms and
    # re-neighbours, so sums change order and the wrinkling membrane amplifies the round-off)
    vy = [r["c_tx[1]"] for r in yes if r["Step"] > 200]
    vn = [r["c_tx[1]"] for r in no if r["Step"] > 200]
    assert len(vy) == len(vn) > 3
    for a, b in zip(vy, vn):
        assert b == pytest.approx(a, rel=1e-5)
    # and the frozen rest lengths hold the membrane: 50 kPa on an empty membrane with hoop
    # springs at their frozen length compresses it by far less than it would collapse
    v0 = yes[0]["c_tx[1]"]
    assert 0.5 * v0 < vn[-1] < 1.1 * v0


CONT = r"""
units si
atom_style sphere
atom_modify map array
comm_modify vel yes cutoff 6e-3
read_restart r.restart
fix cl all property/atom d2_clump 4 ghost yes
group memb type 2
group grains type 1
neigh_modify exclude type 2 2
"""


def test_restart_keeps_the_frozen_rest_lengths(tmp_path):
    """The empty membrane under 50 kPa (damping 0.02), 'rest follow' for 200 steps, then
    'fix_modify mb rest fixed' (frozen at step 201), 100 steps, write_restart, 200 steps: the
    continuation from read_restart with 'rest fixed' in the fix command gives the volumes of
    the uninterrupted run (relative 1e-9; the ring rest lengths come from the file), whereas
    lengths frozen again at the continuation's first step (rest follow in the command, then
    fix_modify rest fixed) give a different membrane: the test sees the restart data.
    Measured: the restart continuation is bit-identical (differences 0); the re-frozen one
    differs by up to 3.9e-4 in V (the membrane deflated between steps 201 and 301)."""
    write_scene(tmp_path / "scene.data", ())
    ref = run_lmp(BASE + FIX + " damping 0.02\nfix nve memb nve/clump\n" + OUT +
                  "run 200\nfix_modify mb rest fixed\nrun 100\nwrite_restart r.restart\nrun 200\n", tmp_path)
    want = _volumes(ref, 300)
    cont = CONT + FIX + " damping 0.02 rest fixed\nfix nve memb nve/clump\n" + OUT + "run 200\n"
    got = _volumes(run_lmp(cont, tmp_path), 300)
    refrozen = CONT + FIX + " damping 0.02\nfix nve memb nve/clump\n" + OUT + \
        "fix_modify mb rest fixed\nrun 200\n"
    other = _volumes(run_lmp(refrozen, tmp_path), 300)
    assert len(want) == len(got) == len(other) == 4
    dev = max(abs(b / a - 1) for a, b in zip(want, other))
    print("continuation from the restart:", [b / a - 1 for a, b in zip(want, got)],
          "re-frozen at the continuation:", dev)
    for a, b in zip(want, got):
        assert b == pytest.approx(a, rel=1e-9)
    assert dev > 1e-5
