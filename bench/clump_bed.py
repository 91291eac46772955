#!/usr/bin/env python3
"""Benchmark: DEMSPH one-atom clumps vs LAMMPS's rigid/small two-sphere molecules on one bed.

  python bench/clump_bed.py all      # build + forces + time + report (default)
  python bench/clump_bed.py build    # settle the bed, write the three data files
  python bench/clump_bed.py forces   # step-0 / step-20 force comparison (a) vs (b)
  python bench/clump_bed.py time     # timings, 1 and 2 ranks, --repeat times each
  python bench/clump_bed.py report   # write bench/RESULTS.md from bench/out/*.json

Options: --nclumps N (2000), --steps N (2000), --repeat N (3), --np 1,2, --seed S.
Everything is written to bench/out/ (not in git) except RESULTS.md.
Needs build/env.sh sourced (lmp, mpirun, LAMMPS_PLUGIN_PATH).
"""
import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from demsph.clumps import union_properties  # noqa: E402

HERE = Path(__file__).resolve().parent
OUT = HERE / "out"

D = 4.5e-3
R = 0.5 * D
OV = 0.8
A = 0.5 * (1.0 - OV) * D
RHO = 2650.0
SPACING = 5.45e-3            # lattice spacing of the loose clumps (bounding diameter 5.4 mm)
NXY = 10                     # clumps per row; box side = NXY * SPACING (periodic)
NFLOOR = 12                  # floor spheres per row


# ----------------------------------------------------------------------------- helpers
MASS, IAX, IPERP = union_properties(R, A, RHO)


def fmt(*vals):
    return " ".join(f"{float(v):.17g}" for v in vals)


def lmp_cmd(np_):
    exe = shutil.which("lmp")
    if exe is None:
        sys.exit("lmp not found: source build/env.sh first")
    cmd = [exe]
    if np_ > 1:
        cmd = ["mpirun", "-np", str(np_), "-x", "LAMMPS_PLUGIN_PATH", "-x", "LAMMPS_POTENTIALS",
               "-x", "LD_LIBRARY_PATH"] + cmd
    return cmd


PLUGIN_DIR = None            # --plugin-dir: overrides LAMMPS_PLUGIN_PATH (snapshot, prototype)


def plugin_dir():
    return PLUGIN_DIR or os.environ.get("LAMMPS_PLUGIN_PATH", "")


def plugin_id():
    """md5 and mtime of the DEMSPH plugin used (other engineers may rebuild it meanwhile)."""
    import hashlib
    p = Path(plugin_dir()) / "demsphplugin.so"
    if not p.exists():
        return "missing"
    return f"{p} md5 {hashlib.md5(p.read_bytes()).hexdigest()[:12]} mtime " \
        f"{time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(p.stat().st_mtime))}"


