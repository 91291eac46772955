"""The triaxial workflow from one config file, through the lammps module under mpi4py.

    mpirun -np 2 -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS -x LD_LIBRARY_PATH -x PYTHONPATH \\
        python -m demsph.triaxial examples/triaxial_undrained/quick_dense.toml
    python -m demsph.triaxial CONFIG.toml --check      (validate the config and stop)

Stages: the specimen (demsph.specimen, on rank 0), then the example input of the test
(examples/triaxial_undrained/in.triaxial_undrained, examples/triaxial_drained/
in.triaxial_drained, or examples/triaxial_undrained/in.triaxial_undrained_saturated for a
saturated undrained test) with the -var values of tools/run-example.sh: radius expansion,
consolidation (and for the saturated test the fluid settling) as the input has them, the
input stopping before its shearing run (``-var noshear yes``); the driver then runs the
shearing in chunks of ``progress_steps`` steps and prints after each on rank 0 the axial
strain, q, u (undrained), the steps per second and the estimated time to finish.  While
stages 1-2 run (one lmp.file() call), a thread on rank 0 reports every ``heartbeat``
seconds the last thermo step of the LAMMPS log against the stages' total steps (as
recent as LAMMPS has flushed its log).  At the
end it writes RUN_DIR/run.json (config, timings, final state) and, with ``plots = true``,
the plots of demsph.plots into RUN_DIR/plots.  A LAMMPS error during the shearing (e.g.
lost atoms) ends the shearing: run.json gets its message ("error"), the plots are made
of the output written so far, and the exit status is 1.

Config (TOML; the keys, their defaults and meaning are in CONFIG_KEYS below and in
doc/howto_triaxial_workflow.rst):

    [run]      name, test (undrained|drained), fluid (dry|saturated), dir, progress_steps, plots,
               heartbeat, input
    [specimen] n, radius, porosity, seed, scale, diameter, overlap, dm, spacing
    [vars]     any index variable of the input (prep, P, eamax, vshear, nprint, kskel, ...)
    [field]    saturated only: dump_every, dump_format (text|h5), columns, strains

An unknown key, a value of the wrong type or out of range, or a [vars] name the input does
not define stops with an error that names the key.
"""

import argparse
import contextlib
import io
import json
import math
import os
import re
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"

INPUTS = {
    ("undrained", "dry"): EXAMPLES / "triaxial_undrained" / "in.triaxial_undrained",
    ("drained", "dry"): EXAMPLES / "triaxial_drained" / "in.triaxial_drained",
    ("undrained", "saturated"): EXAMPLES / "triaxial_undrained" / "in.triaxial_undrained_saturated",
}

# key: (type(s), default, check, help)
_num = (int, float)
CONFIG_KEYS = {
    "run": {
        "name": (str, "dense", lambda v: re.fullmatch(r"[A-Za-z0-9_.-]+", v) is not None,
                 "run name: output NAME.txt, log.NAME (letters, digits, _ . -)"),
        "test": (str, "undrained", lambda v: v in ("undrained", "drained"), "undrained or drained"),
        "fluid": (str, "dry", lambda v: v in ("dry", "saturated"),
                  "dry, or saturated (SPH pore fluid; undrained only)"),
        "dir": (str, "runs/NAME", lambda v: len(v) > 0,
                "run directory, relative to the config file (NAME is replaced by the name)"),
        "progress_steps": (int, 2000, lambda v: v >= 1, "steps per shearing chunk (one progress line each)"),
        "plots": (bool, True, None, "write the plots of demsph.plots into DIR/plots at the end"),
        "heartbeat": (_num, 15.0, lambda v: v >= 0,
                      "seconds between the progress lines of stages 1-2, from the LAMMPS log (0: none)"),
        "input": (str, "", None, "another LAMMPS input instead of the example's (same variables)"),
    },
    "specimen": {
        "n": (int, 200, lambda v: v >= 10, "number of clumps"),
        "radius": (_num, 12.5e-3, lambda v: v > 0, "inner radius of the membrane [m]"),
        "diameter": (_num, 4.5e-3, lambda v: v > 0, "clump sphere diameter [m]"),
        "overlap": (_num, 0.8, lambda v: 0 < v < 2, "clump sphere overlap (demsph.specimen)"),
        "dm": (_num, 0.87e-3, lambda v: v > 0, "membrane particle diameter [m]"),
        "spacing": (_num, 1.8e-3, lambda v: v > 0, "membrane grid spacing [m]"),
        "porosity": (_num, 0.48, lambda v: 0 < v < 1, "porosity at full size when placed"),
        "scale": (_num, 0.7, lambda v: 0 < v <= 1, "initial size / full size"),
        "seed": (int, 2024, None, "random seed of the placement"),
    },
    "field": {
        "dump_every": (int, 0, lambda v: v >= 0,
                       "saturated: dump the fluid every N shearing steps (0: no dump)"),
        "dump_format": (str, "text", lambda v: v in ("text", "h5"),
                        "text (dump custom) or h5 (dump h5, demsph-h5 layout)"),
        "columns": (str, "id type x y z mass d_demsph_rhobar d_demsph_pf f_und", lambda v: len(v.split()) >= 5,
                    "dump columns (x y z and the pressure column needed)"),
        "strains": (list, [0.01, 0.03, 0.05], lambda v: all(isinstance(e, _num) and 0 <= e for e in v),
                    "axial strains of the pore-pressure maps"),
        "h": (_num, 6.97e-3, lambda v: v > 0, "smoothing length of the maps [m] (the input's h)"),
    },
}
# set by the driver from the specimen: not allowed in [vars]
DRIVER_VARS = ("data", "nrow", "ncol", "first", "H0", "D", "D0", "out", "noshear")
PREPS = ("grain_dense", "grain_prep", "grain_loose")


