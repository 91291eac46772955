/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix nve/clump: velocity-Verlet for one-atom two-sphere clumps (axisymmetric rigid
   bodies with the exact union inertia) and single spheres, with optional Cundall
   local non-viscous damping.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(nve/clump,FixNVEClump);
// clang-format on
#else

#ifndef LMP_FIX_NVE_CLUMP_H
#define LMP_FIX_NVE_CLUMP_H

#include "fix.h"

namespace LAMMPS_NS {

class FixNVEClump : public Fix {
 public:
  FixNVEClump(class LAMMPS *, int, char **);
  ~FixNVEClump() override;
  int setmask() override;
  void init() override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void setup_post_neighbor() override;
  void post_neighbor() override;
  void reset_dt() override;
  double compute_vector(int) override;

 protected:
  double dtv, dtf;
  double alpha;         // Cundall local damping coefficient (0 = off)
  char *clump_name;
  int clump_index;
  double **jcache;    // per atom: Ia, Ip, 1/Ia, 1/Ip, 1/m
  int maxcache;
  void refresh_cache();
};

}    // namespace LAMMPS_NS

#endif
#endif
