"""Shared helpers for the DEMSPH test suite.

Tests run LAMMPS through its Python module with the DEMSPH plugin auto-loaded from
LAMMPS_PLUGIN_PATH (set by build/env.sh; tools/run-tests.sh sources it).  Nothing here
skips when the plugin is missing: a missing plugin is a failure.
"""
import os
import signal
import time
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
POTENTIALS = ROOT / "potentials"


def _load_env():
    """Make the suite runnable without sourcing build/env.sh by hand."""
    env_sh = ROOT / "build" / "env.sh"
    if "LAMMPS_PLUGIN_PATH" in os.environ or not env_sh.exists():
        return
    out = subprocess.run(["bash", "-c", f"source {env_sh} && env -0"], capture_output=True,
                         check=True).stdout.decode()
    for item in out.split("\0"):
        if "=" in item:
            k, v = item.split("=", 1)
            os.environ[k] = v


_load_env()

# h5py before any LAMMPS instance: liblammps (loaded RTLD_GLOBAL) links Debian's HDF5 1.10,
# whose symbols would otherwise shadow those of h5py's own HDF5 when h5py is imported later
try:
    import h5py  # noqa: F401,E402
except ImportError:
    pass

from lammps import lammps  # noqa: E402  (after the environment is set)


def new_lammps(logfile="none"):
    """A LAMMPS instance with the DEMSPH styles (raises if the plugin is not loaded)."""
    L = lammps(cmdargs=["-log", logfile, "-screen", "none", "-nocite"])
    if not L.has_style("pair", "granular/clump"):
        L.close()
        raise RuntimeError("DEMSPH plugin not loaded: is LAMMPS_PLUGIN_PATH set (build/env.sh)?")
    return L


@pytest.fixture
def lmp():
    L = new_lammps()
    yield L
    L.close()


# LAMMPS header shared by many tests: SI units, clump property, sphere atoms
HEADER = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
newton {newton}
boundary {boundary}
fix cl all property/atom d2_clump 4 ghost yes
region box block {lo} {hi} {lo} {hi} {lo} {hi}
create_box {ntypes} box
"""


def setup_box(L, lo=-0.02, hi=0.02, ntypes=1, boundary="f f f", newton="on"):
    L.commands_string(HEADER.format(lo=lo, hi=hi, ntypes=ntypes, boundary=boundary,
                                    newton=newton))


def atoms(L, name, dim=3):
    """Local per-atom array sorted by atom ID (serial runs)."""
    tag = L.numpy.extract_atom("id").copy()
    a = np.array(L.numpy.extract_atom(name)).copy()
    order = np.argsort(tag)
    return a[order]


# ---------------------------------------------------------------- analytic clump geometry
def union_volume(R, a):
    """Union of two spheres of radius R at +/- a (doc/model.rst, section 1 formula, l = 2a)."""
    l = 2.0 * a
    return 2.0 * (4.0 / 3.0) * np.pi * R**3 - (np.pi / 12.0) * (4 * R + l) * (2 * R - l) ** 2


def union_inertia_numeric(R, a, rho):
    """Principal inertia (axial, perpendicular) of the union by exact quadrature over discs
    (demsph.clumps.union_properties; independent of the closed forms in demsph_clump.h)."""
    from demsph.clumps import union_properties
    _, ia, ip = union_properties(R, a, rho)
    return ia, ip


def lmp_exe():
    exe = shutil.which("lmp")
    if exe is None:
        raise RuntimeError("lmp not on PATH: source build/env.sh")
    return exe


def clean_mpi_env():
    """Environment for a child mpirun/lmp: once this Python process has initialised MPI (the
    lammps module does, as a singleton), Open MPI/PMIx variables in os.environ would make a
    child mpirun believe it runs inside a job and fail silently.  Drop them."""
    keep = ("OMPI_ALLOW_RUN_AS_ROOT", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM",
            "OMPI_MCA_rmaps_base_oversubscribe")
    env = {}
    for k, v in os.environ.items():
        if k.startswith(("OMPI_", "PMIX_", "PMI_", "OPAL_", "PRTE_")) and k not in keep:
            continue
        env[k] = v
    return env


def run_lmp(input_text, workdir, nprocs=1, variables=None, timeout=600):
    """Run the lmp executable (optionally under mpirun) on an input string; return the log."""
    workdir = Path(workdir)
    (workdir / "in.test").write_text(input_text)
    cmd = [lmp_exe(), "-in", "in.test", "-log", "log.test", "-nocite"]
    for k, v in (variables or {}).items():
        cmd += ["-var", k, str(v)]
    if nprocs > 1:
        cmd = ["mpirun", "-np", str(nprocs), "--oversubscribe",
               "-x", "LAMMPS_PLUGIN_PATH", "-x", "LAMMPS_POTENTIALS", "-x", "LD_LIBRARY_PATH"] + cmd
    p = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=timeout,
                       env=clean_mpi_env())
    if p.returncode != 0:
        raise RuntimeError(f"lmp failed ({p.returncode}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    return (workdir / "log.test").read_text()


def read_dump(path):
    """Read a LAMMPS text dump written with 'modify sort id'; returns dict col -> array."""
    lines = Path(path).read_text().splitlines()
    k = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[k].split()[2:]
    data = np.array([[float(v) for v in l.split()] for l in lines[k + 1:]])
    return {c: data[:, i] for i, c in enumerate(cols)}


def assert_same_run(a, b, xtol=1e-15, frel=1e-9, pf_rtol=1e-10, pf_atol=1e-9):
    """Two dumps (read_dump) of one run on different rank counts: positions to xtol (m),
    forces to frel of the largest |fx|, d_demsph_pf (if dumped) to pf_rtol / pf_atol (Pa)."""
    for k in ("x", "y", "z"):
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=xtol)
    fs = np.abs(a["fx"]).max()
    for k in ("fx", "fy", "fz"):
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=frel * fs)
    if "d_demsph_pf" in a:
        np.testing.assert_allclose(a["d_demsph_pf"], b["d_demsph_pf"], rtol=pf_rtol, atol=pf_atol)


def parse_thermo(log):
    """Thermo rows of a LAMMPS log as a list of dicts (all runs concatenated)."""
    rows, header = [], None
    for line in log.splitlines():
        w = line.split()
        if w and w[0] == "Step":
            header = w
            continue
        if line.startswith("Loop time"):
            header = None
            continue
        if header and len(w) == len(header):
            try:
                rows.append(dict(zip(header, map(float, w))))
            except ValueError:
                pass
    return rows


def kill_session(sid, timeout=30.0):
    """SIGKILL every process of session sid and wait until none is left.  Open MPI puts
    each rank in its own process group (same session as mpirun), so killpg(mpirun) alone
    leaves the ranks writing for a while after the "kill"."""
    def members():
        out = []
        for d in os.listdir("/proc"):
            if not d.isdigit():
                continue
            try:
                stat = open(f"/proc/{d}/stat").read()
            except OSError:
                continue
            fields = stat[stat.rindex(")") + 2:].split()
            # fields[0] state, [3] session id
            if int(fields[3]) == sid and fields[0] != "Z":
                out.append(int(d))
        return out
    t0 = time.time()
    while True:
        pids = members()
        if not pids:
            return
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if time.time() - t0 > timeout:
            raise RuntimeError(f"processes of session {sid} survive SIGKILL: {pids}")
        time.sleep(0.05)

