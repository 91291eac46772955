"""Virial and energy of pair sph/porous and fix sph/drag (issue 10).

Before the issue the pair tallied no virial and no energy and the fix set no virial flag:
thermo pressure, compute pressure and compute stress/atom missed the pore fluid entirely
(zero pressure for a compressed fluid).  Sign conventions are LAMMPS's: compute pressure
NULL virial = sum_pairs r_ab . F_ab / (3V), compute stress/atom = -(per-atom virial), so
sum over atoms of stress/atom = -(pressure tensor) * V.
"""
import numpy as np
import pytest

from conftest import new_lammps, parse_thermo, read_dump, run_lmp

RHO0, C0 = 1000.0, 10.0
B = C0**2 * RHO0 / 7


def tait(rho, pback=0.0):
    return B * ((rho / RHO0) ** 7 - 1) + pback


def tait_energy_per_mass(rho, pback=0.0):
    """int_rho0^rho p / r^2 dr by Gauss-Legendre quadrature (independent of the closed form
    in the code)."""
    x, w = np.polynomial.legendre.leggauss(30)
    r = 0.5 * (rho - RHO0) * x + 0.5 * (rho + RHO0)
    return 0.5 * (rho - RHO0) * np.sum(w * tait(r, pback) / r**2)


UNIFORM = """
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
region box block 0 {box} 0 {box} 0 {box}
create_box 1 box
lattice sc {dx} origin 0.5 0.5 0.5
create_atoms 1 box
set type 1 diameter 0
set type 1 mass {m}
pair_style sph/porous h {h} rho0 1000 c0 10 mu 1e-3 pback {pback}
pair_coeff * * fluid
compute pv all pressure NULL virial
compute pe all pe
compute pea all pe/atom
thermo_style custom step c_pv c_pe
thermo_modify format float %.15g
run 0
"""


def _uniform(hdx, delta, pback=0.0, n=10, dx=1e-3):
    """Periodic sc lattice at rest, masses scaled so that rhobar = rho0 (1 + delta) exactly
    (uniform lattice: rhobar is linear in the common mass).  Returns (P_virial, p, pe, e_atom,
    m)."""
    L = new_lammps()
    try:
        kw = dict(box=n * dx, dx=dx, h=hdx * dx, pback=pback)
        L.commands_string(UNIFORM.format(m=RHO0 * dx**3, **kw))
        rb = L.numpy.extract_atom("d_demsph_rhobar")[:L.extract_global("nlocal")]
        assert np.ptp(rb) < 1e-12 * rb[0]
        m = RHO0 * dx**3 * RHO0 * (1 + delta) / rb[0]
        L.command(f"set type 1 mass {float(m)!r}")
        L.command("run 0")
        nloc = L.extract_global("nlocal")
        pf = L.numpy.extract_atom("d_demsph_pf")[:nloc].copy()
        rb = L.numpy.extract_atom("d_demsph_rhobar")[:nloc].copy()
        pv = L.extract_compute("pv", 0, 0)     # global scalars of this run 0
        pe = L.extract_compute("pe", 0, 0)
        ea = L.numpy.extract_compute("pea", 1, 1)[:nloc].copy()
    finally:
        L.close()
    np.testing.assert_allclose(rb, RHO0 * (1 + delta), rtol=1e-12)
    np.testing.assert_allclose(pf, tait(RHO0 * (1 + delta), pback), rtol=1e-9)
    return pv, pf[0], pe, ea, m


def lattice_factor(hdx):
    """P / p of a uniform simple cubic lattice: [sum_j (-r_ij W'_ij) / 3] / [dx^3 sum_j W_ij]^2
    (sums over the lattice, self term in the density sum; Wendland C2 in units of dx)."""
    g = np.arange(-5, 6)
    X, Y, Z = np.meshgrid(g, g, g)
    r = np.sqrt(X**2 + Y**2 + Z**2).ravel()
    q = r / hdx
    a = 21 / (16 * np.pi * hdx**3)
    inside = q < 2
    W = np.where(inside, a * (1 - q / 2) ** 4 * (2 * q + 1), 0.0)
    dW = np.where(inside, -5 * a * q * (1 - q / 2) ** 3 / hdx, 0.0)
    return (-r * dW).sum() / 3 / W.sum() ** 2


