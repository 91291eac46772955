/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   Linear contact law with incremental tangential spring and Coulomb slip
   (Khalili et al. 2024, eqs. 1-5; Cundall & Strack 1979). Stateless, header-only,
   shared by pair granular/clump and the wall/membrane styles; unit-tested directly.
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_CONTACT_H
#define LMP_DEMSPH_CONTACT_H

#include <cmath>

namespace LAMMPS_NS {
namespace DEMSPH {

  // coefficients of one contact type: stiffnesses (force/length), friction coefficient,
  // critical damping ratios of the normal and tangential dashpots (dimensionless)
  struct ContactCoeffs {
    double kn, kt, mu, zn, zt;
  };

  struct ContactResult {
    double f[3];     // force on body i (the body n points to)
    double fn;       // signed normal force magnitude (positive = repulsive)
    double ft;       // tangential force magnitude
    double energy;   // elastic energy stored in the springs, 1/2 kn d^2 + 1/2 kt |s|^2
    int slip;        // 1 if the Coulomb cap acted
  };

  // Linear spring-dashpot contact with an incremental tangential spring.
  //   n      unit normal pointing from body j to body i
  //   delta  overlap (> 0)
  //   vrel   velocity of i relative to j at the contact point
  //   meff   effective mass m_i m_j / (m_i + m_j) (for the dashpots)
  //   dt     time step; s[3] tangential spring displacement (global frame, history)
  //   update 0: s is the spring already updated this step (single()): used as is, not modified
  //   want_energy 0: r.energy and r.ft are not computed (saves a sqrt in the force loop)
  // Normal: Fn = kn delta - cn vn, cn = 2 zn sqrt(meff kn); tangential: s is rotated
  // into the current tangent plane (magnitude kept), incremented by vt dt, then
  // Ft = -kt s - ct vt, ct = 2 zt sqrt(meff kt), capped at mu |Fn| with s rescaled so that
  // -kt s - ct vt equals the capped force (the stored spring then holds the slip state).
  inline void linear_contact(const double n[3], double delta, const double vrel[3], double meff,
                             double dt, const ContactCoeffs &c, double s[3], int update,
                             int want_energy, ContactResult &r)
  {
    const double vn = vrel[0] * n[0] + vrel[1] * n[1] + vrel[2] * n[2];
    const double vt[3] = {vrel[0] - vn * n[0], vrel[1] - vn * n[1], vrel[2] - vn * n[2]};
    const double cn = (c.zn > 0.0) ? 2.0 * c.zn * std::sqrt(meff * c.kn) : 0.0;
    const double ct = (c.zt > 0.0) ? 2.0 * c.zt * std::sqrt(meff * c.kt) : 0.0;
    const double fn = c.kn * delta - cn * vn;

    double sh[3] = {s[0], s[1], s[2]};
    if (update) {
      // rotate the spring into the current tangent plane, keeping its length
      const double sn = sh[0] * n[0] + sh[1] * n[1] + sh[2] * n[2];
      if (sn != 0.0) {
        const double mag0 = sh[0] * sh[0] + sh[1] * sh[1] + sh[2] * sh[2];
        sh[0] -= sn * n[0];
        sh[1] -= sn * n[1];
        sh[2] -= sn * n[2];
        const double mag1 = sh[0] * sh[0] + sh[1] * sh[1] + sh[2] * sh[2];
        if (mag1 > 0.0) {
          // sqrt(mag0 / mag1) = (1 - q)^(-1/2), q = sn^2 / mag0; the contact plane turns by a
          // tiny angle per step, so a 4-term series (error < q^5 < 1e-20) avoids the sqrt
          const double q = sn * sn / mag0;
          const double scale = (q < 1.0e-4)
              ? 1.0 + q * (0.5 + q * (0.375 + q * (0.3125 + q * 0.2734375)))
              : std::sqrt(mag0 / mag1);
          sh[0] *= scale;
          sh[1] *= scale;
          sh[2] *= scale;
        }
      }
      sh[0] += vt[0] * dt;
      sh[1] += vt[1] * dt;
      sh[2] += vt[2] * dt;
    }

    double ft[3] = {-c.kt * sh[0] - ct * vt[0], -c.kt * sh[1] - ct * vt[1],
                    -c.kt * sh[2] - ct * vt[2]};
    const double ft2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
    const double fcrit = c.mu * std::fabs(fn);
    r.slip = 0;
    r.ft = 0.0;
    if (ft2 > fcrit * fcrit) {
      r.slip = 1;
      const double scale = fcrit / std::sqrt(ft2);
      ft[0] *= scale;
      ft[1] *= scale;
      ft[2] *= scale;
      r.ft = fcrit;
      if (c.kt > 0.0) {
        sh[0] = -(ft[0] + ct * vt[0]) / c.kt;
        sh[1] = -(ft[1] + ct * vt[1]) / c.kt;
        sh[2] = -(ft[2] + ct * vt[2]) / c.kt;
      }
    } else if (want_energy)
      r.ft = std::sqrt(ft2);
    if (update) {
      s[0] = sh[0];
      s[1] = sh[1];
      s[2] = sh[2];
    }
    r.f[0] = fn * n[0] + ft[0];
    r.f[1] = fn * n[1] + ft[1];
    r.f[2] = fn * n[2] + ft[2];
    r.fn = fn;
    r.energy = want_energy
        ? 0.5 * c.kn * delta * delta + 0.5 * c.kt * (sh[0] * sh[0] + sh[1] * sh[1] + sh[2] * sh[2])
        : 0.0;
  }