class ConfigError(ValueError):
    pass


class StageError(RuntimeError):
    """LAMMPS stopped before the shearing (the message is printed on rank 0)."""


def _typename(t):
    if isinstance(t, tuple):
        return "a number"
    return {str: "a string", int: "an integer", bool: "true or false", list: "a list"}[t]


def input_variables(path):
    """{name: default} of the 'variable NAME index VALUE' lines of a LAMMPS input."""
    out = {}
    for line in Path(path).read_text().splitlines():
        m = re.match(r"\s*variable\s+(\S+)\s+index\s+(\"[^\"]*\"|\S+)", line)
        if m:
            out.setdefault(m.group(1), m.group(2).strip('"'))
    return out


def load_config(path):
    """The validated config: dict of sections with every default filled in."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML: {e}") from None
    except OSError as e:
        raise ConfigError(f"{path}: {e}") from None
    cfg = {}
    for sec in raw:
        if sec not in CONFIG_KEYS and sec != "vars":
            raise ConfigError(f"{path}: unknown section [{sec}] (sections: run, specimen, vars, field)")
    for sec, keys in CONFIG_KEYS.items():
        got = raw.get(sec, {})
        if not isinstance(got, dict):
            raise ConfigError(f"{path}: {sec} must be a table [{sec}]")
        c = {}
        for k, v in got.items():
            if k not in keys:
                raise ConfigError(f"{path}: unknown key {sec}.{k} (keys of [{sec}]: {', '.join(keys)})")
            typ, _, check, _ = keys[k]
            ok = isinstance(v, typ) and not (typ in (int, _num) and isinstance(v, bool))
            if not ok:
                raise ConfigError(f"{path}: {sec}.{k} = {v!r} must be {_typename(typ)}")
            if check is not None and not check(v):
                raise ConfigError(f"{path}: {sec}.{k} = {v!r} is not allowed: {keys[k][3]}")
            c[k] = v
        for k, (_, default, _, _) in keys.items():
            c.setdefault(k, default)
        cfg[sec] = c
    run = cfg["run"]
    run["dir"] = run["dir"].replace("NAME", run["name"])
    if run["fluid"] == "saturated" and run["test"] != "undrained":
        raise ConfigError(f"{path}: run.fluid = 'saturated' needs run.test = 'undrained'")
    if run["input"]:
        inp = Path(run["input"])
        inp = inp if inp.is_absolute() else (path.parent / inp)
        if not inp.is_file():
            raise ConfigError(f"{path}: run.input = {run['input']!r}: no such file")
    else:
        inp = INPUTS[(run["test"], run["fluid"])]
    run["input_path"] = str(inp.resolve())
    known = input_variables(inp)
    if "noshear" not in known:
        raise ConfigError(f"{path}: the input {inp} has no 'noshear' variable (needed to run "
                          f"the shearing in chunks)")
    vars_ = raw.get("vars", {})
    if not isinstance(vars_, dict):
        raise ConfigError(f"{path}: vars must be a table [vars]")
    for k, v in vars_.items():
        if k in DRIVER_VARS:
            raise ConfigError(f"{path}: vars.{k} is set by the driver (from [specimen] and [run]); "
                              f"remove it")
        if k not in known:
            raise ConfigError(f"{path}: vars.{k}: the input {inp.name} has no index variable {k!r}")
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            raise ConfigError(f"{path}: vars.{k} = {v!r} must be a number or a string")
        if k == "prep" and v not in PREPS:
            raise ConfigError(f"{path}: vars.prep = {v!r} must be one of {', '.join(PREPS)}")
        if k in ("eamax",) and not (isinstance(v, _num) and 0 < v <= 0.5):
            raise ConfigError(f"{path}: vars.{k} = {v!r} must be a number in (0, 0.5]")
        if k in ("P", "dt", "vshear", "nprint", "nthermo") and not (isinstance(v, _num) and v > 0):
            raise ConfigError(f"{path}: vars.{k} = {v!r} must be a positive number")
    cfg["vars"] = dict(vars_)
    if run["fluid"] != "saturated" and cfg["field"]["dump_every"]:
        raise ConfigError(f"{path}: field.dump_every needs run.fluid = 'saturated' (the dry test has no fluid)")
    cfg["config_path"] = str(path.resolve())
    run["dir_path"] = str((path.parent / run["dir"]).resolve())
    return cfg


def specimen_args(cfg, data):
    """demsph.specimen on this process: {var: value} of its last printed line."""
    from . import specimen
    s = cfg["specimen"]
    argv = ["--out", str(data)]
    for k in ("n", "radius", "diameter", "overlap", "dm", "spacing", "porosity", "scale", "seed"):
        argv += [f"--{k}", repr(s[k])]
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        specimen.main(argv)
    last = buf.getvalue().strip().splitlines()[-1].split()
    assert last[0] == "lmp", last
    return {last[i + 1]: last[i + 2] for i in range(1, len(last) - 1, 3)}


def _fmt_time(s):
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def preparation_steps(cfg):
    """Steps of stages 1-2 (and the fluid settling) from the input's defaults and [vars]."""
    d = input_variables(cfg["run"]["input_path"])
    d.update({k: str(v) for k, v in cfg["vars"].items()})
    try:
        n = int(float(d["ngrow"])) * int(float(d["nrelax"])) + int(float(d["ncons"])) + int(float(d["nfric"]))
        if cfg["run"]["fluid"] == "saturated":
            n += int(float(d.get("nsat", 0)))
        return n
    except (KeyError, ValueError):
        return None


