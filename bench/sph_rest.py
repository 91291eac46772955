#!/usr/bin/env python3
"""Fluid at rest with pair sph/porous (issue 12): a pure-fluid column and fluid over random beds.

  python bench/sph_rest.py column [--pair-extra "..."] [--steps N] [--wall extrapolate|summation]
  python bench/sph_rest.py bed    [--seed S] [--eps E] [--clumps] [--pair-extra "..."]

column: pure water between walls 2h thick (wall extrapolate) or 4h (summation), dx = 1 mm,
        h = 2 dx, c0 = 10 m/s, masses from the hydrostatic Tait density (p = pback at the
        top); damped for 1000 steps, then free.  Prints the fluid kinetic energy over time.
bed:    fixed grains at random positions (overlaps allowed; D = 1.5 mm spheres, or
        80 % clumps of equal union volume) filling z in [0, 30 mm] of a 12 x 12 x 48 mm
        column at nominal porosity E, fluid dx = 2 mm, h = 4 mm (2.6 D), c0 = 3 m/s, walls
        2h thick with wall extrapolate; fluid masses iterated to rho0 eps dx^3 times the
        hydrostatic Tait density; damped settling, then free.  Measures the fluid kinetic
        energy, the time-averaged layer pressure gradient in the bed interior and in the pure
        fluid, and the time-averaged vertical force per 3 mm slab of grains against
        Archimedes sum_k V_k rho_f(z_k) g (rho_f the compressed Tait density).
Everything runs in a temporary directory; needs build/env.sh sourced.
"""
import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

G = 9.81
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))


def _lmp(inp, wd, nprocs=1):
    from conftest import run_lmp  # noqa: E402  (tests/conftest.py: environment + runner)
    t0 = time.time()
    log = run_lmp(inp, wd, nprocs)
    return log, time.time() - t0


def _thermo(log):
    from conftest import parse_thermo
    return parse_thermo(log)


def last_run(log):
    """Thermo rows of the last run of a log."""
    lines = log.splitlines()
    k = max(i for i, l in enumerate(lines) if l.split()[:1] == ["Step"])
    from conftest import parse_thermo
    return parse_thermo("\n".join(lines[k:]))


def _dump(path):
    """The last snapshot of a text dump (dict column -> array)."""
    lines = Path(path).read_text().splitlines()
    k = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[k].split()[2:]
    data = np.array([[float(v) for v in l.split()] for l in lines[k + 1:]])
    return {c: data[:, i] for i, c in enumerate(cols)}


def tait_rho(z, H, rho0, c0):
    """Hydrostatic Tait density with rho(H) = rho0: rho^6 = rho0^6 + 6 rho0^7 g (H - z)/(7B)."""
    B = c0 * c0 * rho0 / 7.0
    return (rho0**6 + 6.0 * rho0**7 * G * (H - z) / (7.0 * B)) ** (1.0 / 6.0)


# ------------------------------------------------------------------------------ column
COLUMN = r"""
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
variable dx equal {dx}
variable L equal $(4*v_dx)
variable H equal {H}
variable wall equal {wall}
region box block 0 ${{L}} 0 ${{L}} $(-v_wall-0.5e-3) $(v_H+v_wall+0.5e-3) units box
create_box 2 box
lattice sc ${{dx}} origin 0.5 0.5 0.5
region fl block 0 ${{L}} 0 ${{L}} 0 ${{H}} units box
region wb block 0 ${{L}} 0 ${{L}} $(-v_wall) 0 units box
region wt block 0 ${{L}} 0 ${{L}} ${{H}} $(v_H+v_wall) units box
create_atoms 1 region fl
create_atoms 2 region wb
create_atoms 2 region wt
set group all diameter 1e-4
group fluid type 1
variable B equal {c0}*{c0}*1000/7
variable mh atom $(1000*v_dx^3)*(1+{hydro}*1000*9.81*(v_H-z)/v_B)^(1/7)
set group all mass v_mh
pair_style sph/porous h $(2*v_dx) rho0 1000 c0 {c0} mu {mu} {wallkw} {extra}
pair_coeff * * fluid boundary
neighbor $(0.3*v_dx) bin
fix g fluid gravity 9.81 vector 0 0 -1
fix nve fluid nve
compute ke fluid ke
variable v2 atom vx*vx+vy*vy+vz*vz
compute v2m fluid reduce max v_v2
variable vm equal sqrt(c_v2m)
thermo_style custom step time c_ke v_vm
thermo_modify format float %.6g
thermo {every}
timestep {dt}
fix damp fluid viscous $(0.1*1000*v_dx^3/{dt}/100)
run 1000
unfix damp
reset_timestep 0
run {steps}
"""


