"""Contact law of pair granular/clump against closed-form solutions (doc/model.rst, sections 1 and 6).

Units SI.  Grain of Table 3: spheres of D = 4.5 mm; kn = kt = 5e6 N/m.
"""
import numpy as np
import pytest

from conftest import atoms, setup_box, union_volume

D = 4.5e-3
R = D / 2
KN = 5.0e6
KT = 5.0e6
RHO = 2650.0


def two_spheres(L, x2, mu=0.5, dampn=0.0, dampt=0.0, kt=KT, v=None, fix=True):
    setup_box(L)
    L.command("create_atoms 1 single 0 0 0")
    L.command(f"create_atoms 1 single {x2[0]} {x2[1]} {x2[2]}")
    L.command(f"set_clump all diameter {D} single density {RHO}")
    L.command("pair_style granular/clump")
    L.command(f"pair_coeff * * kn {KN} kt {kt} mu {mu} dampn {dampn} dampt {dampt}")
    L.command("neighbor 1e-3 bin")
    if fix:
        L.command("fix nve all nve/clump")
    L.command("compute p all pair granular/clump")
    L.command("thermo_style custom step pe c_p[1] c_p[2]")
    if v is not None:
        L.command(f"velocity all set 0 0 0")
        L.command(f"group a id 1")
        L.command(f"group b id 2")
        L.command(f"velocity a set {v} 0 0")
        L.command(f"velocity b set {-v} 0 0")


@pytest.mark.parametrize("overlap", [1e-6, 1e-5, 2e-4, 1e-3])
def test_normal_force_is_kn_times_overlap(lmp, overlap):
    """F = Kn * overlap along the line of centres (eq. 2, secant stiffness)."""
    two_spheres(lmp, (D - overlap, 0, 0))
    lmp.command("run 0")
    f = atoms(lmp, "f")
    assert f[0, 0] == pytest.approx(-KN * overlap, rel=1e-12)
    assert f[1, 0] == pytest.approx(KN * overlap, rel=1e-12)
    assert np.abs(f[:, 1:]).max() == 0.0
    # elastic energy 1/2 kn d^2 and one contact
    assert lmp.get_thermo("pe") == pytest.approx(0.5 * KN * overlap**2, rel=1e-12)
    assert lmp.last_thermo()["c_p[1]"] == 1 and lmp.last_thermo()["c_p[2]"] == 1


def test_no_force_without_overlap(lmp):
    two_spheres(lmp, (D * 1.0001, 0, 0))
    lmp.command("run 0")
    assert np.abs(atoms(lmp, "f")).max() == 0.0
    assert lmp.last_thermo()["c_p[1]"] == 0


def clump_spheres(x, e, a):
    return [np.asarray(x) + a * np.asarray(e), np.asarray(x) - a * np.asarray(e)]


