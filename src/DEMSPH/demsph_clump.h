/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   Geometry of a two-sphere clump: stateless functions (unit-tested).

   A clump is the union of two equal spheres of radius R whose centres sit at
   x +/- a e (a = l/2, l = centre distance, e = unit axis). A single sphere is a = 0.
   With r(z)^2 = R^2 - (|z| - a)^2 the radius of the union's cross section at
   height z along e (|z| <= a + R), integrating discs gives (rho = 1):
     V    = 2 pi (2/3 R^3 + R^2 a - a^3/3)
     I_ax = pi (8/15 R^5 + R^4 a - 2/3 R^2 a^3 + a^5/5)          (about e)
     I_pp = I_ax/2 + 2 pi Int_{-a}^{R} (R^2 - u^2)(u + a)^2 du   (about a line
            through the centre perpendicular to e)
   V agrees with 2 (4/3) pi R^3 - (pi/12)(4R + l)(2R - l)^2 (doc/model.rst, section 1).
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_CLUMP_H
#define LMP_DEMSPH_CLUMP_H

#include <cmath>

namespace LAMMPS_NS {
namespace DEMSPH {

  static constexpr double PI = 3.14159265358979323846;

  // union volume of two spheres of radius R with centres at +/- a (0 <= a <= R)
  inline double clump_volume(double R, double a)
  {
    return 2.0 * PI * (2.0 / 3.0 * R * R * R + R * R * a - a * a * a / 3.0);
  }

  // solid volume of a grain atom from its bounding radius and half centre distance a
  // (a = 0: a single sphere; clump_volume(R, 0) = 4/3 pi R^3)
  inline double grain_volume(double bounding_radius, double a)
  {
    return clump_volume(bounding_radius - a, a);
  }

  // principal moments of inertia per unit density: about the axis (iax) and about a
  // perpendicular axis through the centre (iperp)
  inline void clump_inertia_density(double R, double a, double &iax, double &iperp)
  {
    const double R2 = R * R, R4 = R2 * R2, a2 = a * a, a3 = a2 * a;
    iax = PI * (8.0 / 15.0 * R4 * R + R4 * a - 2.0 / 3.0 * R2 * a3 + a3 * a2 / 5.0);
    // J = Int_{-a}^{R} (R^2 - u^2)(u + a)^2 du, expanded and integrated term by term
    auto prim = [&](double u) {
      const double u2 = u * u, u3 = u2 * u;
      return R2 * (u3 / 3.0 + a * u2 + a2 * u) - (u3 * u2 / 5.0 + a * u2 * u2 / 2.0 + a2 * u3 / 3.0);
    };
    const double J = prim(R) - prim(-a);
    iperp = 0.5 * iax + 2.0 * PI * J;
  }

  // principal inertia per unit mass (I / m), so that I = m * value for any density
  inline void clump_inertia_per_mass(double R, double a, double &jax, double &jperp)
  {
    double iax, iperp;
    clump_inertia_density(R, a, iax, iperp);
    const double v = clump_volume(R, a);
    jax = iax / v;
    jperp = iperp / v;
  }

  // mobility of a contact point of a clump (bounding radius r, half length a, mass m): a
  // force F there accelerates the point by F w, through translation (1/m) and rotation (the
  // larger of r^2/I_perp and (r - a)^2/I_axis); 3.5/m for a sphere (a = 0).  Its Cundall
  // damping alpha (fix nve/clump damp) multiplies it by (1 + alpha) (damped_step_factor).
  // The stable-step guards of pair granular/clump and fix wall/clump use it.
  inline double contact_mobility(double m, double r, double a, double alpha)
  {
    double ja, jp;
    clump_inertia_per_mass(r - a, a, ja, jp);
    const double rot = (r * r / jp > (r - a) * (r - a) / ja) ? r * r / jp : (r - a) * (r - a) / ja;
    return (1.0 + rot) / m * (1.0 + alpha);
  }

  // bounding radius of the clump about its centre
  inline double clump_bounding_radius(double R, double a) { return R + a; }

  // half centre distance for sphere diameter D and overlap ratio ov: l = (1 - ov) D
  inline double clump_half_length(double D, double ov) { return 0.5 * (1.0 - ov) * D; }

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
