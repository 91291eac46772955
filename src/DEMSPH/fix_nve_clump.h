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

#include "demsph_clump_geometry.h"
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
  void setup(int) override;
  void setup_post_neighbor() override;
  void post_neighbor() override;
  void reset_dt() override;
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

 protected:
  double dtv, dtf;
  double alpha;         // Cundall local damping coefficient (0 = off)
  DEMSPH::ClumpGeometry geom{"Fix nve/clump"};
  double **jcache;    // per local atom: Ia, Ip, 1/Ia, 1/Ip, 1/m (all zero: not a valid body)
  int maxcache;
  int adapt_refresh;
  int damped_state;     // a damped step of this fix ended the last run: setup re-damps
  int redamp_pending;   // re-damp the set-up forces before the first kick of this run
  double **dsign;       // per atom: signs of v and omega of the last damped step (alpha > 0)
  void redamp_setup_forces();    // a fix adapt may change radius or mass during the run: refresh each step
  double **clump_array();
  void refresh_cache();
  void bad_body(int i);
};

}    // namespace LAMMPS_NS

#endif
#endif
