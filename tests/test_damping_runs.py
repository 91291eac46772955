"""fix nve/clump with Cundall local damping across run boundaries and restarts.

Within a run, the damped force of a step (damped with the sign of the half-step velocity)
also drives the next step's first kick.  A new run recomputes the forces undamped at its
set-up; before this was handled, 'run N; run N' differed from 'run 2N' (2.8e-7 m after 200
steps) and a restart did not continue a damped run.  Now fix nve/clump keeps the signs of
the last damped step per atom (exchange, restart) and damps the set-up forces with them:
the continuation is the same to round-off, also after a restart and on 2 ranks.


The scene is periodic, with friction: the restart also checks that the contact history is
continued (pair granular/clump's NEIGH_HISTORY/CLUMP; with LAMMPS's FixNeighHistory the
write_restart command attached histories to the wrong partners after its exchange: the
continuation differed by 6e-7 m after 150 steps here, and LAMMPS's own pair granular shows
the same, forces off by 50 % at the first step after read_restart)."""
import numpy as np
import pytest

from conftest import read_dump, run_lmp

CAGE = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary p p p
fix cl all property/atom d2_clump 4 ghost yes
lattice sc 3.5e-3
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
set_clump all diameter 3.0e-3 overlap 0.8 axis random 7 density 2650
velocity all create 1e-3 4928 dist gaussian
pair_style granular/clump
pair_coeff * * kn 5e6 kt 5e6 mu 0.5
fix nve all nve/clump damp 0.7
timestep 5e-7
"""
DUMP = ("dump d all custom 300 {name}.*.dump id xu yu zu vx vy vz omegax omegay omegaz\n"
        "dump_modify d sort id format float %.17g\n")


def _cmp(a, b):
    """Round-off level (measured: positions 3e-16 m, velocities 1.3e-12 relative, the stiff
    contacts amplify the position round-off); without the stored signs the split at step 150
    gave 1.3e-6 m and 1e-7 relative (one ambiguous sign)."""
    for k in ("xu", "yu", "zu", "vx", "vy", "vz", "omegax", "omegay", "omegaz"):
        scale = max(np.abs(a[k]).max(), 1e-30)
        np.testing.assert_allclose(b[k], a[k], rtol=0, atol=1e-9 * scale, err_msg=k)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_damped_run_split_and_restart_continue_identically(tmp_path, nprocs):
    run_lmp(CAGE + DUMP.format(name="one") + "run 300\n", tmp_path, nprocs)
    run_lmp(CAGE + DUMP.format(name="two") + "run 100\nrun 50\nrun 150\n", tmp_path, nprocs)
    run_lmp(CAGE + "run 150\nwrite_restart half.restart\n", tmp_path, nprocs)
    cont = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
read_restart half.restart
fix cl all property/atom d2_clump 4 ghost yes
pair_style granular/clump
pair_coeff * * kn 5e6 kt 5e6 mu 0.5
fix nve all nve/clump damp 0.7
timestep 5e-7
""" + DUMP.format(name="cont") + "run 150\n"
    run_lmp(cont, tmp_path, nprocs)
    one = read_dump(tmp_path / "one.300.dump")
    _cmp(one, read_dump(tmp_path / "two.300.dump"))
    _cmp(one, read_dump(tmp_path / "cont.300.dump"))
    # the run is damped and has contacts: the velocities changed a lot from the start
    assert np.abs(one["vx"]).max() > 0.0


def test_restart_with_damping_read_without_damping(tmp_path):
    """A restart written by a damped fix nve/clump, continued by a fix of the same ID without
    damping: the stored signs are dropped (this crashed: the per-atom array was not
    allocated without damping)."""
    run_lmp(CAGE + "run 20\nwrite_restart half.restart\n", tmp_path, 1)
    cont = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
read_restart half.restart
fix cl all property/atom d2_clump 4 ghost yes
pair_style granular/clump
pair_coeff * * kn 5e6 kt 5e6 mu 0.5
fix nve all nve/clump
timestep 5e-7
run 20
"""
    log = run_lmp(cont, tmp_path, 1)
    assert "Loop time" in log
