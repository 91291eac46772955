#!/usr/bin/env python3
"""Terzaghi 1-D consolidation of a saturated grain column with a drained top (fix sph/open).

  python bench/terzaghi.py [--nc 4 6 8] [--nprocs 1]     -> bench/RESULTS_terzaghi.md
  python bench/terzaghi.py --wallsolid auto ...          -> bench/RESULTS_terzaghi_wallsolid.md
  python bench/terzaghi.py --wall image ...              -> bench/RESULTS_terzaghi_image.md

Scene (all three runs share it; doc/terzaghi.rst):
  grains: single spheres D = 4.5 mm (Table-3 sphere size), 2650 kg/m3, on a simple-cubic
          lattice, 4 x 4 columns (periodic x, y: laterally confined by symmetry) and NL = 12
NP = 3          # grain layers above the drained plane (the porous platen)
          layers, preloaded by sigma0 (lattice spacing a = D - F0/kn, bottom layer
          F0/kn into the wall: in equilibrium at the start), kn = kt = 1e3 N/m (scaled down
          from the paper's 5e6 so that the skeleton is as compressible as the SPH fluid
          storage: m_v ~ a / kn ~ 4.5e-6 1/Pa, see below), friction 0.5;
          bottom wall fix wall/clump zplane 0 (undrained: boundary particles below z = 0);
          the load is a dead load on the top layer (a frictionless loading plate of no mass):
          sigma0 -> sigma0 + dsigma at t = 0.
  fluid:  SPH (pair sph/porous) h = 6 mm, dx = L / nc (nc = 4, 6, 8: h/dx = 1.33, 2, 2.67),
          rho0 = 1000, c0 = 20 m/s (K_f = rho0 c0^2 = 4e5 Pa), mu = 0.32 Pa s (a viscous pore
          fluid, as centrifuge modellers use: the scaling factor against water is 320, so that
          c_v = k / (gamma_w (m_v + n / K_f)) ~ 0.03 m2/s and the consolidation of the 54 mm
          column takes ~ H^2 / c_v ~ 0.1 s ~ 2000 steps of 5e-5 s); drag fix sph/drag
          (Ergun; open skip, its default: no drag on the platen grains beyond the plane);
          drained top: fix sph/open plane z at H (three grain layers above it: the porous
          platen), pressure pback (the initial pressure), buffer: all the fluid above it.
  k:      Darcy run on the same lattice in a fully periodic cube, fixed grains, body force b on
          the fluid: K = k / gamma_w = q / (rho_f b), q = fluid momentum / (rho0 V).
  m_v:    drained oedometric step of the same column without fluid (local damping 0.7):
          m_v = settlement / (H dsigma).
  series: c_v = K / (m_v + n / K_f), T_v = c_v t / H^2, u0 = dsigma m_v / (m_v + n / K_f),
          u(z,t) = u0 sum_m 4 / ((2m+1) pi) sin((2m+1) pi (H - z) / (2H)) exp(-(2m+1)^2 pi^2 T_v / 4)
          (z from the undrained base), settlement S(t) = m_v H [dsigma - u0 (1 - U(T_v))].
"""
import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

D = 4.5e-3
R = D / 2
RHO_S = 2650.0
KN = 1.0e3
NCOL = 4
NL = 12
NP = 3          # grain layers above the drained plane (the porous platen)
SIG0 = 1000.0
DSIG = 2000.0
H_SPH = 6e-3    # smoothing length, fixed (1.33 D): the resolution study refines dx at fixed h
HDX = None      # or h = HDX dx (refining h with dx, h -> D: see doc/terzaghi.rst)
RHO0 = 1000.0
C0 = 20.0
MU = 0.32
DT = 5e-5
TV_MIN = 0.05   # errors are taken from T_v = 0.05 on
DAMP = 0.2      # Cundall local damping of the grains (quasi-static loading)
NRUN = 2400     # steps of the consolidation run (T_v ~ 1.9 for the 9 layers below the plane)
NRAMP = 200     # the load rises linearly over 200 steps (0.01 s, about one period of the column)
F0 = SIG0 * 0.0   # placeholder, set in geometry()