@pytest.mark.parametrize("hdx,tol", [(1.2, 0.05), (1.3, 0.04), (1.5, 0.006), (2.0, 0.002)])
def test_virial_pressure_of_a_compressed_fluid_at_rest(hdx, tol):
    """A periodic cubic lattice (10^3 particles, dx = 1 mm) at rest with rhobar = rho0 (1 +
    1e-3): compute pressure NULL virial equals the Tait pressure p = B [(rho/rho0)^7 - 1]
    (B = c0^2 rho0 / 7, here p = 100.30 Pa) up to the lattice error of the kernel.  With
    omega = m / rhobar = 1 / sum_j W_ij the pair virial of a uniform lattice is exactly
      P = p * [sum_j (-r_ij W'_ij) / 3] / [dx^3 sum_j W_ij]^2,
    1 in the continuum (int -r W' dV = 3).  The code gives this factor to 1e-9, and P / p - 1
    (the partition-of-unity error) is, measured: h = 1.2 dx: -4.8e-2, 1.3 dx: -3.9e-2,
    1.5 dx: -5.6e-3, 2.0 dx: -1.7e-3 (tolerances 5 %, 4 %, 0.6 %, 0.2 %).  Before the issue
    the pair tallied no virial: P = 0."""
    pv, p, *_ = _uniform(hdx, 1e-3)
    print(f"h/dx {hdx}: P_virial {pv:.9g}, Tait p {p:.9g}, P/p - 1 = {pv / p - 1:.3e}, "
          f"lattice factor - 1 = {lattice_factor(hdx) - 1:.3e}")
    assert p == pytest.approx(100.30, rel=1e-4)
    assert pv == pytest.approx(p * lattice_factor(hdx), rel=1e-9)
    assert pv == pytest.approx(p, rel=tol)


def test_virial_pressure_includes_the_background_pressure():
    """pback adds to every particle's pressure and so to the virial (h = 1.5 dx)."""
    pv, p, *_ = _uniform(1.5, 1e-3, pback=2000.0)
    assert p == pytest.approx(2100.30, rel=1e-5)
    assert pv == pytest.approx(p * lattice_factor(1.5), rel=1e-9)


@pytest.mark.parametrize("delta", [1e-3, -2e-3, 0.02])
def test_eos_energy_per_fluid_particle(delta):
    """Energy of the pair: E_i = m_i int_rho0^rho_i p / rho^2 drho (rho_i = rhobar_i / eps_i),
    the internal energy of the barotropic Tait fluid (pback included: its p dV work).  The
    code's closed form against Gauss-Legendre quadrature, per atom (compute pe/atom) and in
    total (compute pe), to 1e-10 (compression and expansion).  Before: 0."""
    pv, p, pe, ea, m = _uniform(1.5, delta, pback=500.0)
    e = m * tait_energy_per_mass(RHO0 * (1 + delta), 500.0)
    print("E per particle", ea[0], "quadrature", e)
    np.testing.assert_allclose(ea, e, rtol=1e-10)
    assert pe == pytest.approx(1000 * e, rel=1e-10)


