"""Kill-safety of dump h5: N runs of bench/in.h5_kill_stress (1728 clumps, a snapshot every
2 steps, 2 ranks) killed with SIGKILL at a random time of 1.5-3.5 s; each file must open
with h5py and every snapshot but possibly the last be complete.

    source build/env.sh; cd $(mktemp -d); python $DEMSPH_ROOT/bench/h5_kill_stress.py 25 1
"""
import os, signal, subprocess, time, random, sys
from pathlib import Path
import h5py
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
from conftest import clean_mpi_env, lmp_exe, kill_session
random.seed(int(sys.argv[2]) if len(sys.argv) > 2 else 1)
ok = bad = 0; partial = 0; nsn = []
for trial in range(int(sys.argv[1])):
    if os.path.exists("out.h5"): os.remove("out.h5")
    p = subprocess.Popen(["mpirun", "-np", "2", "--oversubscribe", "-x", "LAMMPS_PLUGIN_PATH", "-x", "LAMMPS_POTENTIALS",
                          lmp_exe(), "-in", str(HERE / "in.h5_kill_stress"), "-log", "none", "-screen", "none", "-nocite"],
                         env=clean_mpi_env(), start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.5 + random.random() * 2.0)
    kill_session(p.pid); p.wait()   # every rank, not only mpirun
    try:
        with h5py.File("out.h5", "r") as f:
            names = sorted(f["snapshots"])
            n = 0
            for k, nm in enumerate(names):
                g = f["snapshots"][nm]
                try:
                    good = len(g) == 17 and all(g[c].shape == (1728,) for c in g) and g["id"][-1] == 1728
                    _ = [g[c][:] for c in g]
                except Exception:
                    good = False
                if not good:
                    if k != len(names) - 1: raise RuntimeError(f"incomplete non-last snapshot {nm}")
                    partial += 1
                else:
                    n += 1
            nsn.append(n)
        ok += 1
    except Exception as e:
        bad += 1; print("trial", trial, "FAILED:", repr(e)[:200])
print(f"trials {ok+bad}: readable {ok}, unreadable {bad}, last snapshot partial {partial}, complete snapshots per trial {min(nsn) if nsn else 0}-{max(nsn) if nsn else 0}")