def geometry():
    """Lattice spacing a (preloaded contacts), column height H, box width L."""
    # the lattice spacing solves a = D - sigma0 a^2 / kn (each vertical contact carries F0 = sigma0 a^2)
    a = D
    for _ in range(50):
        a = D - SIG0 * a * a / KN
    F0 = SIG0 * a * a
    dw = F0 / KN                     # overlap with the bottom wall
    L = NCOL * a
    z0 = R - dw                      # centre of the bottom layer
    ztop = z0 + (NL - 1) * a + R     # top of the top layer
    zmon = z0 + (NL - NP - 1) * a    # centre of the last layer below the drained plane
    H = zmon + 0.5 * a               # the drained plane: drainage length from the wall
    return dict(a=a, F0=F0, dw=dw, L=L, H=H, z0=z0, ztop=ztop, zmon=zmon,
                n=1 - (math.pi / 6) * D**3 / a**3)


def _run(inp, wd, nprocs=1):
    from conftest import run_lmp
    t0 = time.time()
    log = run_lmp(inp, wd, nprocs)
    return log, time.time() - t0


def _rows(log):
    from conftest import parse_thermo
    return parse_thermo(log)


GRAINS = r"""
variable a equal {a}
lattice custom {a} a1 1 0 0 a2 0 1 0 a3 0 0 1 basis 0.5 0.5 0.0 origin 0 0 $({z0}/{a})
region gr block 0 {L} 0 {L} 0 $({z0}+({nl}-0.5)*{a}) units box
create_atoms 3 region gr
set type 3 diameter {D}
set type 3 density {rhos}
group grains type 3
variable ztop equal {z0}+({nl}-1)*{a}
variable istop atom (type==3)*(z>v_ztop-0.25*{a})
group top variable istop
variable ismon atom (type==3)*(abs(z-{zmon})<0.25*{a})
group mon variable ismon
"""

DRY = r"""
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
region box block 0 {L} 0 {L} -0.01 0.1 units box
create_box 3 box
{grains}
pair_style granular/clump property none
pair_coeff * * kn {kn} kt {kn} mu 0.5
fix floor grains wall/clump kn {kn} kt {kn} mu 0.5 zplane 0 NULL property none
fix move grains nve/clump damp 0.7 property none
variable F equal {F0}
variable nF equal -v_F
fix load top addforce 0 0 v_nF
compute zt mon reduce ave z
thermo_style custom step c_zt
thermo_modify format float %.12g
thermo 500
timestep {dt}
run 2000
variable z0 equal $(c_zt:%.15g)
variable F equal {F1}
run 6000
print "SETTLE $(v_z0-c_zt:%.12g)"
"""


def oedometer(dsig=DSIG):
    """Drained (dry) oedometric step sigma0 -> sigma0 + dsig: m_v = S / (H dsig)."""
    g = geometry()
    inp = DRY.format(grains=GRAINS.format(a=g["a"], z0=g["z0"], L=g["L"], nl=NL, D=D, rhos=RHO_S, zmon=g["zmon"]),
                     L=g["L"], kn=KN, F0=g["F0"], F1=g["F0"] + dsig * g["a"]**2, dt=DT)
    with tempfile.TemporaryDirectory() as wd:
        log, t = _run(inp, wd)
    S = float(next(l.split()[1] for l in log.splitlines() if l.startswith("SETTLE")))
    # linear springs in series below the monitored layer: its contacts + the wall contact
    S_th = dsig * g["a"]**2 * (NL - NP) / KN
    return dict(S=S, S_lattice=S_th, m_v=S / (g["zmon"] * dsig), wall_s=t)


HEAD = r"""
units si
atom_style sphere
atom_modify map array
boundary p p {zb}
comm_modify vel yes
region box block 0 {L} 0 {L} {zlo} {zhi} units box
create_box 3 box
"""