# ------------------------------------------------------------------ stress/atom consistency
MOVING = r"""
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
fix cl all property/atom d2_clump 4 ghost yes
region box block 0 12e-3 0 12e-3 0 12e-3 units box
create_box 2 box
lattice sc 1.5e-3 origin 0.5 0.5 0.5
create_atoms 1 box
reset_atoms id sort yes
group fluid type 1
set type 1 diameter 0
set type 1 mass 3.5e-6
variable rx atom 2e-4*sin(id*12.9898)
variable ry atom 2e-4*sin(id*78.233)
variable rz atom 2e-4*sin(id*37.719)
displace_atoms fluid move v_rx v_ry v_rz
variable ux atom 0.02*sin(id*3.7)
variable uy atom 0.02*sin(id*5.1)
variable uz atom 0.02*sin(id*7.3)
velocity fluid set v_ux v_uy v_uz
create_atoms 2 single 3.1e-3 3.3e-3 4.0e-3 units box
create_atoms 2 single 8.2e-3 7.9e-3 6.1e-3 units box
create_atoms 2 single 5.0e-3 9.4e-3 9.2e-3 units box
group grains type 2
set_clump grains diameter 1.5e-3 overlap 0.6 axis random 77 material khalili2024.demsph grain
velocity grains set 0.05 -0.03 0.04
set type 2 omega 300 -200 100
pair_style sph/porous h 3e-3 rho0 1000 c0 5 mu 1e-3 pback 100
pair_coeff * * fluid solid
neighbor 3e-4 bin
fix drag grains sph/drag apply spheres mu 0.02
fix nf fluid nve
fix ng grains nve/clump
compute pv all pressure NULL virial
compute pfix all pressure NULL fix
compute s all stress/atom NULL virial
compute ssum all reduce sum c_s[1] c_s[2] c_s[3] c_s[4] c_s[5] c_s[6]
thermo_style custom step vol c_pv[1] c_pv[2] c_pv[3] c_pv[4] c_pv[5] c_pv[6] c_ssum[1] c_ssum[2] c_ssum[3] c_ssum[4] c_ssum[5] c_ssum[6] c_pfix[1] c_pfix[2] c_pfix[3] c_pfix[4]
thermo_modify format float %.17g
thermo 20
timestep 2e-5
run 100
"""


@pytest.mark.parametrize("nprocs", [1, 2])
def test_stress_atom_sums_to_the_global_virial(tmp_path, nprocs):
    """Fluid with random velocities (pressure + viscous pairs), three clumps moving and
    spinning through it (pressure on the grains, drag with apply spheres): at every thermo
    step the sum over atoms of compute stress/atom NULL virial equals -V times compute
    pressure NULL virial, all six components, to round-off (1e-10 of the largest component;
    measured ~1e-15), on 1 and 2 ranks (ghost halves of the drag's per-atom virial go back to
    their owners).  The drag's own virial (compute pressure NULL fix) is part of it and is
    not zero."""
    log = run_lmp(MOVING, tmp_path, nprocs)
    rows = [r for r in parse_thermo(log) if "c_ssum[1]" in r]
    assert len(rows) == 6
    worst = 0.0
    for r in rows:
        V = r["Volume"]
        pv = np.array([r[f"c_pv[{k}]"] for k in range(1, 7)])
        ss = np.array([r[f"c_ssum[{k}]"] for k in range(1, 7)])
        scale = np.abs(pv).max() * V
        worst = max(worst, np.abs(ss + pv * V).max() / scale)
        np.testing.assert_allclose(ss, -pv * V, rtol=0, atol=1e-10 * scale)
        assert abs(r["c_pfix[4]"]) > 0.0
    print(f"{nprocs} ranks: max |sum stress/atom + P V| / |P V| = {worst:.2e}; "
          f"P = {rows[-1]['c_pv[1]']:.6g}, P_fix = {rows[-1]['c_pfix[1]']:.6g}")
    assert pv[:3].mean() > 50.0          # pback = 100 Pa dominates the mean pressure


