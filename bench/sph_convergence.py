#!/usr/bin/env python3
"""Error against run time for pair sph/porous: Poiseuille flow and a hydrostatic column over
a resolution sweep (h = 2 dx, walls 4h + 0.1 dx, periodic 4 x 4 cells laterally).

  source build/env.sh; python bench/sph_convergence.py      # ~5 min on 1 core

Poiseuille (analytic u(z) = F z (H - z) / (2 nu), nu = mu / rho0): body force F = 2 m/s^2,
gap H = 10 mm, mu = 0.5 Pa s, started from the analytic profile and run for 0.1 s (half a
viscous time H^2/nu = 0.2 s), error = rms(u - u_analytic) / u_max over the fluid particles.
Hydrostatic (dp/dz = -rho g): column of 20 mm, masses from the hydrostatic Tait density,
fix viscous, 0.03 s; error = |slope / (rho g) - 1| of p over the interior 4-16 mm.
Writes bench/RESULTS_sph_convergence.md and bench/sph_convergence.png.
"""
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
from conftest import read_dump, run_lmp  # noqa: E402

BOX = """
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
variable dx equal {dx}
variable L equal 4*{dx}
variable H equal {H}
variable wall equal {wall}
region box block 0 ${{L}} 0 ${{L}} $(-v_wall-0.5*v_dx) $(v_H+v_wall+0.5*v_dx) units box
create_box 2 box
lattice sc ${{dx}} origin 0.5 0.5 0.5
region fl block 0 ${{L}} 0 ${{L}} 0 ${{H}} units box
region wb block 0 ${{L}} 0 ${{L}} $(-v_wall) 0 units box
region wt block 0 ${{L}} 0 ${{L}} ${{H}} $(v_H+v_wall) units box
create_atoms 1 region fl
create_atoms 2 region wb
create_atoms 2 region wt
set group all diameter $(0.1*v_dx)
group fluid type 1
"""

POIS = BOX + """
set group all mass $(1000*v_dx^3)
variable u atom {F}*z*(v_H-z)/(2*{nu})
velocity fluid set v_u 0 0 units box
pair_style sph/porous h {h} rho0 1000 c0 10 mu {mu} pback 2000 alpha 0
pair_coeff * * fluid boundary
neighbor $(0.3*v_dx) bin
fix g fluid gravity {F} vector 1 0 0
fix nve fluid nve
timestep {dt}
run {n}
write_dump all custom final.dump id type z vx modify sort id format float %.14g
"""

HYDRO = BOX + """
variable B equal 100*1000/7
variable mh atom 1000*v_dx^3*(1+1000*9.81*(v_H-z)/v_B)^(1/7)
set group all mass v_mh
pair_style sph/porous h {h} rho0 1000 c0 10 mu 0.05 pback 2000
pair_coeff * * fluid boundary
neighbor $(0.3*v_dx) bin
fix g fluid gravity 9.81 vector 0 0 -1
fix nve fluid nve
fix damp fluid viscous $(100*1000*v_dx^3)
timestep {dt}
run {n}
write_dump all custom final.dump id type z d_demsph_pf modify sort id format float %.14g
"""


def case(template, dx, H, T, **kw):
    h = 2 * dx
    dt = 0.2 * h / 10.0
    n = int(round(T / dt))
    text = template.format(dx=dx, H=H, wall=4 * h + 0.1 * dx, h=h, dt=dt, n=n, **kw)
    wd = HERE / "out" / f"sphconv_{template is POIS}_{dx:.3e}"
    wd.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    log = run_lmp(text, wd, 1)
    wall = time.time() - t0
    loop = float(next(l.split()[3] for l in log.splitlines() if l.startswith("Loop time")))
    d = read_dump(wd / "final.dump")
    return d, loop, wall, n


def main():
    dxs = [1.0e-3, 0.667e-3, 0.5e-3]
    rows = []
    for dx in dxs:
        F, mu, H = 2.0, 0.5, 10e-3
        nu = mu / 1000.0
        d, loop, wall, n = case(POIS, dx, H, 0.1, F=F, mu=mu, nu=nu)
        f = d["type"] == 1
        z, u = d["z"][f], d["vx"][f]
        ua = F * z * (H - z) / (2 * nu)
        umax = F * H * H / (8 * nu)
        e_p = float(np.sqrt(np.mean((u - ua) ** 2)) / umax)
        dh, loop_h, _, n_h = case(HYDRO, dx, 20e-3, 0.03)
        fh = dh["type"] == 1
        zh, ph = dh["z"][fh], dh["d_demsph_pf"][fh]
        m = (zh > 4e-3) & (zh < 16e-3)
        e_h = float(abs(np.polyfit(zh[m], ph[m], 1)[0] / (-1000 * 9.81) - 1))
        rows.append(dict(dx=dx, pois_err=e_p, pois_loop=loop, pois_steps=n, hyd_err=e_h,
                         hyd_loop=loop_h, hyd_steps=n_h))
        print(rows[-1], flush=True)

    def order(key):
        x = np.log([r["dx"] for r in rows])
        y = np.log([r[key] for r in rows])
        return float(np.polyfit(x, y, 1)[0])

    lines = ["# pair sph/porous: error against run time (resolution sweep)", "",
             "`source build/env.sh; python bench/sph_convergence.py` (1 core; see the script's "
             "docstring for the cases).", "",
             "| dx (mm) | Poiseuille rms error / u_max | loop time (s), steps | "
             "hydrostatic slope error | loop time (s), steps |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['dx'] * 1e3:.3f} | {r['pois_err']:.4f} | {r['pois_loop']:.1f}, "
                     f"{r['pois_steps']} | {r['hyd_err']:.2e} | {r['hyd_loop']:.1f}, "
                     f"{r['hyd_steps']} |")
    lines += ["", f"Observed order (log-log fit of error against dx): Poiseuille "
              f"{order('pois_err'):.2f}, hydrostatic {order('hyd_err'):.2f}.", "",
              "The Poiseuille error is dominated by the no-slip plane of fixed zero-velocity "
              "wall particles, about 0.7 dx behind the last wall layer: first order in dx.  "
              "The hydrostatic error is at the level of the particle noise after settling.", ""]
    (HERE / "RESULTS_sph_convergence.md").write_text("\n".join(lines) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
        ax[0].loglog([r["pois_loop"] for r in rows], [r["pois_err"] for r in rows], "o-")
        ax[0].set(xlabel="loop time (s)", ylabel="rms error / u_max", title="Poiseuille")
        ax[1].loglog([r["hyd_loop"] for r in rows], [r["hyd_err"] for r in rows], "s-")
        ax[1].set(xlabel="loop time (s)", ylabel="|slope/(rho g) - 1|", title="hydrostatic")
        fig.tight_layout()
        fig.savefig(HERE / "sph_convergence.png", dpi=110)
    except ImportError:
        pass
    print("\n".join(lines))


if __name__ == "__main__":
    main()
