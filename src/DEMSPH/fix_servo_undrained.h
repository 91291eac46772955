/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix servo/undrained: the mean pore pressure u of an undrained triaxial specimen from its
   constant-volume (constant fluid mass) condition, read from compute triaxial; the membrane
   reads sigma3 - u through a variable (doc/fix_servo_undrained.rst).  Law: demsph_undrained.h.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(servo/undrained,FixServoUndrained);
// clang-format on
#else

#ifndef LMP_FIX_SERVO_UNDRAINED_H
#define LMP_FIX_SERVO_UNDRAINED_H

#include "fix.h"

#include <string>

namespace LAMMPS_NS {

class FixServoUndrained : public Fix {
 public:
  static constexpr int NOUT = 12;    // doc/fix_servo_undrained.rst, output table
  FixServoUndrained(class LAMMPS *, int, char **);
  ~FixServoUndrained() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  int modify_param(int, char **) override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  double memory_usage() override;

 protected:
  std::string tx_id;
  class ComputeTriaxial *tx;
  double sigma3;            // cell pressure of the step (number or variable)
  char *s3var;
  int s3ivar;
  double kskel, alpha, beta, kf, dumax;
  int field;                // per-atom pore pressure field requested
  int have_fluid;           // a pair sph/porous with fluid particles is there
  // state (restart): u, volume error of the step before, reference volume and height, u at
  // the reference
  double u, eprev, v0, h0, u0;
  int ref_set;
  // of the step
  double volume, height, porosity, verr, pmean;
  double evmax;             // largest |eps_v| since the reference (restart: kept)
  // the pair's per-atom fields
  const int *role;
  int idx_rho, idx_p;
  const double *neval;      // the pair's count of full evaluations: <p> changes only with it
  double pmean_neval;       // the count at which pmean was reduced (-1: never)
  bigint pmean_natoms;
  double *pfield;
  int nmax;

  double cell_pressure();
  void take_reference();
  void measure();
  void pore_field();
};

}    // namespace LAMMPS_NS

#endif
#endif
