/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix sph/open: a pressure-prescribed open (outflow) boundary of the SPH pore fluid of
   pair sph/porous: a buffer layer beyond a plane where the pressure is the back pressure,
   particles leaving the buffer are deleted and their mass counted (doc/fix_sph_open.rst).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(sph/open,FixSPHOpen);
// clang-format on
#else

#ifndef LMP_FIX_SPH_OPEN_H
#define LMP_FIX_SPH_OPEN_H

#include "fix.h"

namespace LAMMPS_NS {

class FixSPHOpen : public Fix {
 public:
  FixSPHOpen(class LAMMPS *, int, char **);
  void post_constructor() override;
  int setmask() override;
  void init() override;
  void setup_pre_force(int) override;
  void pre_force(int) override;
  void setup(int) override;
  void post_force(int) override;
  void pre_exchange() override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  // signed distance of a point beyond the plane (> 0: outside, in the buffer's half-space)
  double outside(const double *x) const { return sign * (x[dim] - pos); }

 protected:
  int dim;            // 0, 1, 2: the plane is normal to x, y or z
  double pos;         // its position
  int sign;           // +1: the buffer (outside) is above pos, -1: below
  double pset;        // prescribed pressure in the buffer
  double thick;       // buffer thickness (< 0: 2h of the pair)
  double thick_used;
  double layer;       // thickness of the fluid layer whose mean velocity the buffer takes
  int velmode;        // VEL_EXTRAPOLATE (layer mean), VEL_LINEAR (layer line), VEL_FREE (own)
  int every;          // force a reneighbouring (deletion) at least every N steps (0: never)
  double h;           // the pair's h
  int idx_open, idx_popen, idx_pf;
  double rho0, c0;     // the pair's
  double pplane;      // fluid pressure at the plane (least-squares line of the layer)
  double inflow;      // > 0: layer spacing of the particles created at the buffer's edge
  double mass_in, n_in;    // cumulative mass and number created (inflow)
  double mass_out;    // cumulative mass of the deleted particles
  double n_out;       // cumulative number of deleted particles
  double n_buf, m_buf, vlayer[3];    // present buffer count, mass; layer mean velocity
  const int *role;
  int setting_up;     // 1 in setup(): velocities are not reassigned

  enum { VEL_EXTRAPOLATE = 0, VEL_LINEAR = 1, VEL_FREE = 2 };
  void mark();
  void refill();
};

}    // namespace LAMMPS_NS

#endif
#endif
