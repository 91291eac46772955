"""Time-step error of the coefficient of restitution of pair granular/clump.

Two equal spheres (4.5 mm, 2650 kg/m3, kn = 5e6 N/m, no tangential spring, no friction)
meet head on with a normal dashpot of damping ratio Z (pair_coeff ... dampn Z).  For a
damped linear oscillator with the reduced mass m_eff = m/2 the exact restitution and contact
duration are

    e   = exp(-pi Z / sqrt(1 - Z^2)),   t_c = pi / sqrt(1 - Z^2) * sqrt(m_eff / kn).

The collision is run at dt = t_c / N for N = 50, 100, 200, 400 (the spheres start exactly
touching, so the contact starts at a step) and e is measured as the ratio of the relative
speeds after and before.  Velocity Verlet computes the force at x(t + dt) with the half-step
velocity v(t + dt/2), so the dashpot lags by half a step: the error is first order in dt.

Run (after source build/env.sh), serial, a few seconds:

    python bench/restitution_dt.py            # prints a table (markdown and rst)
"""
import math
import sys

from lammps import lammps

D = 4.5e-3
RHO = 2650.0
KN = 5.0e6
V0 = 0.05          # speed of each sphere towards the other (m/s)
NS = (50, 100, 200, 400)
ES = (0.1, 0.5, 0.9)


def zeta_of(e):
    le = math.log(e)
    return -le / math.sqrt(math.pi**2 + le * le)


def measure(e_target, n):
    z = zeta_of(e_target)
    m = RHO * math.pi * D**3 / 6.0
    meff = 0.5 * m
    tc = math.pi / math.sqrt(1.0 - z * z) * math.sqrt(meff / KN)
    dt = tc / n
    L = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    L.commands_string(f"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
fix cl all property/atom d2_clump 4 ghost yes
region box block -0.02 0.02 -0.02 0.02 -0.02 0.02
create_box 1 box
create_atoms 1 single {-0.5 * D:.17g} 0 0
create_atoms 1 single {0.5 * D:.17g} 0 0
set_clump all diameter {D} single density {RHO}
pair_style granular/clump
pair_coeff 1 1 kn {KN} kt 0 mu 0 dampn {z:.17g}
velocity all set 0 0 0
set atom 1 vx {V0}
set atom 2 vx {-V0}
fix nve all nve/clump
timestep {dt:.17g}
neighbor 1e-3 bin
run {3 * n} post no
""")
    v = L.numpy.extract_atom("v")
    ids = L.numpy.extract_atom("id")
    vx = {int(i): v[k, 0] for k, i in enumerate(ids[:2])}
    L.close()
    return (vx[2] - vx[1]) / (2.0 * V0)


def main():
    rows = []
    for e in ES:
        rows.append([measure(e, n) for n in NS])
    print("| e (exact) | " + " | ".join(f"dt = t_c/{n}" for n in NS) + " |")
    print("| --- |" + " --- |" * len(NS))
    for e, r in zip(ES, rows):
        cells = " | ".join(f"{x:.4f} ({100 * (x - e) / e:+.2f} %)" for x in r)
        print(f"| {e} | {cells} |")
    print()
    print("rst list-table rows:")
    for e, r in zip(ES, rows):
        print(f"   * - {e}")
        for x in r:
            print(f"     - {x:.4f} ({100 * (x - e) / e:+.2f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
