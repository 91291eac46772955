"""Fluid at rest with pair sph/porous (issue 12): pure-fluid column and random grain beds.

The scenes are bench/sph_rest.py's (its docstring has the set-ups): fixed grains at random
positions (overlaps allowed) in the lower 30 mm of a 12 x 12 x 48 mm column, fluid dx = 2 mm,
h = 4 mm (2.6 D), c0 = 3 m/s, walls 2h thick with wall extrapolate, fluid masses and boundary
masses rho_f(z) dx^3 by set_sph saturate (eps rho_f / sigma), the style's defaults
(pback auto = B = rho0 c0^2/7, artificial viscosity alpha 1).
Reference: rho_f(z) is the hydrostatic Tait density with rho(H) = rho0,
rho^6 = rho0^6 + 6 rho0^7 g (H - z) / (7B) (bench/sph_rest.py: tait_rho).
Measured with the code of this commit (1 rank), see bench/RESULTS_sph_rest.md.
"""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import sph_rest  # noqa: E402


def test_pure_fluid_column_at_rest_for_one_second():
    """Pure water between walls 2h thick (wall extrapolate), dx = 2 mm, h = 2 dx, c0 = 10 m/s,
    defaults (pback auto = B = 14286 Pa, alpha 1), hydrostatic start, 1000 damped steps, then
    10000 free steps of 1e-4 s = 1.0 s.  At rest means the kinetic energy does not grow:
    max KE over the free second < 1e-12 J and max |v| < 1e-4 m/s (measured: KE below 1e-32 J,
    |v| below 1.2e-14 m/s; with pback rho0 c0^2/100 and alpha 0: KE 1e-15 to 1.2e-14 J; with
    pback B and alpha 0 it went unstable after 0.3 s, KE 3e-7 J)."""
    r = sph_rest.column(steps=10000, every=1000, dx=2e-3, c0=10.0, mu=1e-3, dt=1e-4)
    print("KE", r["ke"], "vmax", r["vmax"])
    assert r["time"][-1] == pytest.approx(1.0)
    assert max(r["ke"]) < 1e-12
    assert max(r["vmax"]) < 1e-4


BEDS = [(1, 0.45, False), (2, 0.38, False), (3, 0.55, True)]


@pytest.mark.parametrize("seed,eps,clumps", BEDS)
def test_random_bed_hydrostatic_gradient_and_slab_buoyancy(seed, eps, clumps):
    """Fluid over a random bed (spheres D = 1.5 mm, or 80 % clumps of D = 1.5 mm spheres) at
    nominal porosity eps, settled 600 damped steps, then averaged over 400 (still damped):
    - layer-averaged gradient -dp/dz = rho_f(z) g within 1 % in the bed interior (2h from the
      wall and from the bed surface) and in the pure fluid above (h from the surface and top);
    - the vertical pressure force on each 3 mm slab of grains, the slab touching the bottom
      wall included, within 5 % of Archimedes sum_k V_k rho_f(z_k) g, the total within 1 %.
    Measured (bed / fluid gradient, slabs, total), masses by set_sph saturate: seed 1 (0.45)
    1.0026 / 1.0012, 0.998-1.002, 1.0014; seed 2 (0.38) 1.0038 / 1.0013, 1.0007-1.0031, 1.0021;
    seed 3 (clumps, 0.55) 1.0024 / 1.0012, 0.999-1.002, 1.0010 (with the former in-script
    masses from the linearised Tait density: 1.0007 / 1.0005, 0.988-1.006, 0.9976; seed 2
    0.9953 / 1.0002, 0.990-1.007, 0.9969; seed 3 0.9986 / 1.0001, 0.987-1.005, 0.9971).  Before (mixture-volume form, Shepard pressure
    eps m / rhobar at the grains, sum_j m_j W_ij density; seed 1, pback 0): 0.987 / 0.991,
    0.976-1.008, 0.995, and the fluid moved at 1.3 mm/s rms under the damping
    (bench/RESULTS_sph_rest.md)."""
    r = sph_rest.bed(seed=seed, eps=eps, clumps=clumps, n1=600, n2=400, free=False)
    print({k: v for k, v in r.items() if k not in ("ke", "vmax")})
    assert r["eps_nominal"] == pytest.approx(eps, abs=0.01)
    assert r["slope_bed"] == pytest.approx(1.0, abs=0.01)
    assert r["slope_fluid"] == pytest.approx(1.0, abs=0.01)
    slabs = np.array(r["slabs"])
    assert len(slabs) == 10
    assert np.abs(slabs - 1).max() < 0.05, slabs
    assert r["total"] == pytest.approx(1.0, abs=0.01)


