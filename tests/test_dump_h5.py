"""dump h5: per-atom snapshots in one parallel HDF5 file (doc/dump_h5.rst).

Round trip: a falling clump packing run on 2 ranks writes dump h5 and dump custom (text,
%.17g, sorted by id) of the same steps with the same keywords (built-in, compute, fix,
atom-style variable, d_ and i_ properties); every column of every snapshot read back with
h5py equals the text dump exactly, and the layout (format attribute, group names, step /
time / natoms / boxlo / boxhi attributes, int64 / float64 dtypes, rows sorted by id) is the
documented one.  A run killed with SIGKILL mid-series leaves every snapshot it finished
readable and complete.  append yes adds to a file, the default truncates it; bad input
stops with an error naming what is wrong.
"""
import os
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from conftest import clean_mpi_env, kill_session, lmp_exe, new_lammps, run_lmp

SCENE = """
units           si
atom_style      sphere
atom_modify     map array
boundary        p p f
comm_modify     vel yes
fix             cl all property/atom d2_clump 4 ghost yes
fix             flag all property/atom i_flag
region          box block 0 0.03 0 0.03 0 0.06
create_box      2 box
region          above block 0 0.03 0 0.03 0.003 0.06
create_atoms    1 random 150 4821 above overlap 5.4e-3 maxtry 100
set             type 1 type/fraction 2 0.3 9123
set_clump       all diameter 4.5e-3 overlap 0.8 axis random 77 material khalili2024.demsph grain
set             group all i_flag 3
pair_style      granular/clump
pair_coeff      * * file khalili2024.demsph grain grain
fix             floor all wall/gran granular hooke 5e6 0 tangential linear_history 5e6 0 0.5 zplane 0 NULL
fix             integrate all nve/clump damp 0.7
fix             g all gravity 9.81 vector 0 0 -1
compute         ke all ke/atom
variable        h atom z-radius
timestep        1.5e-6
"""

KEYS = ("id type x y z vx vy vz fx fy fz omegax omegay omegaz radius mass c_ke v_h "
        "d_clump[1] d_clump[2] d_clump[3] d_clump[4] i_flag")
INTS = {"id", "type", "i_flag"}


def read_text_dump(path):
    """All snapshots of a dump custom text file: {step: {column: array}}."""
    lines = open(path).read().splitlines()
    snaps, i = {}, 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            cols = lines[i + 8].split()[2:]
            rows = lines[i + 9:i + 9 + n]
            if len(rows) < n:      # the last snapshot of a killed run may be cut
                break
            data = np.array([[float(v) for v in r.split()] for r in rows]).reshape(n, len(cols))
            snaps[step] = {c: data[:, k] for k, c in enumerate(cols)}
            i += 9 + n
        else:
            i += 1
    return snaps


def dumps(every, keys=KEYS, h5="out.h5", append=""):
    return (f"dump h all h5 {every} {h5} {keys}\n{append}"
            f"dump c all custom {every} out.txt {keys}\n"
            "dump_modify c sort id format float %.17g\n")


def test_round_trip_on_two_ranks_equals_dump_custom(tmp_path):
    run_lmp(SCENE + dumps(100) + "run 400\n", tmp_path, nprocs=2)
    text = read_text_dump(tmp_path / "out.txt")
    assert sorted(text) == [0, 100, 200, 300, 400]
    with h5py.File(tmp_path / "out.h5", "r") as f:
        assert f.attrs["format"] == "demsph-h5 1"
        assert sorted(f["snapshots"]) == [f"{s:012d}" for s in sorted(text)]
        for step, cols in text.items():
            g = f[f"snapshots/{step:012d}"]
            n = len(cols["id"])
            assert g.attrs["step"] == step and g.attrs["step"].dtype == np.int64
            assert g.attrs["natoms"] == n and g.attrs["natoms"].dtype == np.int64
            assert g.attrs["time"] == pytest.approx(step * 1.5e-6, rel=1e-12)
            assert g.attrs["time"].dtype == np.float64
            np.testing.assert_array_equal(g.attrs["boxlo"], [0, 0, 0])
            np.testing.assert_array_equal(g.attrs["boxhi"], [0.03, 0.03, 0.06])
            assert sorted(g) == sorted(KEYS.split())
            assert np.all(np.diff(g["id"][:]) > 0)       # sorted by atom id
            for c, v in cols.items():
                d = g[c]
                assert d.shape == (n,)
                assert d.dtype == (np.int64 if c in INTS else np.float64), c
                np.testing.assert_array_equal(d[:], v, err_msg=f"step {step} column {c}")
        # the scene moved: the snapshots differ
        assert not np.array_equal(f["snapshots/000000000000/z"][:], f["snapshots/000000000400/z"][:])
        assert set(f["snapshots/000000000400/type"][:]) == {1, 2}