def run_lmp(inp, log, np_=1, **var):
    cmd = lmp_cmd(np_) + ["-in", str(HERE / inp), "-log", str(log), "-screen", "none", "-nocite"]
    for k, v in var.items():
        cmd += ["-var", k, str(v)]
    env = dict(os.environ, LAMMPS_PLUGIN_PATH=plugin_dir())
    t0 = time.time()
    p = subprocess.run(cmd, cwd=OUT, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        tail = Path(log).read_text()[-3000:] if Path(log).exists() else ""
        sys.exit(f"failed: {' '.join(cmd)}\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}\n{tail}")
    return time.time() - t0


def read_data(path):
    """Minimal LAMMPS data file reader: header lines and the sections as arrays."""
    lines = Path(path).read_text().splitlines()
    header, sections, name, rows = [], {}, None, []
    known = {"Atoms", "Velocities", "CL", "Molecules"}
    for line in lines[1:]:
        s = line.split("#")[0].strip()
        key = line.split("#")[0].strip()
        if key in known:
            if name:
                sections[name] = np.array(rows, float)
            name, rows = key, []
            continue
        if not s:
            continue
        if name is None:
            header.append(s)
        else:
            rows.append([float(t) for t in s.split()])
    if name:
        sections[name] = np.array(rows, float)
    box = {}
    for h in header:
        t = h.split()
        if len(t) == 4 and t[2].endswith("lo"):
            box[t[2][0]] = (float(t[0]), float(t[1]))
    return box, sections


# ----------------------------------------------------------------------------- build
def build(args):
    OUT.mkdir(exist_ok=True)
    nz = int(np.ceil(args.nclumps / NXY ** 2))
    L = NXY * SPACING
    # loose lattice of clumps above a floor of frozen spheres (centres at z = R)
    rng = np.random.default_rng(args.seed)
    g = np.array(np.meshgrid(np.arange(NXY), np.arange(NXY), np.arange(nz), indexing="ij"))
    g = g.reshape(3, -1).T[: args.nclumps]
    xc = (g + 0.5) * SPACING
    xc[:, 2] += D + 0.2e-3
    xc[:, :2] += rng.uniform(-0.02e-3, 0.02e-3, size=(len(xc), 2))
    fl = (np.array(np.meshgrid(np.arange(NFLOOR), np.arange(NFLOOR), indexing="ij"))
          .reshape(2, -1).T + 0.5) * (L / NFLOOR)
    zhi = xc[:, 2].max() + SPACING
    n, nf = len(xc), len(fl)
    out = [f"loose clump lattice\n\n{n + nf} atoms\n2 atom types\n",
           f"0 {L:.17g} xlo xhi\n0 {L:.17g} ylo yhi\n0 {zhi:.17g} zlo zhi\n", "Atoms # sphere\n"]
    out += [f"{i + 1} 1 {fmt(2 * (R + A), RHO, *xc[i])}" for i in range(n)]
    out += [f"{n + k + 1} 2 {fmt(D, RHO, fl[k, 0], fl[k, 1], R)}" for k in range(nf)]
    vz = -0.3 + 0.05 * rng.normal(size=n)
    out += ["\nVelocities\n"]
    out += [f"{i + 1} 0 0 {vz[i]:.17g} 0 0 0" for i in range(n)] + \
           [f"{n + k + 1} 0 0 0 0 0 0" for k in range(nf)]
    (OUT / "init.data").write_text("\n".join(out) + "\n")
    print(f"settling {n} clumps on {nf} floor spheres ({args.nfall} + {args.nsettle} steps, "
          f"{args.settle_np} ranks) ...", flush=True)
    t = run_lmp("in.settle.lmp", OUT / "log.settle", np_=args.settle_np, init="init.data",
                out="bed_raw.data", seed=args.seed, nfall=args.nfall, nsettle=args.nsettle)
    print(f"  done in {t:.0f} s")
    convert(OUT / "bed_raw.data")


def convert(raw):
    """Write bed_demsph.data (one atom per clump) and bed_rigid.data + bodies.txt
    (two spheres per clump, mol ID = clump ID; floor spheres mol 0) from the settled bed."""
    box, sec = read_data(raw)
    at = sec["Atoms"]
    at = at[np.argsort(at[:, 0])]
    cl = sec["CL"]
    cl = cl[np.argsort(cl[:, 0])]
    clumps = at[:, 1] == 1
    floor = at[:, 1] == 2
    top = at[clumps, 6].max()
    zhi = top + (R + A) + 2e-3
    box["z"] = (box["z"][0], zhi)
    boxtxt = "".join(f"{box[d][0]:.17g} {box[d][1]:.17g} {d}lo {d}hi\n" for d in "xyz")
    Lx = box["x"][1] - box["x"][0]
    Ly = box["y"][1] - box["y"][0]

    # (a) DEMSPH: as is, v = w = 0, images dropped (positions are inside the box)
    rows = [f"{int(a[0])} {int(a[1])} {fmt(*a[2:7])}" for a in at]
    out = [f"settled clump bed (DEMSPH)\n\n{len(at)} atoms\n2 atom types\n", boxtxt,
           "Atoms # sphere\n"] + rows
    out += ["\nCL\n"] + [f"{int(c[0])} {fmt(*c[1:5])}" for c in cl]
    (OUT / "bed_demsph.data").write_text("\n".join(out) + "\n")

    # (b, c) rigid: sphere atoms (mass = union mass / 2 each), images so that the unwrapped
    # spheres of a body are at x_c +/- a e
    rho_sph = 0.5 * MASS / (4.0 / 3.0 * np.pi * R ** 3)
    rows, mols, bodies = [], [], []
    aid = 0
    for a, c in zip(at[clumps], cl[clumps]):
        x, e = a[4:7], c[1:4]
        cid = int(a[0])
        for s in (1.0, -1.0):
            p = x + s * A * e
            img = [0, 0, 0]
            for d, Ld in ((0, Lx), (1, Ly)):
                lo = box["xy"[d]][0]
                img[d] = int(np.floor((p[d] - lo) / Ld))
                p[d] -= img[d] * Ld
            aid += 1
            rows.append(f"{aid} 1 {fmt(D, rho_sph, *p)} {img[0]} {img[1]} 0")
            mols.append(f"{aid} {cid}")
        I = IPERP * np.eye(3) + (IAX - IPERP) * np.outer(e, e)
        bodies.append(f"{cid} " + fmt(MASS, *x, I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2],
                                      I[1, 2], 0, 0, 0, 0, 0, 0) + " 0 0 0")
    for a in at[floor]:
        aid += 1
        rows.append(f"{aid} 2 {fmt(D, RHO, *a[4:7])} 0 0 0")
        mols.append(f"{aid} 0")
    out = [f"settled clump bed (rigid/small spheres)\n\n{aid} atoms\n2 atom types\n", boxtxt,
           "Atoms # sphere\n"] + rows + ["\nMolecules\n"] + mols
    (OUT / "bed_rigid.data").write_text("\n".join(out) + "\n")
    (OUT / "bodies.txt").write_text(f"{len(bodies)}\n" + "\n".join(bodies) + "\n")
    meta = dict(nclumps=int(clumps.sum()), nfloor=int(floor.sum()), box=box,
                bed_height=float(top), contacts_geom=count_contacts(at, cl, box))
    (OUT / "bed.json").write_text(json.dumps(meta, indent=1))
    print("bed:", meta)