# fixed grains of type 4 continuing the lattice below the bottom wall (no contacts, no drag,
# not integrated): the porosity of the fluid next to the wall is then the column's (else the
# kernel reaches into a grain-free zone there, which stores fluid without a skeleton)
IMAGE_GRAINS = r"""
region gimg block 0 {L} 0 {L} {zlo} 0 units box
create_atoms 4 region gimg
set type 4 diameter {D}
set type 4 density {rhos}
"""
IMAGE = False   # True: see bench/RESULTS_terzaghi.md, notes
PBACK = None     # pair sph/porous pback and fix sph/open's pressure of the column (--pback; None: B = rho0 c0^2/7)
WALLSOLID = 0.0  # pair sph/porous wallsolid of the consolidation column (--wallsolid; auto: 1 - n)
WALL = "extrapolate"  # pair sph/porous wall of the consolidation column (--wall; image: the wall
                      # an image of the fluid's number density and porosity)

SPH = r"""
pair_style hybrid/overlay granular/clump property none sph/porous h {h} rho0 {rho0} c0 {c0} mu {mu} wall {wall} gravity 0 0 0 pback {pback} property none wallsolid {ws}
pair_coeff 3 3 granular/clump kn {kn} kt {kn} mu 0.5
pair_coeff * * sph/porous {roles}
neighbor $(0.15*{dx}) bin
neigh_modify delay 0 every 1 check yes
"""


def _periodic_bed(nc):
    """Input of the fully periodic cube of NCOL^3 lattice grains and saturated fluid at
    spacing L / nc (the bed of darcy() and affine_storage()); returns (input, L)."""
    g = geometry()
    L, dx = g["L"], g["L"] / nc
    h = HDX * dx if HDX else H_SPH
    inp = HEAD.format(zb="p", L=L, zlo=0, zhi=L)
    inp += GRAINS.format(a=g["a"], z0=0.5 * g["a"], L=L, nl=NCOL, D=D, rhos=RHO_S, zmon=-1)
    inp += f"""
lattice sc {dx} origin 0.5 0.5 0.5
create_atoms 1 box
group fluid type 1
set group fluid diameter 1e-4
set group fluid mass $({RHO0}*{dx}^3)
""" + SPH.format(h=h, rho0=RHO0, c0=C0, mu=MU, pback=RHO0 * C0**2 / 7, kn=KN, dx=dx,
                 roles="fluid boundary solid", ws=0, wall="extrapolate") + f"""
set_sph fluid saturate density {RHO0}
"""
    return inp, L