_THERMO_ROW = re.compile(r"^\s*(\d+)\s+[-+0-9.eE]+(\s|$)")


class LogWatcher:
    """Rank 0, while stages 1-2 run inside lmp.file(): every `every` seconds, the last
    thermo step in the LAMMPS log (written as LAMMPS flushes it) as a progress line."""

    def __init__(self, path, total, say, every=15.0):
        import threading
        self.path, self.total, self.say, self.every = Path(path), total, say, every
        self.stop = threading.Event()
        self.t0 = time.time()
        self.last = -1
        self.thread = threading.Thread(target=self._loop, daemon=True)

    def _step(self):
        try:
            with open(self.path, "rb") as f:
                f.seek(0, 2)
                size = f.tell()
                f.seek(max(0, size - 20000))
                lines = f.read().decode(errors="replace").splitlines()
        except OSError:
            return None
        inthermo = False
        step = None
        for line in lines:
            if line.lstrip().startswith("Step "):
                inthermo = True
                continue
            if line.startswith("Loop time"):
                inthermo = False
            m = _THERMO_ROW.match(line) if inthermo else None
            if m:
                step = int(m.group(1))
        return step

    def _loop(self):
        while not self.stop.wait(self.every):
            step = self._step()
            if step is None or step == self.last:
                continue
            self.last = step
            el = time.time() - self.t0
            if self.total and step > 0:
                eta = (self.total - step) * el / step
                self.say(f"[demsph.triaxial] stages 1-2: step {step}/{self.total}  "
                         f"{step / el:6.0f} steps/s  ETA {_fmt_time(max(eta, 0.0))}  (from the log)")
            else:
                self.say(f"[demsph.triaxial] stages 1-2: step {step}, {el:.0f} s")

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.stop.set()
        self.thread.join()
        return False


