"""DEMSPH clumps against LAMMPS's own rigid-body machinery (the "oracle").

The same colliding cluster of 27 two-sphere clumps (D = 4.5 mm, overlap 0.8, rho = 2650,
kn = kt = 5e6 N/m, mu = 0.3, no damping, no gravity) is run two ways from identical states:

* DEMSPH: one atom per clump, ``pair_style granular/clump`` + ``fix nve/clump``;
* built-in: each clump is a molecule of two overlapping spheres integrated by
  ``fix rigid/small molecule`` with ``neigh_modify exclude molecule/intra all`` and
  ``pair_style granular`` (``hooke kn 0 tangential linear_history kt 0 mu``, no damping).

fix rigid/small would compute the body mass and inertia from the two spheres, counting the
lens-shaped overlap twice.  The oracle therefore gets the exact union mass, centre and inertia
tensor (and the initial centre velocity and angular momentum) through its ``infile`` keyword;
each sphere atom carries half the union mass so that per-atom sums agree too.  The union
inertia is computed here by Gauss quadrature over discs, independently of demsph_clump.h.

Both paths use the same linear spring, incremental tangential spring (rotated into the contact
plane, magnitude kept) and Coulomb cap, so they can differ only through

1. the integrator: rigid/small advances the quaternion with a Richardson iteration, fix
   nve/clump rotates the axis exactly for the torque-free axisymmetric body.  Both are second
   order; in free flight the axes drift apart by O(dt^2) (measured 1e-10 after 50 steps,
   4x less at dt/2);
2. the lever arm of the relative contact velocity: pair granular uses the sphere radius,
   granular/clump the exact contact point (radius - overlap/2), an O(overlap/D) ~ 1e-3
   relative difference in the tangential spring increments (torques are identical: both
   use the contact point).  This dominates: the differences below do not change when dt is
   halved or quartered.  A slightly different spin after one contact shifts the onset of
   the next contact by a fraction of a step, so during a collision the velocities differ
   transiently by (force x time shift) / mass, which is what the maxima below pick up;
3. round-off, which does not grow much over 600 steps (0.3 ms, about 24 contact durations).

Measured maxima over the 600 steps, sampled every 20 steps, seeds 2025, 1, 2, 3, 7, 11, 13
(27 clumps): centre 1.7e-4 D, velocity 1.9e-2 v_rms, spin 1.7e-2 w_rms, axis 4.0e-4.
The tolerances are about 3x above those; with the inertia of the sum of the two spheres
(correct mass) the differences are 6x to 20x above the tolerances (minima over the same
seeds: 5.9e-3 D, 0.32 v_rms, 0.33 w_rms, 1.9e-2), which ``test_oracle_detects_wrong_inertia``
checks, so the comparison is not vacuous.  ``test_oracle_trajectories`` also asserts that
contacts, tangential forces and Coulomb sliding occurred.
"""
import numpy as np
import pytest

from conftest import new_lammps
from demsph.clumps import union_properties

# grain of Table 3 (SI units)
D = 4.5e-3
R = 0.5 * D
OV = 0.8
A = 0.5 * (1.0 - OV) * D          # half centre distance
RHO = 2650.0
KN = 5.0e6
KT = 5.0e6
MU = 0.3
DT = 5.0e-7                       # contact half period pi sqrt(meff/kn) = 12.7 us = 25 steps
NSTEP = 600
NEVERY = 20
SKIN = 0.3e-3
SHAPE = (3, 3, 3)
SEEDS = (2025, 1, 2)

TOL_X = 5.0e-4                    # centre position, relative to D
TOL_V = 5.0e-2                    # centre velocity, relative to the rms initial speed
TOL_W = 5.0e-2                    # angular velocity, relative to the rms initial spin
TOL_E = 1.0e-3                    # clump axis (unit vector)


# ------------------------------------------------------------------ union geometry (independent)
MASS, IAX, IPERP = union_properties(R, A, RHO)


def test_union_properties():
    """The quadrature reproduces the reference values and set_clump's mass and radius."""
    assert MASS == pytest.approx(1.6387e-4, rel=1e-4)
    assert IAX == pytest.approx(3.495e-10, rel=1e-3)
    assert IPERP == pytest.approx(4.270e-10, rel=1e-3)
    L = new_lammps()
    try:
        L.commands_string(f"""
units si
atom_style sphere
fix CL all property/atom d2_clump 4 ghost yes
region b block -0.01 0.01 -0.01 0.01 -0.01 0.01
create_box 1 b
create_atoms 1 single 0 0 0
set_clump all diameter {D} overlap {OV} axis 0 0 1 density {RHO}
""")
        assert L.numpy.extract_atom("rmass")[0] == pytest.approx(MASS, rel=1e-12)
        assert L.numpy.extract_atom("radius")[0] == pytest.approx(R + A, rel=1e-12)
    finally:
        L.close()


