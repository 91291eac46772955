"""Validation of pair sph/porous against analytic solutions (pure fluid).

Measurements behind the tolerances (dx = 1 mm, h = 2 dx, c0 = 10 m/s, 4x4 lateral cells):
- hydrostatic column, masses set to the hydrostatic Tait density, walls 4h thick:
  static residual |a_z| <= 0.0021 g; after 2000 steps dp/dz = -1.0014 rho_f g (interior).
  NOTE walls only 2h thick give a_z ~ -134 m/s^2 on the first fluid layer: the outer
  boundary particles have a truncated kernel sum (rhobar ~ 690) and a large negative p.
- Poiseuille (mu = 0.5, F = 2 m/s^2, gap 10 mm, from rest, 0.1 s): curvature gives
  nu_eff / nu = 1.010; the no-slip plane sits 0.65 dx behind the nominal wall (first order).
"""
import numpy as np
import pytest
from conftest import run_lmp, read_dump

G = 9.81

BOX = """
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
variable dx equal 1e-3
variable L equal 4e-3
variable H equal {H}
variable wall equal 8.1e-3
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
set group all mass 1e-6
group fluid type 1
"""

HYDRO = BOX + """
variable B equal 100*1000/7
# superficial mass from the hydrostatic Tait density, continued into both walls
variable mh atom 1e-6*(1+1000*9.81*(v_H-z)/v_B)^(1/7)
set group all mass v_mh
pair_style sph/porous h 2e-3 rho0 1000 c0 10 mu 0.05 pback 2000
pair_coeff * * fluid boundary
neighbor 3e-4 bin
fix g fluid gravity 9.81 vector 0 0 -1
fix nve fluid nve
fix damp fluid viscous 1e-4
timestep 1e-5
run {n}
write_dump all custom final.dump id type z vz fz mass d_demsph_pf d_demsph_rhobar d_demsph_eps modify sort id format float %.14g
"""


def _hydro(tmp_path, n):
    run_lmp(HYDRO.format(H=20e-3, n=n), tmp_path)
    d = read_dump(tmp_path / "final.dump")
    return {k: v[d["type"] == 1] for k, v in d.items()}


def test_hydrostatic_static_balance(tmp_path):
    """Hydrostatic Tait state: SPH pressure force balances gravity, |a_z| < 1 % g (measured 0.21 %)."""
    d = _hydro(tmp_path, 0)
    az = d["fz"] / d["mass"]          # includes gravity: zero in equilibrium
    assert np.abs(az).max() < 0.01 * G


def test_hydrostatic_gradient_after_settling(tmp_path):
    """dp/dz = -rho_f g in the interior (2h from walls) within 1 % (measured 0.14 %)."""
    d = _hydro(tmp_path, 2000)
    z, p = d["z"], d["d_demsph_pf"]
    sel = (z > 4e-3) & (z < 16e-3)
    slope = np.polyfit(z[sel], p[sel], 1)[0]
    rho_f = np.mean(d["d_demsph_rhobar"][sel] / d["d_demsph_eps"][sel])
    assert abs(-slope / (rho_f * G) - 1) < 0.01
    assert np.abs(d["vz"]).max() < 1e-3


POIS = BOX + """
pair_style sph/porous h 2e-3 rho0 1000 c0 10 mu 0.5 pback 2000 alpha 0
pair_coeff * * fluid boundary
neighbor 3e-4 bin
fix g fluid gravity 2.0 vector 1 0 0
fix nve fluid nve
timestep 1e-5
run 10000
write_dump all custom final.dump id type z vx modify sort id format float %.14g
"""


def test_poiseuille_viscosity_and_wall_offset(tmp_path):
    """u(z) = F (z+d)(H+d-z) / (2 nu), nu = mu/rho0: fitted nu within 5 % (measured 1.0 %);
    the fixed boundary particles put the no-slip plane d = 0.65 dx outside the nominal
    wall (first-order wall error, measured 0.65/0.72/0.72 dx at dx = 1/0.67/0.5 mm)."""
    H, F, nu, dx = 10e-3, 2.0, 0.5 / 1000, 1e-3
    run_lmp(POIS.format(H=H), tmp_path)
    d = read_dump(tmp_path / "final.dump")
    fl = d["type"] == 1
    A = np.polyfit(d["z"][fl], d["vx"][fl], 2)
    nu_eff = F / (2 * -A[0])
    assert abs(nu_eff / nu - 1) < 0.05
    zeros = np.sort(np.roots(A).real)
    assert 0.4 * dx < -zeros[0] < 0.9 * dx
    assert 0.4 * dx < zeros[1] - H < 0.9 * dx