def test_clump_pair_forces_and_torques_match_sphere_sum(lmp):
    """Two 80 % clumps in a random skew configuration: force and torque on each body equal the
    sum over the touching constituent-sphere pairs of Kn*overlap*n, with torque (p_a - x) x F
    (the normal force acts along the line through the two sphere centres)."""
    rng = np.random.default_rng(3)
    a = 0.5 * (1 - 0.8) * D
    # nearly parallel axes side by side: all four sphere pairs overlap
    e1 = np.array([0.1, 1.0, 0.2]) + 0.05 * rng.normal(size=3); e1 /= np.linalg.norm(e1)
    e2 = np.array([-0.1, 1.0, -0.1]) + 0.05 * rng.normal(size=3); e2 /= np.linalg.norm(e2)
    x1 = np.zeros(3)
    x2 = np.array([D - 3e-4, 1e-4, -5e-5])
    setup_box(lmp)
    lmp.command("create_atoms 1 single 0 0 0")
    lmp.command(f"create_atoms 1 single {x2[0]} {x2[1]} {x2[2]}")
    lmp.command(f"set_clump all diameter {D} overlap 0.8 density {RHO} axis {e1[0]} {e1[1]} {e1[2]}")
    lmp.command(f"group two id 2")
    lmp.command(f"set_clump two axis {e2[0]} {e2[1]} {e2[2]}")
    lmp.command("pair_style granular/clump")
    lmp.command(f"pair_coeff * * kn {KN} kt {KT} mu 0.5")
    lmp.command("compute p all pair granular/clump")
    lmp.command("thermo_style custom step pe c_p[1]")
    lmp.command("run 0")

    F1 = np.zeros(3); T1 = np.zeros(3); T2 = np.zeros(3); n_contacts = 0; energy = 0.0
    for pa in clump_spheres(x1, e1, a):
        for pb in clump_spheres(x2, e2, a):
            d = pa - pb
            r = np.linalg.norm(d)
            delta = D - r
            if delta <= 0:
                continue
            n_contacts += 1
            F = KN * delta * d / r
            F1 += F
            T1 += np.cross(pa - x1, F)
            T2 += np.cross(pb - x2, -F)
            energy += 0.5 * KN * delta**2
    assert n_contacts == 4, "configuration must exercise several sub-contacts"
    f = atoms(lmp, "f")
    t = atoms(lmp, "torque")
    scale = np.abs(F1).max()
    np.testing.assert_allclose(f[0], F1, atol=1e-10 * scale)
    np.testing.assert_allclose(f[1], -F1, atol=1e-10 * scale)
    np.testing.assert_allclose(t[0], T1, atol=1e-10 * scale * D)
    np.testing.assert_allclose(t[1], T2, atol=1e-10 * scale * D)
    assert lmp.last_thermo()["c_p[1]"] == n_contacts
    assert lmp.get_thermo("pe") == pytest.approx(energy, rel=1e-10)


def collide(L, v0, dampn, steps, dt):
    two_spheres(L, (D * 1.01, 0, 0), dampn=dampn, v=v0)
    L.command(f"timestep {dt}")
    L.command("thermo_style custom step pe ke")
    L.command(f"run {steps}")
    return atoms(L, "v")


def test_elastic_rebound_conserves_energy(lmp):
    """No damping: the rebound is elastic.  Velocity Verlet on a harmonic spring conserves a
    shadow energy; the true energy oscillates during the contact with relative amplitude
    (w dt)^2 / 4 (w = sqrt(kn/meff)), i.e. 2.25e-4 for w dt = 0.03, and the speed after
    separation is exact to O((w dt)^2).  Measured: 2.24e-4 during contact, 1e-5 after."""
    m = RHO * 4 / 3 * np.pi * R**3
    meff = m / 2
    w = np.sqrt(KN / meff)
    dt = 0.03 / w
    tc = np.pi / w
    v0 = 0.1
    two_spheres(lmp, (D + 2 * v0 * 10 * dt, 0, 0), v=v0)
    lmp.command(f"timestep {dt}")
    lmp.command("thermo_style custom step pe ke")
    e0 = 2 * 0.5 * m * v0**2
    emax_err = 0.0
    nsteps = int(2.5 * tc / dt) + 40
    for _ in range(nsteps // 10):
        lmp.command("run 10 pre no post no")
        v = atoms(lmp, "v")
        ke = 0.5 * m * (v**2).sum()
        emax_err = max(emax_err, abs(ke + lmp.get_thermo("pe") - e0) / e0)
    v = atoms(lmp, "v")
    assert lmp.get_thermo("pe") == 0.0, "spheres must have separated"
    assert v[0, 0] == pytest.approx(-v0, rel=2e-4)
    assert v[1, 0] == pytest.approx(v0, rel=2e-4)
    assert emax_err < 1.05 * (w * dt) ** 2 / 4


@pytest.mark.parametrize("zeta", [0.05, 0.2, 0.5])
def test_restitution_matches_linear_spring_dashpot(lmp, zeta):
    """Normal dashpot with critical damping ratio zeta: e = exp(-pi zeta / sqrt(1 - zeta^2))
    (damped linear oscillator, contact ends when the overlap returns to zero)."""
    m = RHO * 4 / 3 * np.pi * R**3
    w = np.sqrt(KN / (m / 2))
    dt = 0.01 / w
    v0 = 0.1
    two_spheres(lmp, (D + 2 * v0 * 5 * dt, 0, 0), dampn=zeta, v=v0)
    lmp.command(f"timestep {dt}")
    lmp.command(f"run {int(1.5 * np.pi / w / dt) + 50}")
    v = atoms(lmp, "v")
    e_expected = np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))
    assert lmp.last_thermo()["c_p[1]"] == 0
    assert v[1, 0] / v0 == pytest.approx(e_expected, rel=5e-3)
    assert v[0, 0] / -v0 == pytest.approx(e_expected, rel=5e-3)


