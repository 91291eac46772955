/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   Undrained servo law (stateless, unit-tested; fix servo/undrained, doc/fix_servo_undrained.rst).

   The mean pore pressure u of an undrained specimen is the Lagrange multiplier of its
   constant-volume condition.  Volume error, relative to the reference volume V0:
     e = (V - V_t) / V0,   V_t = V0 (1 - n (u - u0) / Kf)   (V_t = V0 for an incompressible fluid)
   The membrane loads the skeleton with sigma3 - u.  A quasi-static skeleton of bulk modulus
   K answers a step du of u with de = du (1/K + n/Kf) (more u: less effective stress, the
   skeleton swells; with a finite Kf the target shrinks as well).  Incremental PI law
   (incompressible fluid):
     du_n = -K [ alpha e_n + beta (e_n - e_{n-1}) ],   |du_n| <= dumax,
   (with a finite Kf the alpha term with Ke = 1/(1/K + n/Kf), see undrained_du)
   K the user's estimate kskel of the skeleton's bulk modulus; alpha is the integral gain (u
   is the integral: u_n = -K (alpha sum e + beta e_n)), beta the proportional one.  (With a
   finite Kf, e_{n-1} is the error after the update of u, see undrained_du.)  With r = K / K_true (the assumed stiffness over the true one: a skeleton
   softer than assumed answers more), the quasi-static loop (the plant answers
   fully within the step) is
     e_{n+1} = (1 - r alpha - r beta) e_n + r beta e_{n-1} + (drive of the step)
   whose characteristic polynomial z^2 - (1 - r alpha - r beta) z - r beta has its roots inside
   the unit circle (Jury) for
     r alpha > 0,   r (alpha + 2 beta) < 2,   r beta < 1.
   beta = 0, alpha = 1: the one-step deadbeat of a quasi-static plant; the limit alpha r < 2.
   A real specimen answers with the lag of its inertia: a volumetric mode of angular
   frequency w and damping ratio zeta (mass-spring-dashpot, plant G(s) = 1/(K (1 + 2 zeta s/w
   + s^2/w^2))) under the integral law alone (u' = -alpha Ke e / dt) is stable (Routh) for
     alpha < 2 zeta w dt
   i.e. far below the quasi-static limit when the mode spans many steps: the gain must be
   measured on the specimen (doc/fix_servo_undrained.rst gives the values used), and both
   limits are tested in tests/cpp/test_pure_functions.cpp.
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_UNDRAINED_H
#define LMP_DEMSPH_UNDRAINED_H

#include <cmath>

namespace LAMMPS_NS {
namespace DEMSPH {

  // target volume of the constant-mass condition: incompressible (kf <= 0) V0, else
  // V0 (1 - n (u - u0) / kf)
  inline double undrained_target_volume(double v0, double u, double u0, double porosity, double kf)
  {
    if (kf <= 0.0) return v0;
    return v0 * (1.0 - porosity * (u - u0) / kf);
  }

  // the step's increment of u from the volume error e of this step and eprev, the error of
  // the step before AFTER its update of u: e_{n-1} + (n/Kf) du_{n-1} (a finite Kf moves the
  // target with u at once).  So e - eprev is the skeleton's own change over the step, and
  // the proportional gain acts on it alone.  With eprev taken before the update, the
  // proportional term would also act on the target's instantaneous shift, a path of loop
  // gain K (n/Kf) 2 beta that diverges beyond 2 (measured: beta 100 with n K/Kf = 0.25
  // broke the membrane; tests/cpp/test_pure_functions.cpp shows both on a model plant).
  // The integral gain alpha acts with the full static stiffness of the loop,
  // Ke = 1/(1/K + n/Kf) (u also moves the target), so that alpha r < 2 stays the quasi-static
  // limit whatever Kf; the proportional gain beta with the skeleton's K alone.
  inline double undrained_du(double e, double eprev, double kskel, double alpha, double beta,
                             double dumax, double porosity = 0.0, double kf = 0.0)
  {
    const double ke = (kf > 0.0) ? 1.0 / (1.0 / kskel + porosity / kf) : kskel;
    double du = -(ke * alpha * e + kskel * beta * (e - eprev));
    if (dumax > 0.0) du = (du > dumax) ? dumax : ((du < -dumax) ? -dumax : du);
    return du;
  }

  // the error after the update of u: the target moved by -V0 (n/Kf) du
  inline double undrained_error_after(double e, double du, double porosity, double kf)
  {
    return (kf > 0.0) ? e + porosity * du / kf : e;
  }

  // the quasi-static stability region of the law (r = assumed / true stiffness)
  inline bool undrained_quasistatic_stable(double alpha, double beta, double r)
  {
    return r * alpha > 0.0 && r * (alpha + 2.0 * beta) < 2.0 && r * beta < 1.0;
  }

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