def run(cfg, out=sys.stdout):
    from mpi4py import MPI
    from lammps import lammps
    comm = MPI.COMM_WORLD
    me = comm.Get_rank()

    def say(msg):
        if me == 0:
            print(msg, file=out, flush=True)

    r = cfg["run"]
    rd = Path(r["dir_path"])
    if me == 0:
        rd.mkdir(parents=True, exist_ok=True)
    comm.Barrier()
    os.chdir(rd)
    name = r["name"]
    t0 = time.time()
    if me == 0:
        try:
            svars = specimen_args(cfg, "data.specimen")
        except Exception as e:       # noqa: BLE001  (reported, then all ranks stop)
            svars = {"error": f"demsph.specimen failed: {e}"}
    else:
        svars = None
    svars = comm.bcast(svars, root=0)
    if "error" in svars:
        raise RuntimeError(svars["error"])
    v = dict(svars)
    v.update({k: (repr(x) if isinstance(x, float) else str(x)) for k, x in cfg["vars"].items()})
    v["out"] = f"{name}.txt"
    v["noshear"] = "yes"
    if r["fluid"] == "saturated":
        v.setdefault("fill", str(EXAMPLES / "triaxial_undrained" / "sph_fill.py"))
        v.setdefault("python", sys.executable)
    args = ["-log", f"log.{name}", "-screen", "none", "-nocite"]
    for k, x in v.items():
        args += ["-var", k, x]
    say(f"[demsph.triaxial] {r['test']} {r['fluid']} test '{name}' on {comm.Get_size()} ranks in {rd}\n"
        f"[demsph.triaxial] specimen: {cfg['specimen']['n']} clumps, H0 {svars['H0']} m "
        f"({time.time() - t0:.1f} s); input {r['input_path']}")
    if me == 0:
        # the equivalent lmp command line (values with spaces would need quotes)
        (rd / "cmdline.txt").write_text("lmp -in " + r["input_path"] + " " + " ".join(
            f"-var {k} {x}" for k, x in v.items()) + "\n")
    comm.Barrier()
    lmp = lammps(cmdargs=args, comm=comm)
    try:
        if not lmp.has_style("pair", "granular/clump"):
            raise RuntimeError("DEMSPH plugin not loaded: is LAMMPS_PLUGIN_PATH set "
                               "(source build/env.sh; mpirun -x LAMMPS_PLUGIN_PATH)?")
        t1 = time.time()
        say("[demsph.triaxial] stages 1-2: radius expansion and consolidation"
            + (" and fluid settling" if r["fluid"] == "saturated" else "")
            + f" (LAMMPS log: log.{name}) ...")
        watch = (LogWatcher(rd / f"log.{name}", preparation_steps(cfg), say, r["heartbeat"])
                 if me == 0 and r["heartbeat"] > 0 else contextlib.nullcontext())
        try:
            with watch:
                lmp.file(r["input_path"])
        except Exception as e:         # noqa: BLE001
            msg = str(e).strip().splitlines()[0]
            say(f"[demsph.triaxial] LAMMPS stopped in stages 1-2: {msg} (log.{name})")
            raise StageError(msg) from None
        s0 = int(lmp.get_thermo("step"))
        tprep = time.time() - t1
        say(f"[demsph.triaxial] prepared in {tprep:.1f} s ({s0} steps, {s0 / max(tprep, 1e-9):.0f} steps/s)")
        nshear = int(round(lmp.extract_variable("nshear")))
        fld = cfg["field"]
        dumpfile = None
        if r["fluid"] == "saturated" and fld["dump_every"]:
            dumpfile = f"field.{'h5' if fld['dump_format'] == 'h5' else 'dump'}"
            style = "h5" if fld["dump_format"] == "h5" else "custom"
            lmp.command(f"dump fld fluid {style} {fld['dump_every']} {dumpfile} {fld['columns']}")
            if style == "custom":
                lmp.command("dump_modify fld sort id format float %.10g")
        undrained = r["test"] == "undrained"
        say(f"[demsph.triaxial] stage 3: {r['test']} shearing, {nshear} steps, in chunks of "
            f"{r['progress_steps']}")
        done = 0
        t2 = time.time()
        error = None
        ea = q = u = ev = float("nan")
        while done < nshear:
            n = min(r["progress_steps"], nshear - done)
            tc = time.time()
            try:
                lmp.command(f"run {n} start {s0} stop {s0 + nshear}")
            except Exception as e:     # noqa: BLE001  (a LAMMPS error: keep what was written)
                error = str(e).strip().splitlines()[0]
                say(f"[demsph.triaxial] LAMMPS stopped in the chunk after step {s0 + done}: {error}")
                break
            dtc = time.time() - tc
            done += n
            sps = n / max(dtc, 1e-9)
            elapsed = time.time() - t2
            eta = (nshear - done) * elapsed / done
            if undrained:
                ea, q, u = (lmp.extract_variable(x) for x in ("eau", "qu", "u"))
                state = f"eps_a {100 * ea:6.3f} %  q {q / 1e3:8.2f} kPa  u {u / 1e3:8.2f} kPa"
            else:
                ea, q, ev = (lmp.extract_variable(x) for x in ("ea", "q", "ev"))
                state = f"eps_a {100 * ea:6.3f} %  q {q / 1e3:8.2f} kPa  eps_v {100 * ev:7.3f} %"
            say(f"[demsph.triaxial] {done:7d}/{nshear} steps  {state}  {sps:6.0f} steps/s  "
                f"ETA {_fmt_time(eta)}")
        tshear = time.time() - t2
        final = {"eps_a": ea, "q": q}
        if error is None:
            if undrained:
                final["u"] = u
                final["largest_abs_eps_v"] = lmp.extract_variable("evmx")
                final["p_eff"] = lmp.extract_variable("ppu")
            else:
                final["eps_v"] = ev
                final["p_eff"] = lmp.extract_variable("pp")
            final["escapes"] = lmp.extract_variable("esc")
            if dumpfile:
                lmp.command("undump fld")
        say(f"[demsph.triaxial] sheared {done} steps in {tshear:.1f} s ({done / max(tshear, 1e-9):.0f} steps/s): "
            + ", ".join(f"{k} {x:.6g}" for k, x in final.items()))
    finally:
        lmp.close()
    comm.Barrier()
    info = {"config": cfg, "specimen": svars, "vars": v, "steps_preparation": s0,
            "steps_shearing": nshear, "time_preparation_s": tprep, "time_shearing_s": tshear,
            "time_total_s": time.time() - t0, "ranks": comm.Get_size(), "final": final,
            "output": v["out"], "dump": dumpfile, "steps_sheared": done, "error": error}
    if me == 0:
        (rd / "run.json").write_text(json.dumps(info, indent=1) + "\n")
        if r["plots"]:
            from . import plots
            pargs = [str(rd / v["out"]), "--out", str(rd / "plots")]
            if dumpfile:
                pargs += ["--snapshots", str(rd / dumpfile), "--h", repr(fld["h"]),
                          "--strains", ",".join(repr(e) for e in fld["strains"])]
                pcol = "f_und" if "f_und" in fld["columns"].split() else "d_demsph_pf"
                pargs += ["--column", pcol]
            try:
                with contextlib.redirect_stdout(io.StringIO()) as buf:
                    plots.main(pargs)
                say("[demsph.triaxial] " + buf.getvalue().strip().replace("\n", "\n[demsph.triaxial] "))
            except (Exception, SystemExit) as e:   # noqa: BLE001  (the run's files stay)
                say(f"[demsph.triaxial] plots failed: {e}")
        say(f"[demsph.triaxial] {'done' if error is None else 'FAILED'} in {_fmt_time(time.time() - t0)}: "
            f"{rd / v['out']}, run.json" + (f" (error: {error})" if error else ""))
    return info


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m demsph.triaxial",
                                 description="triaxial workflow from a TOML config (see the module doc)")
    ap.add_argument("config")
    ap.add_argument("--check", action="store_true", help="validate the config and stop")
    a = ap.parse_args(argv)
    try:
        cfg = load_config(a.config)
    except ConfigError as e:
        print(f"demsph.triaxial: error: {e}", file=sys.stderr)
        return 2
    if a.check:
        print(json.dumps(cfg, indent=1))
        return 0
    try:
        info = run(cfg)
    except StageError:
        return 1
    return 0 if info["error"] is None else 1


if __name__ == "__main__":
    sys.exit(main())
