"""DEMSPH clumps against LAMMPS's own rigid-body machinery (the "oracle").

The same colliding cluster of two-sphere clumps (D = 4.5 mm, overlap 0.8, rho = 2650) is run
two ways from identical initial states:

* DEMSPH: one atom per clump, ``pair_style granular/clump`` + ``fix nve/clump``;
* built-in: each clump is a molecule of two overlapping spheres integrated by
  ``fix rigid/small molecule`` with ``neigh_modify exclude molecule/intra all`` and
  ``pair_style granular`` (``hooke kn 0 tangential linear_history kt 0 mu``, no damping).

fix rigid/small would compute the body mass and inertia from the two spheres, counting the
lens-shaped overlap twice.  The oracle therefore gets the exact union mass, centre and inertia
tensor (and the initial centre velocity and angular momentum) through its ``infile`` keyword;
each sphere atom carries half the union mass so per-atom sums are consistent too.  The union
inertia is computed here by quadrature over discs, independently of demsph_clump.h.

Both paths use the same linear spring, incremental tangential spring (rotated into the contact
plane, magnitude kept) and Coulomb cap, so they must agree up to

1. the integrator: rigid/small advances the quaternion with a Richardson iteration,
   fix nve/clump rotates the axis exactly for the torque-free axisymmetric body: both are
   second order, their difference is O(dt^2) per unit time;
2. the lever arm of the relative contact velocity: pair granular uses the sphere radius,
   granular/clump the exact contact point (radius - overlap/2): O(overlap/D) in the
   tangential spring increments (torques are identical: both use the contact point);
3. round-off, which does not grow much over a few hundred contact steps.

Tolerances are set a few times above the measured differences (see the constants below and
bench/RESULTS.md) and far below the effect of giving the oracle the inertia of the sum of the
two spheres, which ``test_oracle_detects_wrong_inertia`` checks: the comparison is not vacuous.
"""
import numpy as np
import pytest

from conftest import new_lammps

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

# measured maximum differences (see module docstring) and the tolerances used
TOL_X = 1.0e-4                    # centre position, relative to D
TOL_V = 1.0e-2                    # centre velocity, relative to the rms initial speed
TOL_W = 1.0e-2                    # angular velocity, relative to the rms initial spin
TOL_E = 1.0e-3                    # clump axis (unit vector)


# ------------------------------------------------------------------ union geometry (independent)
def union_properties(R, a, rho):
    """Mass and principal inertia (axial, perpendicular) of the union of two spheres of radius R
    at +/- a, integrating discs of radius r(z)^2 = R^2 - (|z| - a)^2 with Gauss-Legendre rules
    on [0, a] and [a, a + R] (the integrands are polynomials there, so the rule is exact)."""
    xg, wg = np.polynomial.legendre.leggauss(8)
    m = ia = ip = 0.0
    for lo, hi in ((0.0, a), (a, a + R)):
        z = 0.5 * (hi - lo) * xg + 0.5 * (hi + lo)
        w = 0.5 * (hi - lo) * wg
        r2 = R * R - (z - a) ** 2
        m += 2 * rho * np.sum(w * np.pi * r2)
        ia += 2 * rho * np.sum(w * np.pi * r2 ** 2 / 2)
        ip += 2 * rho * np.sum(w * (np.pi * r2 ** 2 / 4 + np.pi * r2 * z * z))
    return m, ia, ip


MASS, IAX, IPERP = union_properties(R, A, RHO)


def test_union_properties():
    """The quadrature reproduces the brief's values and the set_clump mass."""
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
def initial_state(seed=2025, shape=(3, 2, 2)):
    """Clumps on a 3x2x2 lattice whose bounding spheres nearly touch, random axes, converging
    velocities and random spins (surface speeds > approach speeds, so contacts slide and roll)."""
    rng = np.random.default_rng(seed)
    s = 2 * (R + A) + 0.02e-3
    g = np.array(np.meshgrid(*[np.arange(m) for m in shape], indexing='ij'), float).reshape(3, -1).T
    x = (g - g.mean(axis=0)) * s
    e = rng.normal(size=x.shape)
    e /= np.linalg.norm(e, axis=1)[:, None]
    v = -2.0 * x / s + 0.5 * rng.normal(size=x.shape)
    w = 600.0 * rng.normal(size=x.shape)
    return x, e, v, w