def column(steps=20000, wall="extrapolate", extra="", every=1000, H=20e-3, dx=1e-3, c0=10.0,
           mu=1e-3, dt=1e-5, hydro=True):
    wl = f"{4 * dx + 0.1e-3:g}" if wall == "extrapolate" else f"{8 * dx + 0.1e-3:g}"
    wallkw = "wall extrapolate gravity 0 0 -9.81" if wall == "extrapolate" else ""
    inp = COLUMN.format(H=H, wall=wl, wallkw=wallkw, extra=extra, steps=steps, every=every, dx=dx,
                        c0=c0, mu=mu, dt=dt, hydro=int(hydro))
    with tempfile.TemporaryDirectory() as wd:
        log, t = _lmp(inp, wd)
    free = last_run(log)
    return dict(time=[r["Step"] * dt for r in free], ke=[r["c_ke"] for r in free],
                vmax=[r["v_vm"] for r in free], wall_s=t)


# --------------------------------------------------------------------------------- bed
BED = r"""
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
variable dx equal {dx}
variable hh equal {h}
variable L equal {L}
variable H equal {H}
variable Hb equal {Hb}
variable wall equal 2*${{hh}}+0.1e-3
region box block 0 ${{L}} 0 ${{L}} $(-v_wall-0.5e-3) $(v_H+v_wall+0.5e-3) units box
create_box 3 box
{clfix}
lattice sc ${{dx}} origin 0.5 0.5 0.5
{regions}
create_atoms 1 region fl
create_atoms 2 region wb
create_atoms 2 region wt
{sidewall}
set group all diameter 1e-4
create_atoms 3 random {ngrain} {seed} gr
group fluid type 1
group grains type 3
{grainset}
variable B equal {c0}*{c0}*1000/7
set type 1 mass $(1000*v_dx^3)
set type 2 mass $(1000*v_dx^3)
pair_style sph/porous h ${{hh}} rho0 1000 c0 {c0} mu {mu} wall extrapolate gravity 0 0 -9.81 {prop} {extra}
pair_coeff * * fluid boundary solid
neighbor $(0.2*v_dx) bin
compute p all pair sph/porous
run 0
variable rh atom 1000*(1+1000*9.81*(v_H-z)/v_B)^(1/7)
{massinit}
fix g fluid gravity 9.81 vector 0 0 -1
fix nve fluid nve
compute ke fluid ke
variable v2 atom vx*vx+vy*vy+vz*vz
compute v2m fluid reduce max v_v2
variable vm equal sqrt(c_v2m)
compute gf grains reduce sum fz
{drag}
thermo_style custom step time c_ke v_vm c_gf
thermo_modify format float %.8g
thermo {every}
timestep {dt}
fix damp fluid viscous {gam}
run {n1}
{unfix}
reset_timestep 0
variable pa atom d_demsph_pf
variable fza atom fz
variable fxa atom fx
variable fya atom fy
fix av all ave/atom 10 $({n2}/10) {n2} v_pa v_fza v_fxa v_fya
dump d all custom {n2} final.dump id type x y z f_av[1] f_av[2] d_demsph_rhobar d_demsph_eps radius vx vy vz d_demsph_pf f_av[3] f_av[4]
dump_modify d sort id format float %.14g first no
run {n2}
"""


BOX_REGIONS = r"""region fl block 0 ${{L}} 0 ${{L}} 0 ${{H}} units box
region wb block 0 ${{L}} 0 ${{L}} $(-v_wall) 0 units box
region wt block 0 ${{L}} 0 ${{L}} ${{H}} $(v_H+v_wall) units box
region gr block 0 ${{L}} 0 ${{L}} {zlo} $(v_Hb-{zlo}) units box"""
# a vertical cylinder of radius R (a membrane-like curved wall, staircase of the lattice), its
# side wall 2h thick, plates of the same outer radius below and above
CYL_REGIONS = r"""variable c equal {L}/2
variable Rw equal {R}+v_wall
region fl cylinder z ${{c}} ${{c}} {R} 0 ${{H}} units box
region wb cylinder z ${{c}} ${{c}} ${{Rw}} $(-v_wall) 0 units box
region wt cylinder z ${{c}} ${{c}} ${{Rw}} ${{H}} $(v_H+v_wall) units box
region cin cylinder z ${{c}} ${{c}} {R} 0 ${{H}} side out units box
region cout cylinder z ${{c}} ${{c}} ${{Rw}} 0 ${{H}} units box
region ws intersect 2 cin cout
region gr cylinder z ${{c}} ${{c}} $({R}-{zlo}) {zlo} $(v_Hb-{zlo}) units box"""