def count_contacts(at, cl, box):
    """Sphere-sphere contacts of the bed (clump-clump and clump-floor), periodic in x, y."""
    clumps = at[:, 1] == 1
    x, e = at[clumps, 4:7], cl[clumps, 1:4]
    sph = np.concatenate([x + A * e, x - A * e])
    body = np.concatenate([np.arange(len(x))] * 2)
    fl = at[at[:, 1] == 2, 4:7]
    allp = np.concatenate([sph, fl])
    allb = np.concatenate([body, -1 - np.arange(len(fl))])
    L = np.array([box["x"][1] - box["x"][0], box["y"][1] - box["y"][0]])
    n = 0
    for k in range(len(sph)):
        d = allp[k + 1:] - sph[k]
        d[:, :2] -= L * np.round(d[:, :2] / L)
        close = np.einsum("ij,ij->i", d, d) < D * D
        close &= allb[k + 1:] != body[k]
        n += int(close.sum())
    return n


# ----------------------------------------------------------------------------- log parsing
def parse_log(path):
    txt = Path(path).read_text()
    r = {}
    m = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                   txt)
    r["loop"], r["procs"], r["steps"], r["atoms"] = float(m[-1][0]), int(m[-1][1]), \
        int(m[-1][2]), int(m[-1][3])
    part = txt[txt.rfind("MPI task timing breakdown"):]
    for sec in ("Pair", "Neigh", "Comm", "Output", "Modify", "Other"):
        mm = re.search(rf"^{sec}\s*\|(.*)$", part, re.M)
        vals = [v.strip() for v in mm.group(1).split("|")]
        if sec == "Other":
            r[sec] = dict(avg=float(vals[1]), pct=float(vals[-1]))
        else:
            r[sec] = dict(avg=float(vals[1]), pct=float(vals[-1]))
    m = re.search(r"Neighbor list builds = (\d+)", part)
    r["nbuilds"] = int(m.group(1)) if m else None
    m = re.search(r"Total # of neighbors = (\d+)", part)
    r["nneigh"] = int(m.group(1)) if m else None
    # thermo columns c_P[1] c_P[2] of in.demsph.lmp
    rows = re.findall(r"^\s+(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", txt, re.M)
    if rows:
        r["nsub"] = float(np.mean([float(t[2]) for t in rows]))
        r["npair"] = float(np.mean([float(t[3]) for t in rows]))
    return r