def darcy(nc, b=1.0, steps=600, nprocs=1):
    """Fully periodic cube of NCOL^3 fixed grains and fluid, body force b along z:
    K = k / gamma_w = q / (rho0 b)."""
    g = geometry()
    inp, L = _periodic_bed(nc)
    inp += f"""fix drag grains sph/drag property none
fix g fluid gravity {b} vector 0 0 1
fix nf fluid nve
variable pz atom mass*vz
compute pz fluid reduce sum v_pz
variable ma atom mass
compute mf fluid reduce sum v_ma
thermo_style custom step c_pz c_mf f_drag[3]
thermo_modify format float %.12g
thermo 20
timestep {DT}
run {steps}
"""
    with tempfile.TemporaryDirectory() as wd:
        log, t = _run(inp, wd, nprocs)
    rows = _rows(log)
    last = [r for r in rows if r["Step"] >= steps // 2]
    q = np.mean([r["c_pz"] for r in last]) / (RHO0 * L**3)
    K = q / (RHO0 * b)
    # the grains' drag balances the fluid's body force: check
    fb = rows[-1]["c_mf"] * b
    return dict(K=K, q=q, drag_over_body=rows[-1]["f_drag[3]"] / fb, wall_s=t, n=g["n"])


def affine_storage(nc, strains=(1e-3, 2e-3), nprocs=1):
    """The fluid's storage in the bed: the fully periodic cube of darcy() (grains and fluid at
    rest), compressed along z by the strain e with every atom moved affinely (change_box
    remap), so that no fluid moves relative to the grains.  Incompressible grains: the pore
    volume falls by e V, so rho_f / rho0 = n / (n - e) and the Tait pressure rises by
    B [(n / (n - e))^7 - 1] ~ K_f e / n: the storage n / K_f of c_v.  Returns, per strain,
    the measured mean pressure rise of the fluid and that value."""
    n = geometry()["n"]
    B = RHO0 * C0**2 / 7
    inp, _ = _periodic_bed(nc)
    inp += f"""variable pa atom d_demsph_pf
compute pf fluid reduce ave v_pa
variable vol equal vol
thermo_style custom step c_pf v_vol
thermo_modify format float %.15g
run 0
"""
    prev = 1.0
    for e in strains:
        inp += f"change_box all z scale {(1 - e) / prev!r} remap\nrun 0\n"
        prev = 1 - e
    with tempfile.TemporaryDirectory() as wd:
        log, t = _run(inp, wd, nprocs)
    rows = [r for r in _rows(log) if "c_pf" in r]
    p0, V0 = rows[0]["c_pf"], rows[0]["v_vol"]
    out = []
    for r, e in zip(rows[1:], strains):
        assert abs(1 - r["v_vol"] / V0 - e) < 1e-9
        out.append(dict(e=e, dp=r["c_pf"] - p0, dp_theory=B * ((n / (n - e))**7 - 1), dp_linear=RHO0 * C0**2 * e / n))
    return out


CONS_SETUP = r"""
{image}
variable zp equal {zp}
lattice sc {dx} origin 0.5 0.5 0.5
region fl block 0 {L} 0 {L} 0 {zf} units box
region wb block 0 {L} 0 {L} $(-2*{h}) 0 units box
create_atoms 1 region fl
create_atoms 2 region wb
group fluid type 1
group bnd type 2
set type 1 diameter 1e-4
set type 2 diameter 1e-4
set type 1 mass $({rho0}*{dx}^3)
set type 2 mass $({rho0}*{dx}^3)
{sph}
set_sph all saturate boundary $({dx}^3)
"""
CONS_FIXES = r"""
fix drag grains sph/drag property none
fix floor grains wall/clump kn {kn} kt {kn} mu 0.5 zplane 0 NULL property none
variable F equal {F}
variable nF equal -v_F
fix load top addforce 0 0 v_nF
fix ng grains nve/clump damp {damp} property none
fix nf fluid nve
fix open fluid sph/open plane z {zp} side above pressure {pback} buffer {T} every 20
compute zt mon reduce ave z
variable ub atom (z<{zb})*(d_demsph_pf-{pback})
variable nb atom (z<{zb})
compute ub fluid reduce sum v_ub v_nb
variable ubase equal c_ub[1]/c_ub[2]
variable ma atom mass
compute mf fluid reduce sum v_ma
thermo_style custom step c_zt v_ubase c_mf f_open[1] f_open[2] f_open[3]
thermo_modify format float %.15g
thermo {every}
timestep {dt}
"""
CONS_LOAD = r"""
variable ztr equal v_z0-c_zt
thermo_style custom step c_zt v_ubase c_mf f_open[1] f_open[2] f_open[3] v_ztr f_open[6]
thermo_modify format float %.15g
variable F equal {F1}
"""
CONS = CONS_SETUP + CONS_FIXES + r"""
run {nsettle}
variable z0 equal $(c_zt:%.15g)
print "Z0 $(c_zt:%.17g)"
reset_timestep 0
variable pe atom d_demsph_pf-{pback}
compute ch fluid chunk/atom bin/1d z 0 {dz} bound z 0 {H} units box
fix prof fluid ave/chunk 1 1 {pevery} ch v_pe file prof.txt
""" + CONS_LOAD + r"""
{mid}
run {nrun}
{tail}
"""
RESTART2 = r"""
read_restart mid.restart
comm_modify vel yes
{sph}
""" + CONS_FIXES + r"""
variable z0 equal {z0}
""" + CONS_LOAD + r"""
run {nrun}
"""


def consolidation(nc, nrun=None, nprocs=1, every=50, nsettle=600, mid="", tail="", keep=None, damp=DAMP,
                  nramp=NRAMP, image=IMAGE):
    g = geometry()
    L, H = g["L"], g["H"]
    dx = L / nc
    h = HDX * dx if HDX else H_SPH
    zp = H
    zf = g["ztop"] + h               # fluid up to h above the grains
    T = zf - zp + 2 * h              # buffer: all the fluid above the plane
    pback = RHO0 * C0**2 / 7 if PBACK is None else PBACK
    if nrun is None:
        nrun = NRUN
    inp = HEAD.format(zb="f", L=L, zlo=-2 * h - 0.2 * dx, zhi=zp + T + 4 * h).replace(
        "create_box 3 box", "create_box 4 box")
    inp += GRAINS.format(a=g["a"], z0=g["z0"], L=L, nl=NL, D=D, rhos=RHO_S, zmon=g["zmon"])
    F1 = "{}+({}-{})*((step<{n})*step/{n}+(step>={n}))".format(g["F0"], g["F0"] + DSIG * g["a"]**2,
                                                               g["F0"], n=nramp)
    kw = dict(zp=zp, dx=dx, L=L, T=T, zf=zf, rho0=RHO0, h=h, kn=KN, F=g["F0"], F1=F1,
              sph=SPH.format(h=h, rho0=RHO0, c0=C0, mu=MU, pback=pback, kn=KN, dx=dx,
                             roles="fluid boundary solid solid", ws=WALLSOLID, wall=WALL),
              pback=pback, zb=2 * g["a"], every=every, dt=DT, nsettle=nsettle, nrun=nrun,
              dz=H / 6, H=H, pevery=every * 5, mid=mid, tail=tail, damp=damp,
              image=IMAGE_GRAINS.format(zlo=-2 * h - 0.1 * dx, D=D, rhos=RHO_S, L=L) if image else "")
    inp = inp + CONS.format(**kw)
    wd = keep or tempfile.mkdtemp()
    Path(wd).mkdir(parents=True, exist_ok=True)
    log, t = _run(inp, wd, nprocs)
    rows = _rows(log)
    cons = [r for r in rows if "v_ztr" in r]
    prof = Path(wd, "prof.txt").read_text() if Path(wd, "prof.txt").exists() else ""
    z0 = float(next(l.split()[1] for l in log.splitlines() if l.startswith("Z0")))
    kw["F"] = F1
    kw["z0"] = repr(z0)
    return dict(rows=rows, cons=cons, wall_s=t, dx=dx, h=h, nramp=nramp, kw=kw, z0=z0, wd=wd, zb=2 * g["a"], prof=prof, log=log,
                g=g, inp=inp)


def restart_continuation(res, nrun, nprocs=1):
    """Continue a consolidation run that ended with write_restart mid.restart (tail=...)."""
    kw = dict(res["kw"], nrun=nrun)
    log, t = _run(RESTART2.format(**kw), res["wd"], nprocs)
    return [r for r in _rows(log) if "v_ztr" in r]


def series_u(z, t, H, cv, u0, nterm=200):
    Tv = cv * t / H**2
    s = 0.0
    for m in range(nterm):
        M = (2 * m + 1) * math.pi / 2
        s += 2 / M * math.sin(M * (H - z) / H) * math.exp(-M * M * Tv)
    return u0 * s


def series_uint(zm, t, H, cv, u0, nterm=200):
    """int_0^zm u(z, t) dz of the series."""
    Tv = cv * t / H**2
    s = 0.0
    for m in range(nterm):
        M = (2 * m + 1) * math.pi / 2
        s += 2 / M * (H / M) * math.cos(M * (H - zm) / H) * math.exp(-M * M * Tv)
    return u0 * s


def series_U(t, H, cv, nterm=200):
    Tv = cv * t / H**2
    return 1 - sum(8 / ((2 * m + 1)**2 * math.pi**2) * math.exp(-(2 * m + 1)**2 * math.pi**2 * Tv / 4)
                   for m in range(nterm))


def compare(res, K, m_v):
    """Errors of u(base) and settlement against the series, from T_v = 0.05 on."""
    g = res["g"]
    H, n = g["H"], g["n"]
    Kf = RHO0 * C0**2
    S_st = m_v + n / Kf
    cv = K / S_st
    u0 = DSIG * m_v / S_st
    zb = res["zb"]
    zm = g["zmon"]
    tr = res.get("nramp", NRAMP) * DT
    out = []
    for r in res["cons"]:
        t = r["Step"] * DT
        Tv = cv * t / H**2
        if Tv < TV_MIN:
            continue
        # response to the ramp: (1/tr) int_0^min(t,tr) step_response(t - s) ds (midpoints)
        ns = 40
        w = min(t, tr)
        ss = (np.arange(ns) + 0.5) * w / ns
        uth = np.mean([series_uint(zb, t - x, H, cv, u0) / zb for x in ss]) * w / tr
        uin = np.mean([series_uint(zm, t - x, H, cv, u0) for x in ss]) * w / tr
        Sth = m_v * (zm * DSIG * w / tr - uin)
        out.append((Tv, r["v_ubase"], uth, r["v_ztr"], Sth))
    a = np.array(out)
    eu = np.max(np.abs(a[:, 1] - a[:, 2])) / u0
    eS = np.max(np.abs(a[:, 3] - a[:, 4])) / (m_v * g["zmon"] * DSIG)
    return dict(cv=cv, u0=u0, err_u=eu, err_S=eS, table=a, Tv_end=a[-1, 0])


def profile_errors(res, K, m_v):
    """The excess pore pressure in the sixths of the column below the drained plane (fix
    ave/chunk of the run, prof.txt) against the series' mean over each sixth (the ramp's
    response, as in compare()): the largest |measured - series| / u0 of each sixth from
    T_v = TV_MIN on (base first), and the measured and series values of the last output."""
    g = res["g"]
    H, n = g["H"], g["n"]
    S_st = m_v + n / (RHO0 * C0**2)
    cv = K / S_st
    u0 = DSIG * m_v / S_st
    tr = res.get("nramp", NRAMP) * DT
    dz = H / 6
    lines = res["prof"].splitlines()
    blocks, i = [], 0
    while i < len(lines):
        if lines[i].startswith("#"):
            i += 1
            continue
        step, nch = int(lines[i].split()[0]), int(lines[i].split()[1])
        blocks.append((step, [float(lines[i + 1 + k].split()[-1]) for k in range(nch)]))
        i += 1 + nch

    def sixth(k, t):
        ns = 40
        w = min(t, tr)
        ss = (np.arange(ns) + 0.5) * w / ns
        z1, z2 = k * dz, (k + 1) * dz
        return np.mean([(series_uint(z2, t - x, H, cv, u0) - series_uint(z1, t - x, H, cv, u0)) / dz
                        for x in ss]) * w / tr

    err = np.zeros(6)
    last = None
    for step, vals in blocks:
        t = step * DT
        if cv * t / H**2 < TV_MIN or len(vals) != 6:
            continue
        th = [sixth(k, t) for k in range(6)]
        err = np.maximum(err, np.abs(np.array(vals) - th) / u0)
        last = (cv * t / H**2, vals, th)
    return dict(err=err, last=last, u0=u0)


def main():
    global WALLSOLID, NL, NRUN, PBACK, NRAMP, WALL
    ap = argparse.ArgumentParser()
    ap.add_argument("--nc", type=int, nargs="+", default=[4, 6, 8])
    ap.add_argument("--nprocs", type=int, default=1)
    ap.add_argument("--wallsolid", default="0",
                    help="pair sph/porous wallsolid of the column (a number, or auto: 1 - n)")
    ap.add_argument("--wall", default="extrapolate", choices=["extrapolate", "image"],
                    help="pair sph/porous wall of the column (image: the boundary particles an "
                         "image of the fluid's number density and porosity)")
    ap.add_argument("--below", type=int, default=NL - NP,
                    help="grain layers below the drained plane (default 9); the run's steps and "
                         "the load ramp scale with H^2 (the same T_v schedule), h stays 6 mm")
    ap.add_argument("--pback", type=float, default=None,
                    help="pair sph/porous pback and the drained plane's pressure (Pa; default B = "
                         "rho0 c0^2/7, pair sph/porous's pback auto)")
    args = ap.parse_args()
    PBACK = args.pback
    WALL = args.wall
    H9 = geometry()["H"]
    NL = args.below + NP
    NRUN = int(round(2400 * (geometry()["H"] / H9)**2))
    NRAMP = int(round(200 * (geometry()["H"] / H9)**2))
    WALLSOLID = 1.0 - geometry()["n"] if args.wallsolid == "auto" else float(args.wallsolid)
    oed = oedometer()
    print("oedometer", oed, flush=True)
    lines = []
    for nc in args.nc:
        dk = darcy(nc, nprocs=args.nprocs)
        print("darcy", nc, dk, flush=True)
        try:
            res = consolidation(nc, nprocs=args.nprocs, nramp=NRAMP)
        except RuntimeError as e:
            # a run that fails (e.g. the fluid blows up) is reported, not hidden
            tail = [l for l in str(e).splitlines() if l.strip()][-6:]
            print("cons", nc, "FAILED:", *tail, sep="\n", flush=True)
            lines.append((nc, None, dk, tail, None, None))
            write_results(oed, lines)
            continue
        c = compare(res, dk["K"], oed["m_v"])
        c["prof"] = profile_errors(res, dk["K"], oed["m_v"])
        mf = [r["c_mf"] + r["f_open[1]"] for r in res["rows"] if "f_open[1]" in r]
        dm = max(abs(m - mf[0]) for m in mf) / mf[0]
        print("cons", nc, res["wall_s"], {k: v for k, v in c.items() if k != "table"}, dm, flush=True)
        lines.append((nc, res["dx"], dk, res, c, dm))
        write_results(oed, lines)


def write_results(oed, lines):
    g = geometry()
    Kf = RHO0 * C0**2
    out = ["# Terzaghi consolidation with fix sph/open (bench/terzaghi.py)", "",
           f"Column: {NCOL}x{NCOL}x{NL} spheres D = {D*1e3} mm on a simple-cubic lattice "
           f"(a = {g['a']*1e3:.5f} mm, n = {g['n']:.4f}); drained plane at H = {g['H']*1e3:.3f} mm "
           f"({NL - NP} layers below it, {NP} above: the porous platen), kn = {KN:g} N/m, "
           f"sigma0 = {SIG0:g} Pa, dsigma = {DSIG:g} Pa (ramped over {NRAMP} steps), Cundall damping {DAMP}; "
           f"SPH h = {H_SPH*1e3 if not HDX else HDX} {'mm' if not HDX else 'dx'}, c0 = {C0:g} m/s "
           f"(K_f = {Kf:.3g} Pa, n/K_f = {g['n']/Kf:.4g} 1/Pa), mu = {MU} Pa s (x{MU/1e-3:.0f} water), "
           f"dt = {DT:g} s.", "",
           f"Drained oedometric step (dry, damped) of the layer below the plane: settlement {oed['S']:.6e} m "
           f"(springs in series {oed['S_lattice']:.6e}), m_v = {oed['m_v']:.5e} 1/Pa.", "",
           f"Errors: largest |measured - series| from T_v = {TV_MIN} on (u: mean excess pore pressure over "
           f"the base window z < 2a, / u0; S: settlement of the last layer below the plane, / its final value); "
           f"the late errors from T_v = 0.5 on.", "",
           "| nc | dx (mm) | h (mm) | K = k/gamma_w (m2/(Pa s)) | k (m/s, gamma_w 9810) | c_v (m2/s) | u0 (Pa) "
           "| steps | err u | err S | err u (T_v>0.5) | err S (T_v>0.5) | mass balance (rel) | Darcy wall (s) | consolidation wall (s) |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for nc, dx, dk, res, c, dm in lines:
        if c is None:
            continue
        a = c["table"]
        late = a[a[:, 0] >= 0.5]
        eul = np.max(np.abs(late[:, 1] - late[:, 2])) / c["u0"]
        eSl = np.max(np.abs(late[:, 3] - late[:, 4])) / (oed["m_v"] * g["zmon"] * DSIG)
        nsteps = res["cons"][-1]["Step"]
        out.append(f"| {nc} | {dx*1e3:.3f} | {res['h']*1e3:.3f} | {dk['K']:.4e} | {dk['K']*9810:.4e} | "
                   f"{c['cv']:.4e} | {c['u0']:.1f} | {nsteps} | {c['err_u']:.4f} | "
                   f"{c['err_S']:.4f} | {eul:.4f} | {eSl:.4f} | {dm:.1e} | {dk['wall_s']:.0f} | {res['wall_s']:.0f} |")
    out.append("")
    for nc, dx, dk, res, c, dm in lines:
        if c is None:
            out.append(f"nc = {nc}: the consolidation run FAILED; the end of its log:")
            out.append("")
            out += ["    " + l for l in res]
            out.append("")
    out += ["The excess pore pressure over the sixths of the column below the drained plane (fix "
            "ave/chunk, base first) against the series' mean over each sixth: the largest "
            "|measured - series| / u0 from T_v = 0.05 on, and the last output (Pa, measured / series).",
            "", "| nc | err per sixth (base first) | last T_v | last output, measured / series |", "|---|---|---|---|"]
    for nc, dx, dk, res, c, dm in lines:
        if c is None or "prof" not in c or c["prof"]["last"] is None:
            continue
        pr = c["prof"]
        Tv, vals, th = pr["last"]
        out.append(f"| {nc} | {' / '.join(f'{e:.3f}' for e in pr['err'])} | {Tv:.3f} | "
                   f"{' / '.join(f'{m:.0f} ({t:.0f})' for m, t in zip(vals, th))} |")
    out.append("")
    for nc, dx, dk, res, c, dm in lines:
        if c is None:
            continue
        out.append(f"nc = {nc}: T_v, u_base measured, series (Pa), settlement measured, series (m)")
        out.append("")
        out.append("| T_v | u meas | u series | S meas | S series |")
        out.append("|---|---|---|---|---|")
        for row in c["table"][::4]:
            out.append("| {:.3f} | {:.1f} | {:.1f} | {:.4e} | {:.4e} |".format(*row))
        out.append("")
    # the hand-written notes (from the first "## Notes" heading on) are kept; a run with
    # --wallsolid writes its own file, so that the default's tables stay
    name = "RESULTS_terzaghi.md" if WALLSOLID == 0 else "RESULTS_terzaghi_wallsolid.md"
    if WALL != "extrapolate":
        name = name.replace(".md", f"_{WALL}.md")
        out.insert(2, f"pair sph/porous wall {WALL} in the consolidation column.")
        out.insert(3, "")
    if NL - NP != 9:
        name = name.replace(".md", f"_below{NL - NP}.md")
    if PBACK is not None:
        name = name.replace(".md", f"_pback{PBACK:g}.md")
        out.insert(2, f"pair sph/porous pback {PBACK:g} Pa (the drained plane's pressure too).")
        out.insert(3, "")
    if WALLSOLID != 0:
        out.insert(2, f"pair sph/porous wallsolid {WALLSOLID:.6f} in the consolidation column.")
        out.insert(3, "")
    path = HERE / name
    old = path.read_text() if path.exists() else ""
    notes = old[old.find("\n## Notes") + 1:] if "\n## Notes" in old else ""
    path.write_text("\n".join(out) + "\n" + notes)


if __name__ == "__main__":
    main()