GRAIN_COLUMN = r"""
units si
atom_style sphere
atom_modify map array
boundary p p f
comm_modify vel yes
variable dx equal 2e-3
variable hh equal 4e-3
variable L equal 12e-3
variable H equal 48e-3
variable s equal 1.5e-3
variable D equal 1.5245e-3
variable wall equal 4*${hh}+0.1e-3
region box block 0 ${L} 0 ${L} $(-v_wall-0.5e-3) $(v_H+v_wall+0.5e-3) units box
create_box 3 box
lattice sc ${dx} origin 0.5 0.5 0.5
region fl block 0 ${L} 0 ${L} 0 ${H} units box
region wb block 0 ${L} 0 ${L} $(-v_wall) 0 units box
region wt block 0 ${L} 0 ${L} ${H} $(v_H+v_wall) units box
create_atoms 1 region fl
create_atoms 2 region wb
create_atoms 2 region wt
set group all diameter 1e-4
lattice sc ${s} origin 0.5 0.5 0.5
region gr block 0 ${L} 0 ${L} ${hh} $(v_H-v_hh) units box
create_atoms 3 region gr
set type 3 diameter ${D}
group fluid type 1
group grains type 3
variable B equal 9*1000/7
set group all mass $(1000*v_dx^3)
set type 3 density 2650
pair_style sph/porous h ${hh} rho0 1000 c0 3 mu 0.05 pback 0 property none
pair_coeff * * fluid boundary solid
neighbor $(0.2*v_dx) bin
compute p all pair sph/porous
run 0
variable rh atom 1000*(1+1000*9.81*(v_H-z)/v_B)^(1/7)
variable mg atom mass*d_demsph_eps*v_rh/(d_demsph_rhobar+(type==3))
label it
variable k loop 12
set type 1 mass v_mg
set type 2 mass v_mg
run 0
next k
jump SELF it
fix g fluid gravity 9.81 vector 0 0 -1
fix nve fluid nve
fix damp fluid viscous 1.6e-3
compute gf grains reduce sum fz
thermo_style custom step c_gf
thermo_modify format float %.10g
thermo 100
timestep 1e-4
run 1200
write_dump all custom grains.dump id type z fz d_demsph_pf d_demsph_rhobar d_demsph_eps modify sort id format float %.14g
"""


def _tait_hydrostatic_density(z, H=0.048, rho0=1000.0, c0=3.0):
    """Intrinsic density of a Tait fluid at rest (p = B((rho/rho0)^7 - 1), B = c0^2 rho0/7)
    with rho(H) = rho0: dp = rho g dz with dp = 7B rho^6/rho0^7 drho integrates to
    rho^6 = rho0^6 + 6 rho0^7 g (H - z) / (7 B)."""
    B = c0 * c0 * rho0 / 7.0
    return (rho0**6 + 6.0 * rho0**7 * G * (H - z) / (7.0 * B)) ** (1.0 / 6.0)


def test_hydrostatic_with_fixed_grains_and_archimedes(tmp_path):
    """Fixed grains (D = 1.5245 mm on a 1.5 mm simple cubic lattice: eps = 1 - (pi/6)(D/s)^3
    = 0.450) in a closed column, h = 4 mm = 2.6 D (the paper's h/D), dx = 2 mm, c0 = 3 m/s,
    fluid masses iterated so that rhobar/eps is the hydrostatic Tait density.
    Eq. 12 and Archimedes (doc/model.rst, sections 2 and 6): dp/dz = -rho_f(z) g (eq. 29 taken
    literally would give eps rho_f g = 0.45 rho_f g), and the vertical pressure force on the
    grains is sum_k V_k rho_f(z_k) g, rho_f(z) the compressed Tait density (it rises by 4.6 %
    over the 48 mm column at c0 = 3 m/s).  Measured (2 ranks, 1200 steps, 24 s): eps 0.4503;
    layer-averaged slope 0.9972-1.0013 rho_f g over three windows; grain force 1.0009-1.0016
    of sum V rho_f(z) g from step 600 on.  With the grains' share of the mixture force and
    number-density summation (issue 12; tolerances unchanged): slope 0.9997-1.0033, grain
    force 0.9997-1.0006 (15 s: no grain-grain pairs in the list).
    With h = D (an earlier version, h = 2 mm) the pressure carries a pattern locked to the
    grain lattice and the layer slope scattered 0.94-1.07 with the fit window."""
    from conftest import parse_thermo
    log = run_lmp(GRAIN_COLUMN, tmp_path, 2)
    rows = [r for r in parse_thermo(log) if "c_gf" in r and r["Step"] >= 600]
    assert len(rows) >= 6
    d = read_dump(tmp_path / "grains.dump")
    gr = d["type"] == 3
    V = np.pi / 6 * 1.5245e-3**3
    arch = (V * G * _tait_hydrostatic_density(d["z"][gr])).sum()
    ratio = np.array([r["c_gf"] for r in rows]) / arch
    print("grain force / sum V rho_f(z) g:", ratio)
    assert np.abs(ratio - 1).max() < 0.02                 # the 2 %, at every output
    fl = d["type"] == 1
    z, p = d["z"][fl], d["d_demsph_pf"][fl]
    interior = (z > 0.012) & (z < 0.036)
    eps = d["d_demsph_eps"][fl][interior]
    assert eps.mean() == pytest.approx(0.450, abs=0.0045)  # the lattice's porosity within 1 %
    for lo, hi in [(0.008, 0.040), (0.012, 0.036), (0.0, 0.048)]:
        edges = np.arange(lo, hi + 1e-9, 0.003)
        zc = np.array([z[(z >= a) & (z < b)].mean() for a, b in zip(edges[:-1], edges[1:])])
        pc = np.array([p[(z >= a) & (z < b)].mean() for a, b in zip(edges[:-1], edges[1:])])
        slope = -np.polyfit(zc, pc, 1)[0] / (_tait_hydrostatic_density(0.5 * (lo + hi)) * G)
        print("window", lo, hi, "slope / (rho_f g):", slope)
        assert slope == pytest.approx(1.0, abs=0.02)
        assert abs(slope - 0.45) > 0.4  # clearly not the eps rho_f g of eq. 29