# ------------------------------------------------------------------ initial state
def initial_state(seed=2025, shape=SHAPE):
    """Clumps on a lattice whose bounding spheres nearly touch (no contact at step 0), random
    axes, converging velocities (2 m/s at one lattice spacing) and random spins of ~600 rad/s
    (surface speeds ~1.6 m/s, so contacts both stick and slide)."""
    rng = np.random.default_rng(seed)
    s = 2 * (R + A) + 0.02e-3
    g = np.array(np.meshgrid(*[np.arange(m) for m in shape], indexing="ij"), float)
    g = g.reshape(3, -1).T
    x = (g - g.mean(axis=0)) * s
    e = rng.normal(size=x.shape)
    e /= np.linalg.norm(e, axis=1)[:, None]
    v = -2.0 * x / s + 0.5 * rng.normal(size=x.shape)
    w = 600.0 * rng.normal(size=x.shape)
    return x, e, v, w


def inertia_tensor(e, iax, iperp):
    return iperp * np.eye(3) + (iax - iperp) * np.outer(e, e)


def fmt(*vals):
    return " ".join(f"{float(c):.17g}" for c in vals)


# ------------------------------------------------------------------ the two runs
COMMON = """
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
newton on
"""
BOX = "-0.05 0.05 xlo xhi\n-0.05 0.05 ylo yhi\n-0.05 0.05 zlo zhi\n"


