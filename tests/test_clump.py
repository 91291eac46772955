"""Clump bodies: union mass and inertia, free rigid-body motion, conservation in collisions.

Reference numbers (doc/model.rst, section 7, Table 3 grain: two 4.5 mm spheres, 80 % overlap,
l = 0.9 mm, 2650 kg/m3): union volume 6.1836e-8 m3, mass 1.6387e-4 kg, principal inertia
3.495e-10 kg m2 about the clump axis and 4.270e-10 kg m2 about a perpendicular axis.
"""
import numpy as np
import pytest

from conftest import atoms, setup_box, union_inertia_numeric, union_volume

D = 4.5e-3
R = D / 2
OV = 0.8
A = 0.5 * (1 - OV) * D
RHO = 2650.0
MASS_REF = 1.6387e-4
IA_REF = 3.495e-10
IP_REF = 4.270e-10


def one_clump(L, axis=(0, 0, 1), omega=(0, 0, 0), v=(0, 0, 0)):
    setup_box(L, lo=-1.0, hi=1.0)
    L.command("create_atoms 1 single 0 0 0")
    L.command(f"set_clump all diameter {D} overlap {OV} density {RHO} axis {axis[0]} {axis[1]} {axis[2]}")
    L.command("pair_style granular/clump dtcheck no")    # one free body: no contact, large steps
    L.command("pair_coeff * * kn 5e6 kt 5e6 mu 0.5")
    L.command(f"set atom 1 omega {omega[0]} {omega[1]} {omega[2]}")
    L.command(f"velocity all set {v[0]} {v[1]} {v[2]}")
    L.command("fix nve all nve/clump")
    L.command("thermo_style custom step f_nve[1] f_nve[2]")


def test_union_formulas_match_reference_numbers():
    """The analytic union volume and the quadrature inertia reproduce the reference numbers of doc/model.rst, section 7."""
    assert union_volume(R, A) == pytest.approx(6.1836e-8, rel=2e-5)
    ia, ip = union_inertia_numeric(R, A, RHO)
    assert ia == pytest.approx(IA_REF, rel=3e-4)
    assert ip == pytest.approx(IP_REF, rel=3e-4)


def test_set_clump_mass_and_bounding_radius(lmp):
    one_clump(lmp)
    lmp.command("run 0")
    assert atoms(lmp, "rmass")[0] == pytest.approx(MASS_REF, rel=1e-4)
    assert atoms(lmp, "rmass")[0] == pytest.approx(RHO * union_volume(R, A), rel=1e-12)
    assert atoms(lmp, "radius")[0] == pytest.approx(R + A, rel=1e-14)
    cl = atoms(lmp, "d2_clump")
    np.testing.assert_allclose(cl[0], [0, 0, 1, A], rtol=1e-14)


@pytest.mark.parametrize("axis_omega,ref", [((0, 0, 1), "ia"), ((1, 0, 0), "ip")])
def test_rotational_energy_uses_union_inertia(lmp, axis_omega, ref):
    """Spin about the axis (e = z) gives 1/2 Ia w^2; about a perpendicular axis 1/2 Ip w^2,
    with Ia, Ip by quadrature (independent of the closed forms in the code)."""
    w = 3.0
    one_clump(lmp, axis=(0, 0, 1), omega=tuple(w * c for c in axis_omega))
    lmp.command("run 0")
    ia, ip = union_inertia_numeric(R, A, RHO)
    expected = 0.5 * (ia if ref == "ia" else ip) * w * w
    assert lmp.last_thermo()["f_nve[2]"] == pytest.approx(expected, rel=1e-6)


def rotate(v, k, theta):
    k = k / np.linalg.norm(k)
    return v * np.cos(theta) + np.cross(k, v) * np.sin(theta) + k * np.dot(k, v) * (1 - np.cos(theta))


