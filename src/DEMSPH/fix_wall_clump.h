/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix wall/clump: rigid walls (planes, the inside of a z cylinder) that touch each sphere
   of a clump with the grain contact law (demsph_contact.h), with a tangential history per
   sphere-wall contact; walls fixed, moving at a constant velocity or stress-servoed.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(wall/clump,FixWallClump);
// clang-format on
#else

#ifndef LMP_FIX_WALL_CLUMP_H
#define LMP_FIX_WALL_CLUMP_H

#include "demsph_clump_geometry.h"
#include "demsph_contact.h"
#include "demsph_dtguard.h"
#include "demsph_wall.h"
#include "fix.h"

namespace LAMMPS_NS {

class FixWallClump : public Fix {
 public:
  FixWallClump(class LAMMPS *, int, char **);
  ~FixWallClump() override;
  void post_constructor() override;
  int setmask() override;
  void init() override;
  int modify_param(int, char **) override;
  void setup(int) override;
  void post_integrate() override;
  void post_force(int) override;
  double compute_vector(int) override;
  void *extract(const char *, int &) override;

  void write_restart(FILE *) override;
  void restart(char *) override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

  static constexpr int NOUT = 8;    // output values per wall (doc/fix_wall_clump.rst)

 protected:
  enum { MOTION_FIXED, MOTION_VELOCITY, MOTION_SERVO };

  DEMSPH::ContactCoeffs coeffs;
  int frictional;    // 0: kt = mu = dampt = 0 and no history
  int wallstyle;     // DEMSPH::WallStyle
  int nwall;         // walls of this fix (1 or 2)
  DEMSPH::WallGeometry wall[2];
  int slot[2];        // output block of each wall (0 lo, 1 hi; the cylinder 0)
  double vwall[2];    // velocity of each wall along its outward normal (dR/dt: cylinder)
  int motion;
  double servo_p, servo_alpha, servo_vmax, area, height;
  char *area_var;       // area v_name: an equal-style variable, evaluated at each servo step
  int area_ivar;
  DEMSPH::WallState state;    // shared through extract(DEMSPH::WallState::EXTRACT_KEY)
  int servo_started;    // the servo velocity was computed once (restart: kept)

  int nhist;          // history values per atom: nwall x 2 spheres x 3 (0 without friction)
  double **history;

  int nout;
  double out[2 * NOUT];

  DEMSPH::ClumpGeometry geom{"Fix wall/clump"};
  DEMSPH::DtLimits dtlimits;
  double dtsafety;    // time step must be <= dtsafety * 2 / sqrt(k w_max) (as pair granular/clump)

  double wall_area(int w);
  void publish_geometry();
  void parse_motion(int narg, char **arg, int &iarg);
};

}    // namespace LAMMPS_NS

#endif
#endif
