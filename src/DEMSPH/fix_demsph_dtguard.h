/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix DEMSPH/DTGUARD (internal, ID DEMSPH_DTGUARD): the one place where the stable
   time-step limits of all DEMSPH styles are compared with the time step (demsph_dtguard.h).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(DEMSPH/DTGUARD,FixDEMSPHDtGuard);
// clang-format on
#else

#ifndef LMP_FIX_DEMSPH_DTGUARD_H
#define LMP_FIX_DEMSPH_DTGUARD_H

#include "fix.h"

#include <string>

namespace LAMMPS_NS {

class FixDEMSPHDtGuard : public Fix {
 public:
  FixDEMSPHDtGuard(class LAMMPS *, int, char **);
  int setmask() override;
  void setup(int) override;
  double compute_scalar() override;

 protected:
  std::string last_report;
  double binding;
  void check();
};

}    // namespace LAMMPS_NS

#endif
#endif