def contacts_from_local_dump(path):
    """Mean number of rows (sphere-sphere pairs within contact distance) over the dumped steps."""
    counts, lines = [], Path(path).read_text().splitlines()
    for k, l in enumerate(lines):
        if l.startswith("ITEM: NUMBER OF ENTRIES"):
            counts.append(int(lines[k + 1]))
    return float(np.mean(counts)), counts


# ----------------------------------------------------------------------------- forces
def read_dump_steps(path):
    """Text dump -> {step: {col: array}} (sorted by id)."""
    lines = Path(path).read_text().splitlines()
    out, k = {}, 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            n = int(lines[k + 3])
            j = k + 4
            while not lines[j].startswith("ITEM: ATOMS"):
                j += 1
            cols = lines[j].split()[2:]
            data = np.array([[float(v) for v in l.split()] for l in lines[j + 1:j + 1 + n]])
            out[step] = {c: data[:, i] for i, c in enumerate(cols)}
            k = j + 1 + n
        else:
            k += 1
    return out


def forces(args):
    """(a) and (b) on the same bed (at rest, empty contact history), no damping: per-clump total
    force and torque at step 0 (run 0) and after 20 steps."""
    OUT.mkdir(exist_ok=True)
    nst = 20
    run_lmp("in.demsph.lmp", OUT / "log.forces_demsph", data="bed_demsph.data", nsteps=nst,
            damp=0, fdump="forces_demsph.dump", fevery=nst)
    run_lmp("in.rigid.lmp", OUT / "log.forces_rigid", data="bed_rigid.data", bodies="bodies.txt",
            nsteps=nst, pair="granular", fdump="forces_rigid.dump", fevery=nst)
    dem = read_dump_steps(OUT / "forces_demsph.dump")
    rig = read_dump_steps(OUT / "forces_rigid.dump")
    res = {}
    g = np.array([0, 0, -9.81 * MASS])
    for step in sorted(dem):
        a, b = dem[step], rig[step]
        Fa = np.stack([a["fx"], a["fy"], a["fz"]], 1)
        Ta = np.stack([a["tqx"], a["tqy"], a["tqz"]], 1)
        mol = b["mol"].astype(int)
        ids = np.unique(mol)
        xs = np.stack([b["xu"], b["yu"], b["zu"]], 1)
        fs = np.stack([b["fx"], b["fy"], b["fz"]], 1)
        ts = np.stack([b["tqx"], b["tqy"], b["tqz"]], 1)
        Fb, Tb = np.zeros((len(ids), 3)), np.zeros((len(ids), 3))
        for k, m in enumerate(ids):
            sel = mol == m
            xc = xs[sel].mean(axis=0)
            Fb[k] = fs[sel].sum(axis=0)
            Tb[k] = (np.cross(xs[sel] - xc, fs[sel]) + ts[sel]).sum(axis=0)
        assert np.array_equal(ids, a["id"].astype(int))
        # contact force = total - gravity (the dumped forces include fix gravity)
        Fca, Fcb = Fa - g, Fb - g
        dF = np.linalg.norm(Fca - Fcb, axis=1)
        dT = np.linalg.norm(Ta - Tb, axis=1)
        fmag = np.linalg.norm(Fca, axis=1)
        tmag = np.linalg.norm(Ta, axis=1)
        res[step] = dict(dF_max=float(dF.max()), F_rms=float(np.sqrt(np.mean(fmag ** 2))),
                         F_max=float(fmag.max()), dT_max=float(dT.max()),
                         T_rms=float(np.sqrt(np.mean(tmag ** 2))), weight=float(9.81 * MASS))
        print(f"step {step}: max |dF| {dF.max():.3e} N, rms |F_contact| "
              f"{res[step]['F_rms']:.3e} N (ratio {dF.max() / (res[step]['F_rms'] or np.nan):.2e}); "
              f"max |dT| {dT.max():.3e}, rms |T| {res[step]['T_rms']:.3e} N m")
    (OUT / "forces.json").write_text(json.dumps(res, indent=1))