def test_wildcards_and_group_subset(tmp_path):
    """c_ID[*] expands into one dataset per column; a group dumps its atoms only."""
    inp = (SCENE + "group two type 2\ncompute pos all property/atom x y z\n"
           "dump h two h5 50 out.h5 id c_pos[*] d_clump[4]\n"
           "dump c two custom 50 out.txt id c_pos[*] d_clump[4]\n"
           "dump_modify c sort id format float %.17g\nrun 100\n")
    run_lmp(inp, tmp_path, nprocs=2)
    text = read_text_dump(tmp_path / "out.txt")
    with h5py.File(tmp_path / "out.h5", "r") as f:
        g = f["snapshots/000000000100"]
        assert sorted(g) == sorted(["id", "c_pos[1]", "c_pos[2]", "c_pos[3]", "d_clump[4]"])
        assert 0 < g.attrs["natoms"] < 150
        for c, v in text[100].items():
            np.testing.assert_array_equal(g[c][:], v)


def test_empty_group_and_single_atom(tmp_path):
    """A snapshot of no atoms has zero-length datasets; one atom is written by its rank."""
    inp = (SCENE + "group none empty\ngroup one id 7\n"
           "dump e none h5 50 empty.h5 id x c_ke\ndump o one h5 50 one.h5 id x\nrun 50\n")
    run_lmp(inp, tmp_path, nprocs=2)
    with h5py.File(tmp_path / "empty.h5", "r") as f:
        g = f["snapshots/000000000050"]
        assert g.attrs["natoms"] == 0 and g["x"].shape == (0,) and g["id"].dtype == np.int64
    with h5py.File(tmp_path / "one.h5", "r") as f:
        assert list(f["snapshots/000000000050/id"][:]) == [7]