@pytest.mark.parametrize("seed,eps,clumps", BEDS)
def test_random_bed_kinetic_energy_decays_without_damping(seed, eps, clumps):
    """The beds above with the style's defaults (pback auto = B = rho0 c0^2/7, alpha 1): after
    600 damped steps, 2000 free steps (0.2 s).  At rest means the kinetic energy does not grow:
    at the end below its value 250 steps after the release, and never above 3 times that.
    Measured (KE at 250 -> end, J): see the print; seed 1: decays monotonically over 6000 steps
    (2.6e-15 at 500 -> 5.3e-18 at 5000, 7e-18 at 6000).  With the former rule (pback
    rho0 c0^2/100, no artificial viscosity): 4.7e-13 -> 8.0e-9 J in 2000 steps (exponential,
    e-fold about 100 steps, bench/RESULTS_sph_rest.md); with alpha 0.3 and that pback the
    growth came back after 3500 steps, with pback B and alpha 0.3 after 2500."""
    r = sph_rest.bed(seed=seed, eps=eps, clumps=clumps, n1=600, n2=2000)
    ke = r["ke"]
    print("KE", ke)
    assert ke[-1] < ke[1]
    assert max(ke[1:]) < 3 * ke[1]


def test_random_bed_in_a_cylinder_curved_wall():
    """The bed of the tests above inside a vertical cylinder of radius 8 mm (a staircase wall
    of boundary particles 2h thick, plates below and above: membrane-like), seed 1, porosity
    0.45, defaults (pback auto = B, alpha 1), 600 damped steps then 400 averaged (damped).
    Slabs within 5 %, the total and the grains within 1.5 D of the curved wall within 1 % of
    Archimedes, their radial force below 1 % of it, gradients within 1 %, kinetic energy not
    growing.  Measured: slabs 0.9947-1.0103, total 1.0023, wall shell 1.0025 (radial
    -0.0037), gradients 1.0021 / 1.0014, KE 1.2e-12 -> 4.3e-13 J.  With the former rule
    (pback rho0 c0^2/100, alpha 0): slabs 0.84-1.07, total 0.974, wall shell 0.959 (radial
    -0.075), KE 7e-10 -> 1.1e-7 J under the damping."""
    check_bed_in_a_cylinder(sph_rest.bed(seed=1, eps=0.45, n1=600, n2=400, free=False, R=8e-3))


def check_bed_in_a_cylinder(r, radial=0.01):
    """The bounds of the cylinder test (also tests/test_sph_wallsolid.py): slabs within 5 %,
    total and wall shell within 1 % of Archimedes, the wall shell's radial force below
    RADIAL of it, gradients within 1 %, kinetic energy not growing."""
    print({k: v for k, v in r.items() if k not in ("ke", "vmax", "vrms_layers")}, r["ke"])
    slabs = np.array(r["slabs"])
    assert np.abs(slabs - 1).max() < 0.05, slabs
    assert r["total"] == pytest.approx(1.0, abs=0.01)
    assert r["wall_shell"] == pytest.approx(1.0, abs=0.01)
    assert abs(r["wall_shell_radial"]) < radial
    assert r["slope_bed"] == pytest.approx(1.0, abs=0.01)
    assert r["slope_fluid"] == pytest.approx(1.0, abs=0.01)
    assert r["ke"][-1] < r["ke"][0]


def test_former_rule_drifts():
    """The drift that the defaults remove, kept as a check that the bench can see it: pback
    rho0 c0^2/100 (90 Pa) and alpha 0 on the seed-1 bed, 600 damped + 2000 free steps: the
    kinetic energy grows (measured 4.7e-13 J at 250 steps, 2.4e-11 at 1500, 8.0e-9 at 2000)."""
    r = sph_rest.bed(seed=1, eps=0.45, extra="pback 90 alpha 0", n1=600, n2=2000)
    print("KE", r["ke"])
    assert r["ke"][-1] > 100 * r["ke"][1]