def test_tangential_spring_grows_with_kt_caps_at_mu_fn_and_dissipates_mu_fn_slip(lmp):
    """Sphere B (pressed onto fixed sphere A with constant overlap) is spun about an axis
    through its own centre by fix move: the contact point slides at u = w l (l = R - delta/2).
    Expected (eqs. 3-5): Ft = kt u t while kt u t < mu Fn, then Ft = mu Fn (Coulomb slip);
    energy balance: work of the driving torque = spring energy kept + mu Fn * slip distance."""
    delta = 2e-4
    mu = 0.4
    setup_box(lmp)
    lmp.command("create_atoms 1 single 0 0 0")
    lmp.command(f"create_atoms 1 single 0 0 {D - delta}")
    lmp.command(f"set_clump all diameter {D} single density {RHO}")
    lmp.command("pair_style granular/clump")
    lmp.command(f"pair_coeff * * kn {KN} kt {KT} mu {mu}")
    lmp.command("group b id 2")
    w = 2.0  # rad/s
    period = 2 * np.pi / w
    lmp.command(f"fix spin b move rotate 0 0 {D - delta} 1 0 0 {period}")
    dt = 1e-6
    lmp.command(f"timestep {dt}")
    lmp.command("thermo_style custom step pe")
    lever = R - delta / 2
    u = w * lever
    fn = KN * delta
    s_cap = mu * fn / KT
    n_stick = s_cap / (u * dt)
    nsteps = int(3 * n_stick)
    work = 0.0
    ft_prev = 0.0
    ft_hist = []
    lmp.command("run 0")
    for k in range(1, nsteps + 1):
        lmp.command("run 1 pre no post no")
        f = atoms(lmp, "f")
        t = atoms(lmp, "torque")
        ft = np.hypot(f[1, 0], f[1, 1])
        ft_hist.append(ft)
        # power of the driving torque; trapezoid rule (exact while F grows linearly)
        work += 0.5 * (ft_prev + ft) * u * dt
        assert -t[1, 0] * w == pytest.approx(ft * u, rel=1e-9, abs=1e-18)
        ft_prev = ft
        assert f[1, 2] == pytest.approx(fn, rel=1e-6)  # normal force unchanged
    ft_hist = np.array(ft_hist)
    k_stick = int(0.8 * n_stick)
    # linear growth with slope kt * u * dt per step while sticking
    np.testing.assert_allclose(ft_hist[:k_stick], KT * u * dt * np.arange(1, k_stick + 1),
                               rtol=1e-9)
    # capped at mu Fn when sliding
    np.testing.assert_allclose(ft_hist[int(1.2 * n_stick):], mu * fn, rtol=1e-12)
    # dissipation = work - stored spring energy = mu Fn * slip
    spring = lmp.get_thermo("pe") - 0.5 * KN * delta**2
    assert spring == pytest.approx(0.5 * KT * s_cap**2, rel=1e-9)
    slip = nsteps * u * dt - s_cap
    assert work - spring == pytest.approx(mu * fn * slip, rel=2e-3)