def inertia_tensor(e, iax, iperp):
    return iperp * np.eye(3) + (iax - iperp) * np.outer(e, e)


# ------------------------------------------------------------------ the two runs
COMMON = f"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
newton on
"""


def run_demsph(tmp, state):
    x, e, v, w = state
    n = len(x)
    lines = [f"DEMSPH clumps\n\n{n} atoms\n1 atom types\n",
             "-0.05 0.05 xlo xhi\n-0.05 0.05 ylo yhi\n-0.05 0.05 zlo zhi\n\nAtoms # sphere\n"]
    lines += [f"{i + 1} 1 {2 * (R + A):.17g} {RHO} {x[i, 0]:.17g} {x[i, 1]:.17g} {x[i, 2]:.17g}" for i in range(n)]
    lines += ["\nVelocities\n"]
    lines += [f"{i + 1} {v[i, 0]:.17g} {v[i, 1]:.17g} {v[i, 2]:.17g} {w[i, 0]:.17g} {w[i, 1]:.17g} {w[i, 2]:.17g}"
              for i in range(n)]
    lines += ["\nClumps\n"]
    lines += [f"{i + 1} {e[i, 0]:.17g} {e[i, 1]:.17g} {e[i, 2]:.17g} {A:.17g}" for i in range(n)]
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
thermo_style custom step c_P[1] c_P[2]
timestep {DT}
run 0 post no
""")

    def sample():
        tag = L.numpy.extract_atom("id")
        o = np.argsort(tag)
        return dict(x=L.numpy.extract_atom("x")[o].copy(), v=L.numpy.extract_atom("v")[o].copy(),
                    w=L.numpy.extract_atom("omega")[o].copy(),
                    e=L.numpy.extract_atom("d2_clump")[o, :3].copy(),
                    f=L.numpy.extract_atom("f")[o].copy(), t=L.numpy.extract_atom("torque")[o].copy(),
                    nsub=L.numpy.extract_compute("P", 0, 1)[0])

    out = [sample()]
    for _ in range(NSTEP // NEVERY):
        L.command(f"run {NEVERY} pre no post no")
        out.append(sample())
    L.close()
    return out


def run_oracle(tmp, state, inertia="union"):
    """inertia: 'union' (exact, via infile), 'spheres' (rigid/small's own sum over the two
    spheres, each of half the union mass) -- the latter only to show the test is sensitive."""
    x, e, v, w = state
    n = len(x)
    msph = 0.5 * MASS
    rho_sph = msph / (4.0 / 3.0 * np.pi * R ** 3)
    lines = [f"oracle spheres\n\n{2 * n} atoms\n1 atom types\n",
             "-0.05 0.05 xlo xhi\n-0.05 0.05 ylo yhi\n-0.05 0.05 zlo zhi\n\nAtoms # sphere\n"]
    mol, vel = [], []
    for i in range(n):
        for k, sgn in enumerate((1.0, -1.0)):
            d = sgn * A * e[i]
            p = x[i] + d
            vi = v[i] + np.cross(w[i], d)
            idx = 2 * i + k + 1
            lines.append(f"{idx} 1 {D:.17g} {rho_sph:.17g} {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}")
            mol.append(f"{idx} {i + 1}")
            vel.append(f"{idx} {vi[0]:.17g} {vi[1]:.17g} {vi[2]:.17g} {w[i, 0]:.17g} {w[i, 1]:.17g} {w[i, 2]:.17g}")
    lines += ["\nMolecules\n"] + mol + ["\nVelocities\n"] + vel
    (tmp / "oracle.data").write_text("\n".join(lines) + "\n")

    infile = ""
    if inertia == "union":
        rows = [f"{n}"]
        for i in range(n):
            I = inertia_tensor(e[i], IAX, IPERP)
            Lm = I @ w[i]
            rows.append(" ".join(f"{float(c):.17g}" for c in
                                 [i + 1, MASS, *x[i], I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2],
                                  I[1, 2], *v[i], *Lm]) + " 0 0 0")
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
run 0 post no
""")

    def sample():
        tag = L.numpy.extract_atom("id")
        o = np.argsort(tag)
        xs = L.numpy.extract_atom("x")[o]
        vs = L.numpy.extract_atom("v")[o]
        ws = L.numpy.extract_atom("omega")[o]
        fs = L.numpy.extract_atom("f")[o]
        ts = L.numpy.extract_atom("torque")[o]
        xc = 0.5 * (xs[0::2] + xs[1::2])
        pl = L.numpy.extract_compute("PL", 2, 2)
        pl = np.zeros((0, 3)) if pl is None else np.atleast_2d(pl).copy()
        return dict(x=xc, v=0.5 * (vs[0::2] + vs[1::2]), w=ws[0::2].copy(),
                    e=(xs[0::2] - xs[1::2]) / (2 * A), f=fs[0::2] + fs[1::2],
                    t=(np.cross(xs[0::2] - xc, fs[0::2]) + np.cross(xs[1::2] - xc, fs[1::2])
                       + ts[0::2] + ts[1::2]), local=pl)

    out = [sample()]
    for _ in range(NSTEP // NEVERY):
        L.command(f"run {NEVERY} pre no post no")
        out.append(sample())
    L.close()
    return out


def differences(dem, ora, state):
    _, _, v0, w0 = state
    vs = np.sqrt(np.mean(np.sum(v0 ** 2, axis=1)))
    ws = np.sqrt(np.mean(np.sum(w0 ** 2, axis=1)))
    dx = max(np.abs(a["x"] - b["x"]).max() for a, b in zip(dem, ora)) / D
    dv = max(np.abs(a["v"] - b["v"]).max() for a, b in zip(dem, ora)) / vs
    dw = max(np.abs(a["w"] - b["w"]).max() for a, b in zip(dem, ora)) / ws
    de = max(np.abs(a["e"] - b["e"]).max() for a, b in zip(dem, ora))
    return dx, dv, dw, de


def contact_activity(ora):
    """(number of samples with contacts, max |Ft|, number of sliding contacts) from the oracle's
    sphere-sphere contacts (compute pair/local: dist, normal force / r, |Ft|)."""
    nc = nslide = 0
    ftmax = 0.0
    for s in ora:
        pl = s["local"]
        if len(pl) == 0:
            continue
        fn = np.abs(pl[:, 1] * pl[:, 0])
        ft = pl[:, 2]
        touch = fn > 0
        nc += int(touch.any())
        ftmax = max(ftmax, ft.max())
        nslide += int(np.sum(touch & (ft >= (1 - 1e-9) * MU * fn)))
    return nc, ftmax, nslide


@pytest.fixture(scope="module")
def state():
    return initial_state()


def test_oracle_trajectories(tmp_path, state):
    """Centres, velocities, spins and axes of the DEMSPH clumps follow the rigid/small oracle."""
    dem = run_demsph(tmp_path, state)
    ora = run_oracle(tmp_path, state)
    nc, ftmax, nslide = contact_activity(ora)
    # not vacuous: contacts in most samples, tangential forces, Coulomb sliding, and the clumps
    # moved and turned
    assert nc >= len(ora) // 2
    assert ftmax > 0.0
    assert nslide > 0
    assert max(s["nsub"] for s in dem) > 0
    dx, dv, dw, de = differences(dem, ora, state)
    print(f"max differences: x/D {dx:.3e}  v/v_rms {dv:.3e}  w/w_rms {dw:.3e}  e {de:.3e}")
    assert dx < TOL_X
    assert dv < TOL_V
    assert dw < TOL_W
    assert de < TOL_E


def test_oracle_detects_wrong_inertia(tmp_path, state):
    """With rigid/small's default inertia (sum of the two spheres, double counting the overlap)
    the oracle departs from DEMSPH by far more than the tolerances: the comparison has teeth."""
    dem = run_demsph(tmp_path, state)
    ora = run_oracle(tmp_path, state, inertia="spheres")
    dx, dv, dw, de = differences(dem, ora, state)
    print(f"wrong inertia: x/D {dx:.3e}  v/v_rms {dv:.3e}  w/w_rms {dw:.3e}  e {de:.3e}")
    assert dw > 5 * TOL_W
    assert max(dx / TOL_X, dv / TOL_V, de / TOL_E) > 5


if __name__ == "__main__":
    import sys
    import tempfile
    from pathlib import Path
    st = initial_state(int(sys.argv[1]) if len(sys.argv) > 1 else 2025)
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        dem = run_demsph(d, st)
        for mode in ("union", "spheres"):
            ora = run_oracle(d, st, mode)
            print(mode, "diffs x/D v w e:", ["%.3e" % q for q in differences(dem, ora, st)],
                  "contacts/ftmax/nslide:", contact_activity(ora))