def grain_volume(D, clumps):
    if not clumps:
        return np.pi / 6 * D**3
    from conftest import union_volume
    return union_volume(0.5 * D, 0.5 * 0.2 * D)


# the saturated start (doc/set_sph.rst): fluid masses eps rho_f(z) / sigma, boundary masses
# rho_f(z) dx^3 with the hydrostatic density continued into the wall (their volume m_w / rho_w,
# rho_w from the extrapolated pressure, is then dx^3)
ITERATE = r"""set_sph all saturate hydrostatic 0 0 ${{H}} boundary $(v_dx^3) iterate {niter}
"""
# equal masses: keep a fluid particle with probability eps (its number density then follows
# the porosity), all of mass rho_f(z) dx^3
EQUAL = r"""variable keep atom (type==1)*(random(0,1,{seed2})>d_demsph_eps)
group gone variable keep
delete_atoms group gone
group fluid type 1
variable mq atom v_rh*v_dx^3
set type 1 mass v_mq
run 0
"""


def bed(seed=1, eps=0.45, clumps=False, extra="", n1=1500, n2=2000, dx=2e-3, h=4e-3,
        D=1.5e-3, L=12e-3, H=48e-3, Hb=30e-3, c0=3.0, mu=0.05, dt=1e-4, gam=1.6e-3,
        every=250, nprocs=1, slab=3e-3, keep=None, niter=30, drag=False, free=True,
        masses="iterate", R=None):
    V = grain_volume(D, clumps)
    zlo = 0.5 * D     # spheres touching the bottom wall at most
    if R:
        L = 2 * (R + 2 * h) + 4 * dx    # room for the side wall; the box stays periodic in x, y
        L = dx * np.ceil(L / dx)
    area = np.pi * R * R if R else L * L
    ngrain = int(round((1 - eps) * area * Hb / V))
    if clumps:
        clfix = "fix cl all property/atom d2_clump 4 ghost yes"
        grainset = f"set_clump grains diameter {D} overlap 0.8 axis random {seed} density 2650"
        prop = ""
    else:
        clfix = ""
        grainset = f"set type 3 diameter {D}\nset type 3 density 2650"
        prop = "property none"
    regions = (CYL_REGIONS if R else BOX_REGIONS).format(L=L, R=R, zlo=zlo)
    inp = BED.format(regions=regions, sidewall="create_atoms 2 region ws" if R else "",
                     clfix=clfix, dx=dx, h=h, L=L, H=H, Hb=Hb, zlo=zlo, ngrain=ngrain,
                     seed=seed, grainset=grainset, c0=c0, mu=mu, prop=prop, extra=extra,
                     every=every, dt=dt, gam=gam, n1=n1, n2=n2,
                     massinit=(ITERATE.format(niter=niter) if masses == "iterate"
                               else EQUAL.format(seed2=seed + 1000)),
                     unfix="unfix damp" if free else "",
                     drag=f"fix drag grains sph/drag mu 1e-3 {'property none' if not clumps else ''}" if drag else "")
    if keep:
        Path(str(keep) + ".in").write_text(inp)
    with tempfile.TemporaryDirectory() as wd:
        log, t = _lmp(inp, wd, nprocs)
        d = _dump(Path(wd) / "final.dump")
    if keep:
        Path(keep).write_text(log)
    free = last_run(log)
    out = dict(seed=seed, eps_nominal=1 - ngrain * V / (area * Hb), ngrain=ngrain,
               wall_s=round(t, 1), ke=[r["c_ke"] for r in free], vmax=[r["v_vm"] for r in free])
    fl, gr = d["type"] == 1, d["type"] == 3
    z, p = d["z"][fl], d["f_av[1]"][fl]

    def slope(lo, hi):
        edges = np.arange(lo, hi + 1e-9, dx)
        bins = [(z >= a) & (z < b) for a, b in zip(edges[:-1], edges[1:])]
        bins = [b for b in bins if b.sum() > 0]
        zc = np.array([z[b].mean() for b in bins])
        pc = np.array([p[b].mean() for b in bins])
        if len(zc) < 3 or not np.all(np.isfinite(pc)):
            return float("nan")
        return -np.polyfit(zc, pc, 1)[0] / (tait_rho(0.5 * (lo + hi), H, 1000.0, c0) * G)

    # bed interior: 2h from the wall and from the bed surface; pure fluid: 2h from both
    out["slope_bed"] = slope(2 * h, Hb - 2 * h)
    out["slope_fluid"] = slope(Hb + h, H - h)
    out["eps_bed"] = float(d["d_demsph_eps"][fl][(z > 2 * h) & (z < Hb - 2 * h)].mean())
    zg, fz = d["z"][gr], d["f_av[2]"][gr]
    arch = V * G * tait_rho(zg, H, 1000.0, c0)
    slabs = []
    for a in np.arange(0.0, Hb - 1e-9, slab):
        s = (zg >= a) & (zg < a + slab)
        if s.sum():
            slabs.append(float(fz[s].sum() / arch[s].sum()))
    out["slabs"] = slabs
    out["total"] = float(fz.sum() / arch.sum())
    if R:
        # grains by distance from the curved wall: the shell within 1.5 D of it (touching it or
        # next to it) and the rest; vertical force / Archimedes, and the radial force / Archimedes
        rg = np.hypot(d["x"][gr] - L / 2, d["y"][gr] - L / 2)
        fr = ((d["x"][gr] - L / 2) * d["f_av[3]"][gr] + (d["y"][gr] - L / 2) * d["f_av[4]"][gr]) / rg
        shell = rg > R - 1.5 * D
        out["wall_shell"] = float(fz[shell].sum() / arch[shell].sum())
        out["inner"] = float(fz[~shell].sum() / arch[~shell].sum())
        out["wall_shell_radial"] = float(fr[shell].sum() / arch[shell].sum())
        out["n_shell"] = int(shell.sum())
    # where the fluid moves: rms speed per 4 mm layer at the end
    sp = np.sqrt(d["vx"] ** 2 + d["vy"] ** 2 + d["vz"] ** 2)[fl]
    out["vrms_layers"] = [float(np.sqrt(np.mean(sp[(z >= a) & (z < a + 4e-3)] ** 2)))
                          for a in np.arange(0.0, H - 1e-9, 4e-3)]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", choices=["column", "bed"])
    ap.add_argument("--pair-extra", default="")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--every", type=int, default=1000)
    ap.add_argument("--wall", default="extrapolate")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--eps", type=float, default=0.45)
    ap.add_argument("--clumps", action="store_true")
    ap.add_argument("--n1", type=int, default=1500)
    ap.add_argument("--n2", type=int, default=2000)
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--bed-dt", type=float, default=1e-4)
    ap.add_argument("--damped", action="store_true", help="bed: keep the damping while averaging")
    ap.add_argument("--drag", action="store_true", help="bed: fix sph/drag on the (fixed) grains")
    ap.add_argument("--c0", type=float, default=None, help="bed: sound speed (default 3 m/s)")
    ap.add_argument("--g", type=float, default=None, help="bed: gravity (default 9.81)")
    ap.add_argument("--masses", default="iterate", choices=["iterate", "equal"])
    ap.add_argument("--keep", default=None, help="write the LAMMPS log to this file")
    ap.add_argument("--dx", type=float, default=1e-3)
    ap.add_argument("--dt", type=float, default=1e-5)
    ap.add_argument("--mu", type=float, default=1e-3)
    ap.add_argument("--uniform", action="store_true", help="column: uniform masses rho0 dx^3")
    a = ap.parse_args(argv)
    if a.case == "column":
        r = column(a.steps, a.wall, a.pair_extra, a.every, dx=a.dx, dt=a.dt, mu=a.mu,
                   hydro=not a.uniform)
        for t, k, v in zip(r["time"], r["ke"], r["vmax"]):
            print(f"t = {t:.4f} s  KE = {k:.3e} J  max|v| = {v:.3e} m/s")
        print(f"wall time {r['wall_s']:.1f} s")
    else:
        r = bed(a.seed, a.eps, a.clumps, a.pair_extra, a.n1, a.n2, nprocs=a.np, dt=a.bed_dt, keep=a.keep, drag=a.drag, free=not a.damped, masses=a.masses, **({"c0": a.c0} if a.c0 else {}),
                gam=1.6e-3 * 1e-4 / a.bed_dt)
        for k, v in r.items():
            if isinstance(v, list):
                v = " ".join(f"{x:.4g}" for x in v)
            print(f"{k}: {v}")


if __name__ == "__main__":
    main()
