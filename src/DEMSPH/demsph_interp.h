/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   The one interpolation convention of the DEMSPH styles (stateless, unit-tested), shared
   by pair sph/porous (pressure force, buoyancy) and fix sph/drag (fluid velocity, porosity,
   drag and its reaction):

   * every SPH particle j (fluid or boundary) carries the volume V_j = m_j / rhobar_j; with
     the number-density summation of pair sph/porous (rhobar_j = m_j sum_i W_ji, Hu & Adams
     2006) that is V_j = 1 / sum_i W_ji whatever the masses, so sum_j V_j W(x - x_j) = 1 up
     to the particle disorder over fluid and boundary particles alone;
   * a grain point x_k sees the SPH particles within 2h with the weights V_j W_kj; Shepard
     weights phi_j = V_j W_kj / sum_j' V_j' W_kj' where a sum of one is needed (drag), so
     that a force F given to the grain is returned as -phi_j F (action-reaction exact);
   * the pressure gradient at an SPH particle is the kernel-gradient-corrected difference
     form (Randles & Libersky 1996; Bonet & Lok 1999):
         G_j = L_j^-1 sum_i V_i (p_i - p_j) grad_j W_ji,
         L_j = - sum_i V_i (x_j - x_i) (x) grad_j W_ji   (-> identity for a full support),
     exact for a linear field on any particle arrangement and however the support is cut,
     independent of a uniform pressure (background pressure, mean pore pressure).
     When L_j is singular (neighbours in a plane), the uncorrected sum is returned.
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_INTERP_H
#define LMP_DEMSPH_INTERP_H

#include <cmath>

namespace LAMMPS_NS {
namespace DEMSPH {

  // the volume an SPH particle carries in every sum (m / rhobar)
  inline double interp_volume(double m, double rhobar)
  {
    return (rhobar > 0.0) ? m / rhobar : 0.0;
  }

  // the factor 1 / A_k by which pair sph/porous (porosity normalized) spreads grain k's volume
  // over the fluid particles in its reach: A_k = sum_f V_f W_kf is the part of the grain's
  // kernel inside the fluid (1 in the bulk, about 1/2 for a grain at a plane wall; walls hold
  // no grain volume), so that the weights V_f W_kf / A_k sum to one.  A_k is kept at least
  // ASHARE_MIN = 0.25 (a quarter support: a grain in the edge of two walls; a grain with less
  // fluid around it, at the edge of the fluid, counts with a part of its volume instead of
  // loading it all onto a few particles); no fluid in reach: 0 (the grain is not counted)
  constexpr double ASHARE_MIN = 0.25;
  inline double grain_share(double a)
  {
    if (!(a > 0.0)) return 0.0;
    return 1.0 / ((a > ASHARE_MIN) ? a : ASHARE_MIN);
  }

  // wall image (pair sph/porous wall image): a boundary particle of lattice volume vref (its
  // d_demsph_bvol, set by set_sph ... boundary VOL; else m_b / rho0) stands for the fluid
  // continued into the wall, so in the fluid's number density it counts with the weight
  // s_b = vref <sigma>_b, the fluid's number density next to it (a Shepard average) over its
  // own lattice's 1 / vref (1 at rest): when the fluid next to a wall is compressed, its image
  // is compressed with it (fixed boundary particles, weight 1, leave the wall's part of a
  // kernel uncompressed).  vref must be the true lattice volume: a weight off by a factor
  // makes the fluid volumes 1 / sigma next to the wall too small or too large, which the
  // symmetric pressure force turns into a spurious force (doc/pair_sph_porous.rst).
  inline double wall_image_weight(double vref, double sigma_fluid)
  {
    return vref * sigma_fluid;
  }
  // and its solid fraction is the grains' next to it, 1 - <eps>_b, so that the porosity of the
  // fluid at the wall follows the packing's compaction
  inline double wall_image_solid(double eps_fluid)
  {
    return 1.0 - eps_fluid;
  }

  // background pressure of 'pback auto': the Tait stiffness B = rho0 c0^2 / 7, so that
  // p = B (rho / (eps rho0))^7 >= 0 for every density: SPH's tensile instability (Swegle et
  // al. 1995: negative pressure with the symmetric pressure force) cannot start, and the
  // pressure level is high enough against the porosity-gradient drift over random beds
  // (bench/RESULTS_sph_rest.md: rho0 c0^2 / 100 let the fluid over a random bed drift; B with
  // the default artificial viscosity alpha 1 holds it, a walled pure column and a curved wall
  // too).  Without alpha, B made a closed pure column unstable after 0.3 s (measured).
  inline double tensile_safe_pback(double rho0, double c0)
  {
    return rho0 * c0 * c0 / 7.0;
  }

  // accumulator of the corrected gradient; r = x_j - x_i, fdw = (1/r) dW/dr (grad_j W = r fdw)
  struct CorrectedGradient {
    double l[3][3] = {{0.0}};
    double b[3] = {0.0, 0.0, 0.0};

    void add(double vi, const double r[3], double fdw, double df)
    {
      for (int a = 0; a < 3; a++) {
        b[a] += vi * df * fdw * r[a];
        for (int c = 0; c < 3; c++) l[a][c] -= vi * fdw * r[a] * r[c];
      }
    }

    // G = L^-1 b; false (G = b, the plain difference form) if L is singular
    bool solve(double g[3]) const
    {
      const double det = l[0][0] * (l[1][1] * l[2][2] - l[1][2] * l[2][1]) -
          l[0][1] * (l[1][0] * l[2][2] - l[1][2] * l[2][0]) +
          l[0][2] * (l[1][0] * l[2][1] - l[1][1] * l[2][0]);
      const double scale = l[0][0] * l[1][1] * l[2][2];
      if (!(scale > 0.0) || !(std::fabs(det) > 1.0e-6 * scale)) {
        g[0] = b[0], g[1] = b[1], g[2] = b[2];
        return false;
      }
      double inv[3][3];
      inv[0][0] = (l[1][1] * l[2][2] - l[1][2] * l[2][1]) / det;
      inv[0][1] = (l[0][2] * l[2][1] - l[0][1] * l[2][2]) / det;
      inv[0][2] = (l[0][1] * l[1][2] - l[0][2] * l[1][1]) / det;
      inv[1][0] = (l[1][2] * l[2][0] - l[1][0] * l[2][2]) / det;
      inv[1][1] = (l[0][0] * l[2][2] - l[0][2] * l[2][0]) / det;
      inv[1][2] = (l[0][2] * l[1][0] - l[0][0] * l[1][2]) / det;
      inv[2][0] = (l[1][0] * l[2][1] - l[1][1] * l[2][0]) / det;
      inv[2][1] = (l[0][1] * l[2][0] - l[0][0] * l[2][1]) / det;
      inv[2][2] = (l[0][0] * l[1][1] - l[0][1] * l[1][0]) / det;
      for (int a = 0; a < 3; a++) g[a] = inv[a][0] * b[0] + inv[a][1] * b[1] + inv[a][2] * b[2];
      return true;
    }
  };

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