# ----------------------------------------------------------------------------- timings
PATHS = {
    "a": ("DEMSPH granular/clump + nve/clump", "in.demsph.lmp", {}),
    "b": ("rigid/small + pair granular", "in.rigid.lmp", {"pair": "granular"}),
    "c": ("rigid/small + gran/hooke/history", "in.rigid.lmp", {"pair": "hooke"}),
    "d": ("DEMSPH as (a) without damping", "in.demsph.lmp", {"damp": 0}),
    # the built-in paths with Cundall damping keep the bed settled, i.e. the same contacts as (a)
    "e": ("rigid/small + pair granular + damping/cundall 0.7", "in.rigid.lmp",
          {"pair": "granular", "damp": 0.7}),
    "f": ("rigid/small + gran/hooke/history + damping/cundall 0.7", "in.rigid.lmp",
          {"pair": "hooke", "damp": 0.7}),
}


def timings(args):
    """Interleaved: every repeat runs every path at every rank count, so that a change of the
    machine's load hits all paths alike; the report takes the minimum over the repeats.
    --compare TAG=DIR adds path (a) with DIR/demsphplugin.so as key 'a-TAG'."""
    global PLUGIN_DIR
    OUT.mkdir(exist_ok=True)
    nps = [int(v) for v in args.np.split(",")]
    tfile = OUT / "timings.json"
    paths = [(k, None) for k in args.paths.split(",")]
    for item in args.compare:
        tag, d = item.split("=", 1)
        paths.append((f"a-{tag}", d))
    res = json.loads(tfile.read_text()) if tfile.exists() and args.append else {}
    main_dir = PLUGIN_DIR
    res["meta"] = dict(plugin_before=plugin_id(), git=git_rev(), start=time.ctime(),
                       steps=args.steps, repeat=args.repeat)
    for key, d in paths:
        if d:
            PLUGIN_DIR = d
            res["meta"][f"plugin_{key}"] = plugin_id()
            PLUGIN_DIR = main_dir
    for rep in range(args.repeat):
        for np_ in nps:
            for key, d in paths:
                name, inp, var = PATHS[key[0]]
                PLUGIN_DIR = d or main_dir
                log = OUT / f"log.{key}.np{np_}.r{rep}"
                if inp == "in.demsph.lmp":
                    v = dict(data="bed_demsph.data", nsteps=args.steps, damp=var.get("damp", 0.7),
                             thevery=max(1, args.steps // 10))
                else:
                    v = dict(data="bed_rigid.data", bodies="bodies.txt", nsteps=args.steps,
                             cdump=f"contacts.{key}.np{np_}.dump", cflag=int(rep == 0),
                             cevery=max(1, args.steps // 10), **var)
                run_lmp(inp, log, np_=np_, **v)
                PLUGIN_DIR = main_dir
                r = parse_log(log)
                if inp != "in.demsph.lmp" and rep == 0:
                    r["contacts"], r["contacts_first_last"] = contacts_from_local_dump(
                        OUT / f"contacts.{key}.np{np_}.dump")
                res.setdefault(f"{key}.np{np_}", [])
                if rep == 0:
                    res[f"{key}.np{np_}"] = []
                res[f"{key}.np{np_}"].append(r)
                print(f"rep{rep} np{np_} {key}: loop {r['loop']:.3f} s  pair {r['Pair']['avg']:.3f}"
                      f"  neigh {r['Neigh']['avg']:.3f}  comm {r['Comm']['avg']:.3f}"
                      f"  modify {r['Modify']['avg']:.3f}", flush=True)
                res["meta"]["plugin_after"] = plugin_id()
                tfile.write_text(json.dumps(res, indent=1))
    if res["meta"]["plugin_after"] != res["meta"]["plugin_before"]:
        print("WARNING: the DEMSPH plugin changed during the timings: rerun (or use "
              "--plugin-dir with a copy)")


# ----------------------------------------------------------------------------- report
def cpu_model():
    for l in Path("/proc/cpuinfo").read_text().splitlines():
        if l.startswith("model name"):
            return l.split(":", 1)[1].strip()
    return platform.processor()


def report(args):
    meta = json.loads((OUT / "bed.json").read_text())
    tim = json.loads((OUT / "timings.json").read_text())
    frc = json.loads((OUT / "forces.json").read_text()) if (OUT / "forces.json").exists() else {}
    N = meta["nclumps"]
    lines = ["# Clump bed benchmark: DEMSPH vs LAMMPS rigid/small", "",
             "Generated by `python bench/clump_bed.py report` from `bench/out/*.json`.", "",
             "## Machine", "",
             f"- `nproc`: {os.cpu_count()}; CPU: {cpu_model()}",
             f"- {platform.platform()}; LAMMPS 4Feb2025 (`lmp` of build/env.sh)",
             f"- DEMSPH: git {tim.get('meta', {}).get('git', git_rev())}; plugin "
             f"{tim.get('meta', {}).get('plugin_before', '?')}"
             + ("" if tim.get("meta", {}).get("plugin_before") == tim.get("meta", {}).get(
                 "plugin_after") else " (CHANGED during the timings!)"),
             f"- timings started {tim.get('meta', {}).get('start', '?')}",
             "- timings are the minimum of the repeats (another engineer shared the 2 cores)", "",
             "## System", "",
             f"- {N} two-sphere clumps (D = 4.5 mm, overlap 0.8, rho = 2650, union mass "
             f"{MASS:.5g} kg) settled under gravity on a floor of {meta['nfloor']} frozen spheres, "
             f"periodic in x and y (box {1e3 * (meta['box']['x'][1] - meta['box']['x'][0]):.1f} mm"
             f" square, bed height {1e3 * meta['bed_height']:.1f} mm)",
             "- kn = kt = 5e6 N/m, mu = 0.5, no viscous damping; dt = 2e-6 s; skin 0.45 mm, "
             "neighbor check every step; `processors * * 1`",
             "- (a) DEMSPH: 1 atom per clump, `pair_style granular/clump`, `fix nve/clump damp 0.7`,"
             " `fix gravity`",
             "- (b) 2 sphere atoms per clump, `fix rigid/small molecule infile` (exact union mass "
             "and inertia), `neigh_modify exclude molecule/intra all`, `pair_style granular` "
             "`hooke 5e6 0 tangential linear_history 5e6 0 0.5 damping mass_velocity`, same gravity",
             "- (c) as (b) with `pair_style gran/hooke/history 5e6 5e6 0 0 0.5 0`",
             "- (d) as (a) without local damping (the undamped physics of (b), (c))",
             "- (e), (f) as (b), (c) plus `fix damping/cundall 0.7 0.7` on the sphere atoms "
             "(summed into the bodies by rigid/small): the bed stays settled, with the contacts "
             "of (a)",
             f"- sphere-sphere contacts in the bed at step 0 (geometric count): "
             f"{meta['contacts_geom']}", ""]
    steps = None
    table = ["| path | ranks | loop time (s) | us / clump-step | vs (a) | Pair % | Neigh % | "
             "Comm % | Modify % | Other+Output % | contacts | pair ns / contact-step |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    best = {}
    extra_meta = []
    for key in ("a", "b", "c", "d", "e", "f"):
        for np_ in (1, 2):
            runs = tim.get(f"{key}.np{np_}") if key else None
            if not runs:
                continue
            r = min(runs, key=lambda q: q["loop"])
            best[(key, np_)] = r
    for np_ in (1, 2):
        for key in ("a", "b", "c", "d", "e", "f"):
            r = best.get((key, np_))
            if r is None:
                continue
            steps = r["steps"]
            base = best.get(("a", np_))
            contacts = r.get("nsub") if key in ("a", "d") else tim[f"{key}.np{np_}"][0].get("contacts")
            pair_t = min(q["Pair"]["avg"] for q in tim[f"{key}.np{np_}"])
            per_contact = pair_t * np_ / (steps * contacts) * 1e9 if contacts else float("nan")
            table.append(
                f"| ({key}) {PATHS[key][0]} | {np_} | {r['loop']:.3f} | "
                f"{r['loop'] * np_ / (steps * N) * 1e6:.3f} (x{np_} cores) | "
                f"{r['loop'] / base['loop']:.2f} | {r['Pair']['pct']:.1f} | {r['Neigh']['pct']:.1f} | "
                f"{r['Comm']['pct']:.1f} | {r['Modify']['pct']:.1f} | "
                f"{r['Other']['pct'] + r['Output']['pct']:.1f} | {contacts:.0f} | "
                f"{per_contact:.1f} |")
    tags = sorted({k.split(".")[0][2:] for k in tim if k.startswith("a-")})
    for tag in tags:
        for np_ in (1, 2):
            runs = tim.get(f"a-{tag}.np{np_}")
            if not runs or ("a", np_) not in best:
                continue
            r = min(runs, key=lambda q: q["loop"])
            base = best[("a", np_)]
            fast = min(best[(k, np_)]["loop"] for k in ("b", "c") if (k, np_) in best)
            pair_t = min(q["Pair"]["avg"] for q in runs)
            table.append(
                f"| (a) {tag} | {np_} | {r['loop']:.3f} | "
                f"{r['loop'] * np_ / (steps * N) * 1e6:.3f} (x{np_} cores) | "
                f"{r['loop'] / base['loop']:.2f} | "
                f"{r['Pair']['pct']:.1f} | {r['Neigh']['pct']:.1f} | {r['Comm']['pct']:.1f} | "
                f"{r['Modify']['pct']:.1f} | {r['Other']['pct'] + r['Output']['pct']:.1f} | "
                f"{r['nsub']:.0f} | "
                f"{pair_t * np_ / (steps * r['nsub']) * 1e9 if r['nsub'] else float('nan'):.1f} |")
            extra_meta.append(f"- (a) {tag}, {np_} rank(s): the faster built-in path takes "
                              f"{fast / r['loop']:.2f}x its time")
        extra_meta.append(f"- (a) {tag}: plugin {tim['meta'].get(f'plugin_a-{tag}', '?')}")
    lines += [f"## Timings ({steps} steps, min over the repeats)", ""] + table + [""] + extra_meta
    lines += [""]
    lines += ["- us / clump-step = loop time x ranks / (steps x clumps), i.e. core-time per "
              "clump and step; 'vs (a)' = loop time ratio to (a) at the same rank count",
              "- pair ns / contact-step = Pair time (avg over ranks) x ranks / (steps x "
              "sphere-sphere contacts); contacts: (a) mean of DEMSPH's sub-contact count "
              "(`compute pair granular/clump`) over the thermo outputs, (b)/(c) mean of the "
              "`compute pair/local` rows (sphere pairs closer than D) every steps/10 steps "
              "(in rep 0; these runs have no damping, so their bed loosens and loses contacts)",
              ""]
    for np_ in (1, 2):
        if ("a", np_) in best and ("b", np_) in best and ("c", np_) in best:
            fast = min(best[("b", np_)]["loop"], best[("c", np_)]["loop"])
            lines.append(f"- {np_} rank(s): speed-up of (a) over the faster undamped built-in "
                         f"path: {fast / best[('a', np_)]['loop']:.2f}x (target >= 2x)")
        if ("a", np_) in best and ("e", np_) in best and ("f", np_) in best:
            fast = min(best[("e", np_)]["loop"], best[("f", np_)]["loop"])
            lines.append(f"- {np_} rank(s): same physics (damped, same contacts): speed-up of (a) "
                         f"over the faster damped built-in path: "
                         f"{fast / best[('a', np_)]['loop']:.2f}x (target >= 2x)")
        if ("d", np_) in best and ("b", np_) in best and ("c", np_) in best:
            fast = min(best[("b", np_)]["loop"], best[("c", np_)]["loop"])
            lines.append(f"- {np_} rank(s): same physics (undamped): speed-up of (d) over the "
                         f"faster undamped built-in path: {fast / best[('d', np_)]['loop']:.2f}x")
    lines.append("")
    if frc:
        lines += ["## Forces (a) vs (b) on the same configuration", "",
                  "Bed at rest, empty contact history (data files carry none), no damping in (a). "
                  "Per-clump contact force = total force - gravity; for (b) the sum over the two "
                  "spheres of each molecule, torque = sum (x_s - x_c) x f_s + t_s.", "",
                  "| step | max abs dF (N) | rms abs F (N) | max dF / rms F | max abs dT (N m) | "
                  "rms abs T (N m) | max dT / rms T |", "|---|---|---|---|---|---|---|"]
        for step, q in sorted(frc.items(), key=lambda kv: int(kv[0])):
            q = dict(q, F_rms=q["F_rms"] or float("nan"), T_rms=q["T_rms"] or float("nan"))
            lines.append(f"| {step} | {q['dF_max']:.3e} | {q['F_rms']:.3e} | "
                         f"{q['dF_max'] / q['F_rms']:.2e} | {q['dT_max']:.3e} | {q['T_rms']:.3e} | "
                         f"{q['dT_max'] / q['T_rms']:.2e} |")
        lines += ["", f"(clump weight: {9.81 * MASS:.3e} N)", ""]
    lines += ["## Reproduce", "", "```", "source build/env.sh",
              f"python bench/clump_bed.py all --nclumps {N} --steps {steps} --repeat {args.repeat}",
              "# as run here: with a copy of the plugin, so that a rebuild of build/ during",
              "# the timings cannot mix two versions",
              "mkdir -p /tmp/snap && cp build/demsphplugin.so /tmp/snap/",
              "python bench/clump_bed.py build --plugin-dir /tmp/snap",
              "python bench/clump_bed.py forces --plugin-dir /tmp/snap",
              f"python bench/clump_bed.py time --steps {steps} --repeat {args.repeat} "
              "--plugin-dir /tmp/snap",
              "python bench/clump_bed.py report",
              "```", "",
              "or step by step: `build`, `forces`, `time`, `report` (see bench/README.md). "
              "The LAMMPS commands run are", "", "```",
              "cd bench/out",
              "mpirun -np 2 -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS lmp -in ../in.settle.lmp "
              "-var init init.data -var out bed_raw.data -var seed 12345 -var nfall 60000 "
              "-var nsettle 40000",
              f"lmp -in ../in.demsph.lmp -var data bed_demsph.data -var nsteps {steps} -var damp 0.7",
              f"lmp -in ../in.demsph.lmp -var data bed_demsph.data -var nsteps {steps} -var damp 0"
              "    # (d)",
              f"lmp -in ../in.rigid.lmp -var data bed_rigid.data -var bodies bodies.txt "
              f"-var nsteps {steps} -var pair granular",
              f"lmp -in ../in.rigid.lmp -var data bed_rigid.data -var bodies bodies.txt "
              f"-var nsteps {steps} -var pair hooke",
              "# and the same with mpirun -np 2 -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS lmp ...",
              "```", ""]
    extra = HERE / "RESULTS_notes.md"
    if extra.exists():
        lines += [extra.read_text()]
    (HERE / "RESULTS.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def git_rev():
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True,
                             text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "src"], cwd=HERE.parent,
                               capture_output=True, text=True).stdout.strip()
        return rev + (" (src/ modified)" if dirty else "")
    except OSError:
        return "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("what", nargs="?", default="all",
                    choices=["all", "build", "forces", "time", "report"])
    ap.add_argument("--nclumps", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--np", default="1,2", help="rank counts for the timings")
    ap.add_argument("--seed", type=int, default=12345)
    ap.add_argument("--nfall", type=int, default=60000)
    ap.add_argument("--nsettle", type=int, default=40000)
    ap.add_argument("--settle-np", type=int, default=2)
    ap.add_argument("--append", action="store_true", help="keep earlier timings.json entries")
    ap.add_argument("--compare", action="append", default=[], metavar="TAG=DIR",
                    help="time: also run (a) with DIR/demsphplugin.so (e.g. a prototype), "
                    "interleaved with the others; reported as '(a) TAG'")
    ap.add_argument("--paths", default="a,b,c,d,e,f", help="time: which paths to run (d = (a) "
                    "without local damping, the same undamped physics as (b) and (c))")
    ap.add_argument("--plugin-dir", help="directory of demsphplugin.so to use (default: "
                    "$LAMMPS_PLUGIN_PATH); e.g. a copy, so that a rebuild cannot interfere")
    args = ap.parse_args()
    global PLUGIN_DIR
    PLUGIN_DIR = args.plugin_dir or os.environ.get("LAMMPS_PLUGIN_PATH", "")
    if args.what in ("all", "build"):
        build(args)
    if args.what in ("all", "forces"):
        forces(args)
    if args.what in ("all", "time"):
        timings(args)
    if args.what in ("all", "report"):
        report(args)


if __name__ == "__main__":
    main()