def test_killed_run_leaves_finished_snapshots_readable(tmp_path):
    """SIGKILL a 2-rank run mid-series: every snapshot the run finished opens and is
    complete (equal to the text dump of the same step)."""
    (tmp_path / "in.test").write_text(SCENE + dumps(20) + "run 1000000\n")
    cmd = ["mpirun", "-np", "2", "--oversubscribe", "-x", "LAMMPS_PLUGIN_PATH", "-x",
           "LAMMPS_POTENTIALS", "-x", "LD_LIBRARY_PATH", lmp_exe(), "-in", "in.test",
           "-log", "none", "-screen", "none", "-nocite"]
    p = subprocess.Popen(cmd, cwd=tmp_path, env=clean_mpi_env(), start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    txt = tmp_path / "out.txt"
    t0 = time.time()
    try:
        # the text dump comes after the h5 dump in the input: when it holds step k,
        # snapshot k of the h5 file is closed
        while time.time() - t0 < 60:
            if txt.exists() and txt.read_text().count("ITEM: TIMESTEP") >= 6:
                break
            if p.poll() is not None:
                pytest.fail("lmp ended before it was killed")
            time.sleep(0.05)
        else:
            pytest.fail("lmp wrote fewer than 6 snapshots in 60 s")
    finally:
        kill_session(p.pid)     # the ranks first-hand, not only mpirun
        p.wait(timeout=30)
    text = read_text_dump(txt)
    with h5py.File(tmp_path / "out.h5", "r") as f:
        steps = sorted(int(k) for k in f["snapshots"])
        assert len(steps) >= 6
        complete = [s for s in steps if s in text]
        # at most the snapshot being written at the kill is missing or partial
        assert len(complete) >= len(steps) - 1 and len(complete) >= 6
        for s in complete:
            g = f[f"snapshots/{s:012d}"]
            assert sorted(g) == sorted(KEYS.split())
            for c, v in text[s].items():
                np.testing.assert_array_equal(g[c][:], v)


def test_append_yes_adds_default_truncates(tmp_path):
    run_lmp(SCENE + "dump h all h5 50 out.h5 id x\nrun 100\n", tmp_path)
    with h5py.File(tmp_path / "out.h5", "r") as f:
        assert len(f["snapshots"]) == 3
    # a new run without append: the file starts again
    run_lmp(SCENE + "reset_timestep 1000\ndump h all h5 50 out.h5 id x\nrun 50\n", tmp_path)
    with h5py.File(tmp_path / "out.h5", "r") as f:
        assert sorted(f["snapshots"]) == ["000000001000", "000000001050"]
    # append yes keeps them and adds the new run's snapshots
    run_lmp(SCENE + "reset_timestep 2000\ndump h all h5 50 out.h5 id x\n"
            "dump_modify h append yes\nrun 50\n", tmp_path, nprocs=2)
    with h5py.File(tmp_path / "out.h5", "r") as f:
        assert sorted(f["snapshots"]) == ["000000001000", "000000001050", "000000002000",
                                          "000000002050"]
        assert f.attrs["format"] == "demsph-h5 1"
        x2050 = f["snapshots/000000002050/x"][:]
    # a step the file holds already (e.g. after a restart) is replaced, with a warning
    log = run_lmp(SCENE + "reset_timestep 2050\ndisplace_atoms all move 1e-3 0 0\n"
                  "dump h all h5 50 out.h5 id x\ndump_modify h append yes\nrun 0\n", tmp_path)
    assert "replacing snapshot snapshots/000000002050" in log
    with h5py.File(tmp_path / "out.h5", "r") as f:
        assert len(f["snapshots"]) == 4
        x = f["snapshots/000000002050/x"][:]
        assert len(x) == len(x2050) and not np.array_equal(x, x2050)
    # two runs in one input continue the same file (like dump custom)
    run_lmp(SCENE + "dump h all h5 50 two.h5 id x\nrun 50\nrun 50\n", tmp_path)
    with h5py.File(tmp_path / "two.h5", "r") as f:
        assert sorted(f["snapshots"]) == ["000000000000", "000000000050", "000000000100"]


@pytest.mark.parametrize("cmd,msg", [
    ("dump h all h5 10 out.dump id x", "must end in .h5"),
    ("dump h all h5 10 out.*.h5 id x", "must not contain"),
    ("dump h all h5 10 out.h5 id element", "string keyword element"),
    ("dump h all h5 10 out.h5 id x x", "keyword x is given twice"),
    ("dump h all h5 0 out.h5 id x", "Invalid dump frequency 0"),
    ("dump h all h5 10 out.h5 id c_nope", "compute ID: nope"),
    ("dump h all h5 10 out.h5 id x\ndump_modify h sort 2\nrun 0", "always sorts its rows by atom ID"),
    ("dump h all h5 10 out.h5 id x\ndump_modify h sort off\nrun 0", "always sorts its rows by atom ID"),
    ("dump h all h5 10 notdump.h5 id x\ndump_modify h append yes\nrun 0", "is not a dump h5 file"),
])
def test_bad_input_gives_clear_error(tmp_path, cmd, msg):
    (tmp_path / "notdump.h5").write_text("this is not HDF5\n")
    L = new_lammps()
    try:
        os.chdir(tmp_path)
        L.commands_string(SCENE.replace("create_atoms    1 random 150", "create_atoms    1 random 10"))
        with pytest.raises(Exception, match=msg):
            L.commands_string(cmd)
    finally:
        L.close()


SPH = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary p p p
fix cl all property/atom d2_clump 4 ghost yes
region box block 0 0.028 0 0.028 0 0.028
create_box 2 box
lattice sc 3.5e-3 origin 0.5 0.5 0.5
create_atoms 1 box
set type 1 diameter 1e-3
set type 1 mass 4.2875e-5
create_atoms 2 single 0.007 0.007 0.012 units box
create_atoms 2 single 0.021 0.007 0.012 units box
create_atoms 2 single 0.007 0.021 0.019 units box
create_atoms 2 single 0.021 0.021 0.019 units box
group fluid type 1
group grains type 2
set_clump grains diameter 4.5e-3 overlap 0.8 axis random 5 material khalili2024.demsph grain
velocity fluid create 1e20 77 dist gaussian
timestep 1e-6
pair_style hybrid/overlay granular/clump sph/porous h 6.97e-3 rho0 1000 c0 20 mu 8.9e-4
pair_coeff * * granular/clump file khalili2024.demsph NULL grain
pair_coeff * * sph/porous fluid solid
fix nf fluid nve
fix ng grains nve/clump
"""


def test_sph_fields_round_trip_on_two_ranks(tmp_path):
    """The pore fluid's fields (position, velocity, pressure, porosity, density) and the
    grains' (position, axis, velocity, spin, force) equal dump custom's."""
    fl = "id x y z vx vy vz d_demsph_pf d_demsph_eps d_demsph_rhobar"
    gr = "id x y z d_clump[1] d_clump[2] d_clump[3] vx vy vz omegax omegay omegaz fx fy fz"
    inp = (SPH + f"dump hf fluid h5 5 fluid.h5 {fl}\ndump cf fluid custom 5 fluid.txt {fl}\n"
           "dump_modify cf sort id format float %.17g\n"
           f"dump hg grains h5 5 grains.h5 {gr}\ndump cg grains custom 5 grains.txt {gr}\n"
           "dump_modify cg sort id format float %.17g\nrun 10\n")
    run_lmp(inp, tmp_path, nprocs=2)
    for name in ("fluid", "grains"):
        text = read_text_dump(tmp_path / f"{name}.txt")
        assert sorted(text) == [0, 5, 10]
        with h5py.File(tmp_path / f"{name}.h5", "r") as f:
            for step, cols in text.items():
                g = f[f"snapshots/{step:012d}"]
                assert g.attrs["natoms"] == (512 if name == "fluid" else 4)
                for c, v in cols.items():
                    np.testing.assert_array_equal(g[c][:], v, err_msg=f"{name} {step} {c}")
        if name == "fluid":
            assert np.ptp(text[10]["d_demsph_pf"]) > 0 and np.all(text[10]["d_demsph_eps"] <= 1)