def test_tangential_force_scales_with_kt():
    """Doubling kt doubles the stick-phase tangential force for the same slide.
    (One LAMMPS instance at a time: a plugin registers in one live instance only.)"""
    from conftest import new_lammps
    out = []
    for kt in (KT, 2 * KT):
        L = new_lammps()
        setup_box(L)
        L.command("create_atoms 1 single 0 0 0")
        L.command(f"create_atoms 1 single 0 0 {D - 2e-4}")
        L.command(f"set_clump all diameter {D} single density {RHO}")
        L.command("pair_style granular/clump")
        L.command(f"pair_coeff * * kn {KN} kt {kt} mu 10")
        L.command("group b id 2")
        L.command(f"fix spin b move rotate 0 0 {D - 2e-4} 1 0 0 3.0")
        L.command("timestep 1e-6")
        L.command("run 20")
        out.append(np.abs(atoms(L, "f")[1, :2]).max())
        L.close()
    assert out[1] == pytest.approx(2 * out[0], rel=1e-9)
    assert out[0] > 0


def test_single_matches_compute_and_leaves_history_alone():
    """compute pair/local calls single(): its force vector on atom i (patom1 of compute
    property/local) must equal, component by component with its sign, the force compute()
    applied to that atom of the isolated pair (and minus the one on the other atom), with a
    loaded tangential spring; the pair is repulsive: the force on i has a positive component
    along x_i - x_j, and single()'s scalar (compute pair/local 'force' = fforce r) is that
    component, positive.  Calling single() every step must not change the trajectory (it must
    not touch the contact history)."""
    from conftest import new_lammps

    def scene(with_local):
        L = new_lammps()
        setup_box(L)
        L.command("create_atoms 1 single 0 0 0")
        L.command(f"create_atoms 1 single 0.00448 0.0 0.0")
        L.command(f"set_clump all diameter {D} overlap 0.8 density {RHO} axis 0.3 1 0.2")
        L.command("pair_style granular/clump")
        L.command("pair_coeff * * kn 5e4 kt 5e4 mu 0.3")  # soft: contact lasts the run
        L.command("group b id 2")
        L.command("velocity b set -0.02 0.2 0.1")
        L.command("fix nve all nve/clump")
        L.command("timestep 1e-7")
        if with_local:
            L.command("compute pl all pair/local p1 p2 p3 p4 force")
            L.command("compute ids all property/local patom1 patom2")
            L.command("dump d all local 1 /dev/null c_pl[1] c_pl[2] c_pl[3] c_pl[4] c_pl[5] c_ids[1] c_ids[2]")
        L.command("run 100")
        return L

    L = scene(True)
    f = atoms(L, "f")
    x1 = atoms(L, "x")
    pl = np.array(L.numpy.extract_compute("pl", 2, 2)).reshape(-1, 5)  # local array
    ids = np.array(L.numpy.extract_compute("ids", 2, 2)).reshape(-1, 2).astype(int)
    L.close()
    assert pl.shape[0] == 1 and pl[0, 3] == 3  # (+,+), (-,-) and one crossed sub-contact
    assert np.abs(f[0, 1:]).max() > 1e-3 * np.abs(f[0, 0]), "tangential spring must be loaded"
    i, j = ids[0] - 1            # single() returns the force on i = patom1
    assert {i, j} == {0, 1}
    fs = pl[0, :3]
    # an isolated pair: compute() put +F on one atom and -F on the other
    np.testing.assert_allclose(f[j], -f[i], rtol=0, atol=1e-12 * np.abs(f).max())
    np.testing.assert_allclose(fs, f[i], rtol=1e-12, atol=1e-12 * np.abs(f).max())
    d = x1[i] - x1[j]
    fn = fs @ d / np.linalg.norm(d)
    assert fn > 0.5 * np.linalg.norm(fs), "single() force must push i away from j (repulsive)"
    assert pl[0, 4] == pytest.approx(fn, rel=1e-12)
    L = scene(False)
    x2 = atoms(L, "x")
    L.close()
    np.testing.assert_array_equal(x1, x2)