def test_poiseuille_error_decreases_with_resolution():
    """Poiseuille flow at dx = 1, 0.667, 0.5 mm (h = 2 dx, 0.05 s from the analytic profile,
    bench/sph_convergence.py's case): the rms error against u = F z (H - z) / (2 nu) must fall
    at every refinement, at first order at least (the no-slip plane of fixed wall particles
    sits about 0.7 dx behind the wall).  Measured at 0.05 s: 0.245, 0.168, 0.129 (order 0.93);
    at 0.1 s (bench): 0.282, 0.188, 0.142 (order 0.99)."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    import sph_convergence as sc
    errs = []
    for dx in (1.0e-3, 0.667e-3, 0.5e-3):
        F, mu, H = 2.0, 0.5, 10e-3
        nu = mu / 1000.0
        d, _, _, _ = sc.case(sc.POIS, dx, H, 0.05, F=F, mu=mu, nu=nu)
        f = d["type"] == 1
        z, u = d["z"][f], d["vx"][f]
        ua = F * z * (H - z) / (2 * nu)
        errs.append(np.sqrt(np.mean((u - ua) ** 2)) / (F * H * H / (8 * nu)))
    print("Poiseuille rms errors:", errs)
    assert errs[0] > errs[1] > errs[2]
    order = np.polyfit(np.log([1.0, 0.667, 0.5]), np.log(errs), 1)[0]
    assert order > 0.8


def _hydro_walls(tmp_path, wall, extra, n=2000):
    inp = HYDRO.format(H=20e-3, n=n).replace("variable wall equal 8.1e-3", f"variable wall equal {wall}")
    inp = inp.replace("pback 2000", "pback 2000 " + extra)
    run_lmp(inp, tmp_path)
    d = read_dump(tmp_path / "final.dump")
    return {k: v[d["type"] == 1] for k, v in d.items()}


def test_extrapolated_wall_pressure_holds_with_walls_2h_thick(tmp_path):
    """wall extrapolate (Adami, Hu & Adams 2012: p_w = [sum_f p_f W + g . sum_f rho_f
    (x_w - x_f) W] / sum_f W) needs walls only as thick as the fluid's support, 2h: the
    hydrostatic column with 2h walls stays at rest with dp/dz = -rho_f g.  Measured after
    2000 steps: slope 1.0009 rho_f g, max |a_z| < 1e-3 g, max |v_z| 1.3e-6 m/s.  Control:
    the same walls with summation density (the default) pull the first fluid layers
    (max |a_z| = 0.58 g, |v_z| up to 2.8e-3 m/s), which is why that mode needs 4h walls."""
    (tmp_path / "x").mkdir()
    (tmp_path / "s").mkdir()
    d = _hydro_walls(tmp_path / "x", "4.1e-3", "wall extrapolate gravity 0 0 -9.81")
    z, p = d["z"], d["d_demsph_pf"]
    sel = (z > 0.004) & (z < 0.016)
    rho_f = np.mean(d["d_demsph_rhobar"][sel] / d["d_demsph_eps"][sel])
    slope = -np.polyfit(z[sel], p[sel], 1)[0] / (rho_f * G)
    az = np.abs(d["fz"] / d["mass"]).max()
    print("extrapolate: slope", slope, "max|az|/g", az / G, "max|vz|", np.abs(d["vz"]).max())
    assert slope == pytest.approx(1.0, abs=0.01)
    assert az < 0.01 * G
    assert np.abs(d["vz"]).max() < 1e-4
    # control without the artificial viscosity (alpha 0), which damps the thin wall's pull
    c = _hydro_walls(tmp_path / "s", "4.1e-3", "alpha 0")
    assert np.abs(c["fz"] / c["mass"]).max() > 0.1 * G     # the control does see the thin wall


@pytest.mark.parametrize("extra,msg", [("wall thin", "wall thin"), ("gravity 0 0", "gravity needs gx gy gz")])
def test_wall_keywords_bad_input(tmp_path, extra, msg):
    inp = HYDRO.format(H=20e-3, n=0).replace("pback 2000", "pback 2000 " + extra)
    with pytest.raises(RuntimeError) as exc:
        run_lmp(inp, tmp_path)
    assert "ERROR" in str(exc.value) and msg in str(exc.value)