# ------------------------------------------------------------------ drag virial by hand
DRAG = r"""
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
region box block 0 10e-3 0 10e-3 0 10e-3 units box
create_box 2 box
lattice sc 1e-3 origin 0.5 0.5 0.5
create_atoms 1 box
reset_atoms id sort yes
group fluid type 1
set type 1 diameter 0
set type 1 mass 1e-6
create_atoms 2 single 3.13e-3 3.37e-3 4.21e-3 units box
create_atoms 2 single 7.22e-3 6.91e-3 6.05e-3 units box
create_atoms 2 single 5.48e-3 8.44e-3 1.26e-3 units box
group grains type 2
set type 2 diameter 0.8e-3
set type 2 density 2650
velocity grains set 0.03 -0.02 0.05
velocity fluid set -0.01 0.005 0.0
pair_style sph/porous h 1.5e-3 rho0 1000 c0 10 mu 1e-3 property none
pair_coeff * * fluid solid
fix drag grains sph/drag mu 0.01
{modify}
compute pfix all pressure NULL fix
thermo_style custom step vol c_pfix[1] c_pfix[2] c_pfix[3] c_pfix[4] c_pfix[5] c_pfix[6]
thermo_modify format float %.17g
run 0
write_dump all custom drag.dump id type x y z mass d_demsph_rhobar f_drag[1] f_drag[2] f_drag[3] modify sort id format float %.17g
"""


def _wendland(r, h):
    q = r / h
    return np.where(q < 2, 21 / (16 * np.pi * h**3) * (1 - q / 2) ** 4 * (2 * q + 1), 0.0)


def test_drag_virial_equals_the_sum_over_grain_fluid_pairs(tmp_path):
    """Three single-sphere grains off the fluid lattice, moving through a fluid that moves the
    other way (slip ~5 cm/s).  The fix's virial (compute pressure NULL fix, times V) equals
    sum_(k, j) (x_k - x_j) (x) phi_kj F_k, computed here from the dump: the Shepard weights
    phi_kj = (m_j / rhobar_j) W(x_k - x_j) / S_k with the Wendland C2 kernel (minimum image),
    F_k the drag on grain k (f_drag[1-3]).  Six components within 1e-10 of the largest.
    fix_modify drag virial no removes it."""
    log = run_lmp(DRAG.format(modify=""), tmp_path, 1)
    row = [r for r in parse_thermo(log) if "c_pfix[1]" in r][-1]
    V = row["Volume"]
    code = np.array([row[f"c_pfix[{k}]"] for k in range(1, 7)]) * V
    d = read_dump(tmp_path / "drag.dump")
    x = np.stack([d["x"], d["y"], d["z"]], axis=1)
    fl, gr = d["type"] == 1, d["type"] == 2
    box, h = 10e-3, 1.5e-3
    vir = np.zeros((3, 3))
    for k in np.flatnonzero(gr):
        dx = x[k] - x[fl]
        dx -= box * np.round(dx / box)
        wv = d["mass"][fl] / d["d_demsph_rhobar"][fl] * _wendland(np.linalg.norm(dx, axis=1), h)
        phi = wv / wv.sum()
        F = np.array([d["f_drag[1]"][k], d["f_drag[2]"][k], d["f_drag[3]"][k]])
        vir += np.einsum("j,ja,b->ab", phi, dx, F)
    mine = np.array([vir[0, 0], vir[1, 1], vir[2, 2], vir[0, 1], vir[0, 2], vir[1, 2]])
    scale = np.abs(mine).max()
    fscale = np.abs(d["f_drag[1]"][gr]).max() * h
    print("drag virial (code):", code, "\n  (by hand):", mine, "\n  |F| h:", fscale)
    assert scale > 1e-4 * fscale           # not a trivially symmetric arrangement (6e-4)
    np.testing.assert_allclose(code, mine, rtol=0, atol=1e-10 * scale)

    (tmp_path / "off").mkdir()
    log = run_lmp(DRAG.format(modify="fix_modify drag virial no"), tmp_path / "off", 1)
    row = [r for r in parse_thermo(log) if "c_pfix[1]" in r][-1]
    assert all(row[f"c_pfix[{k}]"] == 0.0 for k in range(1, 7))