def test_torque_free_precession_is_exact(lmp):
    """Free axisymmetric top: L = I(e) w is constant and the axis precesses about L at the
    rate |L| / Ip: e(t) = Rot(L/|L|, |L| t / Ip) e0.  The centre moves at constant velocity
    (the centre of mass is the clump centre by symmetry)."""
    e0 = np.array([1.0, 2.0, 2.0]) / 3.0
    w0 = np.array([40.0, -25.0, 10.0])
    v0 = np.array([0.01, 0.0, -0.02])
    one_clump(lmp, axis=e0, omega=w0, v=v0)
    ia, ip = union_inertia_numeric(R, A, RHO)
    Lvec = ip * w0 + (ia - ip) * np.dot(w0, e0) * e0
    dt = 1e-4
    n = 2000
    lmp.command(f"timestep {dt}")
    lmp.command(f"run {n}")
    t = n * dt
    e_exp = rotate(e0, Lvec, np.linalg.norm(Lvec) * t / ip)
    e = atoms(lmp, "d2_clump")[0, :3]
    w = atoms(lmp, "omega")[0]
    L_now = ip * w + (ia - ip) * np.dot(w, e) * e
    np.testing.assert_allclose(e, e_exp, atol=1e-6)
    np.testing.assert_allclose(L_now, Lvec, rtol=1e-6)
    np.testing.assert_allclose(atoms(lmp, "x")[0], v0 * t, rtol=1e-12)
    assert np.linalg.norm(e) == pytest.approx(1.0, abs=1e-14)
    assert abs(np.dot(e, e_exp) - 1) < 1e-10


def spin_angmom(L, m, w, e, a, r):
    ia, ip = np.empty(len(m)), np.empty(len(m))
    for k in range(len(m)):
        rs = r[k] - a[k]
        ia_k, ip_k = union_inertia_numeric(rs, a[k], 1.0)
        vol = union_volume(rs, a[k])
        ia[k], ip[k] = m[k] * ia_k / vol, m[k] * ip_k / vol
    we = np.sum(w * e, axis=1)
    return ip[:, None] * w + ((ia - ip) * we)[:, None] * e


def test_collision_conserves_momentum_and_angular_momentum(lmp):
    """Off-centre clump-clump collisions with friction and no damping: total linear momentum
    and total angular momentum (orbital + spin, spin = I(e) w) are constant.  The pair forces
    are equal and opposite and the torques are (c - x) x F about each centre, so the
    kick-rotate-kick step conserves both exactly; the tolerance is round-off (1e-10)."""
    setup_box(lmp, lo=-0.05, hi=0.05)
    rng = np.random.default_rng(7)
    pos = [(0, 0, 0), (0.0056, 0.0012, 0.0006), (-0.0003, 0.0057, -0.0009)]
    for p in pos:
        lmp.command(f"create_atoms 1 single {p[0]} {p[1]} {p[2]}")
    lmp.command(f"set_clump all diameter {D} overlap {OV} density {RHO} axis random 4242")
    lmp.command("pair_style granular/clump")
    lmp.command("pair_coeff * * kn 5e6 kt 5e6 mu 0.5")
    lmp.command("compute p all pair granular/clump")
    lmp.command("fix nve all nve/clump")
    lmp.command("thermo_style custom step c_p[1] c_p[2]")
    vel = [(0.5, 0.3, 0.0), (-0.8, 0.0, 0.02), (0.0, -0.9, 0.05)]
    for k, vv in enumerate(vel):
        lmp.command(f"set atom {k+1} vx {vv[0]} vy {vv[1]} vz {vv[2]} omega {rng.normal()*50} {rng.normal()*50} {rng.normal()*50}")
    lmp.command("timestep 2e-7")

    def totals():
        m = atoms(lmp, "rmass"); v = atoms(lmp, "v"); x = atoms(lmp, "x")
        w = atoms(lmp, "omega"); cl = atoms(lmp, "d2_clump"); r = atoms(lmp, "radius")
        P = (m[:, None] * v).sum(axis=0)
        Lorb = np.cross(x, m[:, None] * v).sum(axis=0)
        Lspin = spin_angmom(lmp, m, w, cl[:, :3], cl[:, 3], r).sum(axis=0)
        return P, Lorb + Lspin

    lmp.command("run 0")
    P0, L0 = totals()
    maxcontacts = 0
    for _ in range(40):
        lmp.command("run 100 pre no post no")
        maxcontacts = max(maxcontacts, lmp.last_thermo()["c_p[1]"])
        vmax_change = np.abs(atoms(lmp, "v") - np.array(vel)).max()
        P, Lt = totals()
        np.testing.assert_allclose(P, P0, atol=1e-10 * np.abs(P0).max())
        np.testing.assert_allclose(Lt, L0, atol=1e-10 * np.abs(L0).max())
    # the clumps must have collided: velocities changed by a good fraction
    assert np.abs(atoms(lmp, "v") - np.array(vel)).max() > 0.1