  // coefficients of an unlike pair from the per-type ones: each type's stiffness k_I is the
  // contact stiffness of an I-I contact, i.e. two equal springs 2 k_I in series; an I-J
  // contact puts 2 k_I and 2 k_J in series: k_IJ = 2 k_I k_J / (k_I + k_J) (k_IJ = k for
  // equal stiffnesses). Friction: the smaller one (PFC convention); damping ratios:
  // geometric mean.
  inline double mix_series(double ki, double kj)
  {
    return (ki + kj > 0.0) ? 2.0 * ki * kj / (ki + kj) : 0.0;
  }
  inline ContactCoeffs mix_coeffs(const ContactCoeffs &a, const ContactCoeffs &b)
  {
    ContactCoeffs m;
    m.kn = mix_series(a.kn, b.kn);
    m.kt = mix_series(a.kt, b.kt);
    m.mu = (a.mu < b.mu) ? a.mu : b.mu;
    m.zn = std::sqrt(a.zn * b.zn);
    m.zt = std::sqrt(a.zt * b.zt);
    return m;
  }

  // Cundall local non-viscous damping of one component: F - alpha |F| sign(v)
  inline double local_damping(double f, double v, double alpha)
  {
    // sign(v) |F| as copysign, masked to 0 for v == 0 by a multiplication (branch-free: the
    // sign of v is random, a branch mispredicts); f - d * 0.0 = f exactly
    const double d = alpha * std::copysign(std::fabs(f), v);
    return f - d * (double) (v != 0.0);
  }

  // Stable time step of velocity Verlet with Cundall local damping alpha on a spring of
  // angular frequency omega: omega dt < 2 / sqrt(1 + alpha).  The damped force is
  // F (1 - alpha) when the body accelerates and F (1 + alpha) when it decelerates; in the
  // highest (period-2-step) mode every kick decelerates, so the map sees the stiffness
  // (1 + alpha) k.  Measured on the 1-DOF map (tests/cpp): the threshold is 1.5339 for
  // alpha 0.7 (2/sqrt(1.7) = 1.5339), 1.7541 for 0.3; beyond it the oscillation grows
  // (the undamped limit is omega dt < 2).  Near the limit a damped packing does not blow
  // up but jitters, which stiffens its shear response (bench/RESULTS_dt_sweep.md).
  inline double damped_step_factor(double alpha) { return 1.0 / std::sqrt(1.0 + alpha); }

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
