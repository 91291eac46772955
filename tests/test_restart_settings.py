"""A restart never silently overrides what the input re-specifies (issue 11; doc/fix_wall_clump.rst
and doc/fix_membrane.rst, "Restart"): the settings come from the command given after
read_restart; state (wall positions, a servo's last velocity, frozen rest lengths) comes
from the file, and the log says so when it differs from the command."""
import pytest

from conftest import parse_thermo, run_lmp
from test_triaxial_tally import write_scene

HEAD = r"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes cutoff 6e-3
"""
STYLES = r"""
group memb type 2
group grains type 1
pair_style granular/clump
pair_coeff * * file khalili2024.demsph grain membrane
neigh_modify exclude type 2 2
timestep 1e-7
"""
OUT = "thermo_style custom step f_top[12] f_top[13]\nthermo_modify format float %.17g\nthermo 100\n"


def test_wall_motion_comes_from_the_command_position_from_the_file(tmp_path):
    """Run 1: the top wall at 0.05 moving down at 0.01 m/s for 500 steps (to 0.05 - 5e-7).
    Run 2, after read_restart: the command says zplane NULL 0.05 motion velocity 0.02 (up):
    the wall starts at the file's position, moves at the command's velocity, and the log
    names the position taken from the file."""
    write_scene(tmp_path / "scene.data")
    first = (HEAD + "fix cl all property/atom d2_clump 4 ghost yes\nread_data scene.data fix cl NULL Clumps\n"
             + STYLES + "fix top grains wall/clump file khalili2024.demsph grain zplane NULL 0.05 "
             "motion velocity -0.01\n" + OUT + "run 500\nwrite_restart w.restart\n")
    log1 = run_lmp(first, tmp_path)
    z1 = parse_thermo(log1)[-1]["f_top[12]"]
    assert z1 == pytest.approx(0.05 - 0.01 * 500e-7, rel=1e-12)
    second = (HEAD + "read_restart w.restart\nfix cl all property/atom d2_clump 4 ghost yes\n" + STYLES
              + "fix top grains wall/clump file khalili2024.demsph grain zplane NULL 0.05 motion velocity 0.02\n"
              + OUT + "run 500\n")
    log2 = run_lmp(second, tmp_path)
    msg = next(line for line in log2.splitlines() if line.startswith("Fix wall/clump top: wall 1 at "))
    assert msg.endswith("from the restart file (the command gives 0.05)")
    assert float(msg.split()[6]) == pytest.approx(z1, rel=1e-12)
    rows = parse_thermo(log2)
    assert rows[0]["f_top[12]"] == pytest.approx(z1, rel=1e-15)
    assert rows[0]["f_top[13]"] == pytest.approx(0.02, rel=1e-15)
    assert rows[-1]["f_top[12]"] == pytest.approx(z1 + 0.02 * 500e-7, rel=1e-12)


def test_unused_frozen_rest_lengths_are_reported(tmp_path):
    """fix membrane rest fixed writes its frozen ring rest lengths; a command with rest
    follow after read_restart does not use them, and the log says so."""
    write_scene(tmp_path / "scene.data")
    walls = ("fix bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no\n"
             "fix top grains wall/clump file khalili2024.demsph grain zplane NULL 0.048 friction no\n")
    mb = "fix mb memb membrane grid 28 45 1 axis 0 0 pressure 0 kspring 3000 walls bot top rest {}\n"
    first = (HEAD + "fix cl all property/atom d2_clump 4 ghost yes\nread_data scene.data fix cl NULL Clumps\n"
             + STYLES + walls + mb.format("fixed") + "run 10\nwrite_restart m.restart\n")
    run_lmp(first, tmp_path)
    again = HEAD + "read_restart m.restart\nfix cl all property/atom d2_clump 4 ghost yes\n" + STYLES + walls
    log = run_lmp(again + mb.format("follow") + "run 10\n", tmp_path)
    assert "Fix membrane mb: the frozen ring rest lengths of the restart file are not used" in log
    log = run_lmp(again + mb.format("fixed") + "run 10\n", tmp_path)
    assert "frozen ring rest lengths of the restart file are not used" not in log