def _advance(L, sample, pre):
    """Run NSTEP steps in chunks of NEVERY, sampling after each chunk.  pre=False continues
    without a new setup (one continuous run); pre=True issues ordinary 'run N' commands."""
    L.command("run 0 post no")
    out = [sample()]
    for _ in range(NSTEP // NEVERY):
        L.command(f"run {NEVERY} post no" if pre else f"run {NEVERY} pre no post no")
        out.append(sample())
    L.close()
    return out


def run_demsph(tmp, state, pre=False):
    x, e, v, w = state
    n = len(x)
    lines = [f"DEMSPH clumps\n\n{n} atoms\n1 atom types\n", BOX, "\nAtoms # sphere\n"]
    lines += [f"{i + 1} 1 {fmt(2 * (R + A), RHO, *x[i])}" for i in range(n)]
    lines += ["\nVelocities\n"] + [f"{i + 1} {fmt(*v[i], *w[i])}" for i in range(n)]
    lines += ["\nClumps\n"] + [f"{i + 1} {fmt(*e[i], A)}" for i in range(n)]
    (tmp / "demsph.data").write_text("\n".join(lines) + "\n")
    L = new_lammps()
    L.commands_string(COMMON + f"""
fix CL all property/atom d2_clump 4 ghost yes
read_data {tmp / 'demsph.data'} fix CL NULL Clumps
set_clump all diameter {D} overlap {OV} density {RHO}
pair_style granular/clump
pair_coeff * * kn {KN} kt {KT} mu {MU}
neighbor {SKIN} bin
neigh_modify delay 0 every 1 check yes
fix I all nve/clump
compute P all pair granular/clump
thermo_style custom step pe
timestep {DT}
""")

    def sample():
        o = np.argsort(L.numpy.extract_atom("id"))
        get = lambda name: np.array(L.numpy.extract_atom(name))[o].copy()  # noqa: E731
        return dict(x=get("x"), v=get("v"), w=get("omega"), e=get("d2_clump")[:, :3],
                    f=get("f"), t=get("torque"), nsub=L.numpy.extract_compute("P", 0, 1)[0])

    return _advance(L, sample, pre)


def run_oracle(tmp, state, inertia="union", pre=False):
    """inertia: 'union' = exact union mass/inertia via infile; 'spheres' = rigid/small's own
    sums over the two spheres of half the union mass each (correct mass and centre, inertia of
    the sum of spheres); 'default' = spheres of density RHO (overlap counted twice in mass and
    inertia).  The last two only show that the comparison is sensitive."""
    x, e, v, w = state
    n = len(x)
    msph = MASS / 2 if inertia != "default" else RHO * 4.0 / 3.0 * np.pi * R ** 3
    rho_sph = msph / (4.0 / 3.0 * np.pi * R ** 3)
    atoms, mol, vel = [], [], []
    for i in range(n):
        for k, sgn in enumerate((1.0, -1.0)):
            d = sgn * A * e[i]
            idx = 2 * i + k + 1
            atoms.append(f"{idx} 1 {fmt(D, rho_sph, *(x[i] + d))}")
            mol.append(f"{idx} {i + 1}")
            vel.append(f"{idx} {fmt(*(v[i] + np.cross(w[i], d)), *w[i])}")
    lines = [f"oracle spheres\n\n{2 * n} atoms\n1 atom types\n", BOX, "\nAtoms # sphere\n"]
    lines += atoms + ["\nMolecules\n"] + mol + ["\nVelocities\n"] + vel
    (tmp / "oracle.data").write_text("\n".join(lines) + "\n")

    infile = ""
    if inertia == "union":
        rows = [f"{n}"]
        for i in range(n):
            I = inertia_tensor(e[i], IAX, IPERP)
            rows.append(f"{i + 1} " + fmt(MASS, *x[i], I[0, 0], I[1, 1], I[2, 2], I[0, 1],
                                          I[0, 2], I[1, 2], *v[i], *(I @ w[i])) + " 0 0 0")
        (tmp / "bodies.txt").write_text("\n".join(rows) + "\n")
        infile = f"infile {tmp / 'bodies.txt'}"
    L = new_lammps()
    L.commands_string(COMMON + f"""
fix MOL all property/atom mol ghost yes
read_data {tmp / 'oracle.data'} fix MOL NULL Molecules
pair_style granular
pair_coeff * * hooke {KN} 0.0 tangential linear_history {KT} 0.0 {MU} damping mass_velocity
neighbor {SKIN} bin
neigh_modify delay 0 every 1 check yes exclude molecule/intra all
fix R all rigid/small molecule {infile}
compute PL all pair/local dist force p4
thermo_style custom step pe
timestep {DT}
""")

    def sample():
        o = np.argsort(L.numpy.extract_atom("id"))
        get = lambda name: np.array(L.numpy.extract_atom(name))[o].copy()  # noqa: E731
        xs, vs, ws, fs, ts = get("x"), get("v"), get("omega"), get("f"), get("torque")
        xc = 0.5 * (xs[0::2] + xs[1::2])
        pl = L.numpy.extract_compute("PL", 2, 2)
        pl = np.zeros((0, 3)) if pl is None else np.atleast_2d(pl).copy()
        return dict(x=xc, v=0.5 * (vs[0::2] + vs[1::2]), w=ws[0::2],
                    e=(xs[0::2] - xs[1::2]) / (2 * A), f=fs[0::2] + fs[1::2],
                    t=(np.cross(xs[0::2] - xc, fs[0::2]) + np.cross(xs[1::2] - xc, fs[1::2])
                       + ts[0::2] + ts[1::2]), local=pl)

    return _advance(L, sample, pre)


def differences(dem, ora, state):
    """Max over samples and clumps of |DEMSPH - oracle|: centre / D, velocity / rms initial
    speed, spin / rms initial spin, axis."""
    _, _, v0, w0 = state
    vs = np.sqrt(np.mean(np.sum(v0 ** 2, axis=1)))
    ws = np.sqrt(np.mean(np.sum(w0 ** 2, axis=1)))
    dx = max(np.abs(a["x"] - b["x"]).max() for a, b in zip(dem, ora)) / D
    dv = max(np.abs(a["v"] - b["v"]).max() for a, b in zip(dem, ora)) / vs
    dw = max(np.abs(a["w"] - b["w"]).max() for a, b in zip(dem, ora)) / ws
    de = max(np.abs(a["e"] - b["e"]).max() for a, b in zip(dem, ora))
    return dx, dv, dw, de


def contact_activity(ora):
    """From the oracle's sphere-sphere contacts (compute pair/local: r, Fn / r, |Ft|): number of
    samples with contacts, largest |Ft| (N), number of sliding contacts (|Ft| = mu |Fn|)."""
    nsamples = nslide = 0
    ftmax = 0.0
    for s in ora:
        pl = s["local"]
        if len(pl) == 0:
            continue
        fn = np.abs(pl[:, 1] * pl[:, 0])
        ft = pl[:, 2]
        touch = fn > 0
        nsamples += int(touch.any())
        ftmax = max(ftmax, float(ft.max()))
        nslide += int(np.sum(touch & (ft >= (1 - 1e-9) * MU * fn)))
    return nsamples, ftmax, nslide


@pytest.mark.parametrize("seed", SEEDS)
def test_oracle_trajectories(tmp_path, seed):
    """Centres, velocities, spins and axes of the DEMSPH clumps follow the rigid/small oracle."""
    state = initial_state(seed)
    dem = run_demsph(tmp_path, state)
    ora = run_oracle(tmp_path, state)
    nsamples, ftmax, nslide = contact_activity(ora)
    # not vacuous: contacts in most samples, tangential forces of newtons, many sliding
    # contacts, and DEMSPH sees the same sphere-sphere contacts as the oracle
    assert nsamples >= len(ora) // 2
    assert ftmax > 1.0
    assert nslide >= 20
    nsub_dem = np.array([s["nsub"] for s in dem])
    nsub_ora = np.array([np.sum(np.abs(s["local"][:, 1]) > 0) for s in ora])
    assert nsub_dem.sum() >= 30
    assert np.mean(nsub_dem == nsub_ora) >= 0.9
    dx, dv, dw, de = differences(dem, ora, state)
    print(f"seed {seed}: x/D {dx:.2e}  v/v_rms {dv:.2e}  w/w_rms {dw:.2e}  e {de:.2e}")
    assert dx < TOL_X
    assert dv < TOL_V
    assert dw < TOL_W
    assert de < TOL_E


@pytest.mark.parametrize("inertia", ["spheres", "default"])
def test_oracle_detects_wrong_inertia(tmp_path, inertia):
    """With rigid/small's own inertia (sum of the two spheres, with the correct mass or with the
    overlap counted twice) the oracle departs from DEMSPH by several times the tolerances."""
    state = initial_state(SEEDS[0])
    dem = run_demsph(tmp_path, state)
    ora = run_oracle(tmp_path, state, inertia=inertia)
    dx, dv, dw, de = differences(dem, ora, state)
    print(f"{inertia}: x/D {dx:.2e}  v/v_rms {dv:.2e}  w/w_rms {dw:.2e}  e {de:.2e}")
    assert dx > 5 * TOL_X
    assert dv > 5 * TOL_V
    assert dw > 5 * TOL_W
    assert de > 5 * TOL_E


def test_oracle_split_runs():
    """Splitting the simulation into ordinary 'run N' commands (each with a setup) must not
    change the result: like pair granular, granular/clump must not advance its tangential
    springs in the setup force computation (this failed before commit 418581f: 30 extra
    setups moved the velocities by 0.1 - 0.4 v_rms)."""
    import tempfile
    from pathlib import Path
    state = initial_state(SEEDS[0])
    with tempfile.TemporaryDirectory() as d:
        dem1 = run_demsph(Path(d), state, pre=False)
        dem2 = run_demsph(Path(d), state, pre=True)
        ora2 = run_oracle(Path(d), state, pre=True)
    # the oracle does not care how the run is split; DEMSPH should not either
    dx, dv, dw, de = differences(dem1, dem2, state)
    assert max(dx / TOL_X, dv / TOL_V, dw / TOL_W, de / TOL_E) < 1e-3
    dx, dv, dw, de = differences(dem2, ora2, state)
    assert dx < TOL_X and dv < TOL_V and dw < TOL_W and de < TOL_E


if __name__ == "__main__":
    # measure the differences: python tests/test_oracle.py [seed ...]
    import sys
    import tempfile
    from pathlib import Path
    for seed in [int(s) for s in sys.argv[1:]] or [2025, 1, 2, 3, 7, 11, 13]:
        st = initial_state(seed)
        with tempfile.TemporaryDirectory() as d:
            d = Path(d)
            dem = run_demsph(d, st)
            for mode in ("union", "spheres", "default"):
                ora = run_oracle(d, st, mode)
                print(f"seed {seed:5d} {mode:8s} x/D v w e:",
                      " ".join(f"{q:.2e}" for q in differences(dem, ora, st)),
                      " contacts (samples, max|Ft|, slides):", contact_activity(ora)
                      if mode == "union" else "")
            dem2 = run_demsph(d, st, pre=True)
            print(f"seed {seed:5d} DEMSPH split into 'run N' vs one run:",
                  " ".join(f"{q:.2e}" for q in differences(dem, dem2, st)))
