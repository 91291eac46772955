/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix membrane: a flexible membrane of particles on a square grid around a cylindrical
   specimen: grid springs, the follower pressure on the inner-face areas along the deformed
   normals, a relative dashpot and the end rows pinned to two planes (fix wall/clump walls
   or fixed z).  Owns the shared membrane state (DEMSPH::MembraneState, demsph_membrane.h)
   and exposes it read-only through extract("demsph:membrane") (doc/fix_membrane.rst).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(membrane,FixMembrane);
// clang-format on
#else

#ifndef LMP_FIX_MEMBRANE_H
#define LMP_FIX_MEMBRANE_H

#include "demsph_dtguard.h"
#include "demsph_membrane.h"
#include "demsph_wall.h"
#include "fix.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixMembrane : public Fix {
 public:
  FixMembrane(class LAMMPS *, int, char **);
  ~FixMembrane() override;
  int setmask() override;
  void post_constructor() override;
  void init() override;
  void setup_pre_force(int) override;
  void setup(int) override;
  void post_integrate() override;
  void pre_force(int) override;
  void post_force(int) override;
  int modify_param(int, char **) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  void *extract(const char *, int &) override;
  double memory_usage() override;

 protected:
  DEMSPH::MembraneState st;    // the shared state (owner: this fix)
  double pressure;
  char *pvar;
  int pvar_index;
  double kspring, axial_pre, cdamp;
  int rest_follow, clamp_ends;
  std::vector<double> ltrow;    // ring rest lengths (rest fixed: frozen)
  std::string wall_id[2];       // fix wall/clump of the bottom / top end plane ("" = fixed z)
  const DEMSPH::WallState *wall_state[2];
  int wall_index[2];            // index of the wall in the fix (lo wall of the bottom, hi of the top)
  double zend[2], vend[2];      // end planes and their z velocities
  std::vector<double> locsums, lz;
  std::vector<double> sums;     // the per-step sums of update_state (one MPI_Allreduce)
  std::vector<int> nbr;         // 4 grid neighbours (left, right, down, up) per local node
  double dt_limit;
  DEMSPH::DtLimits dtlimits;
  int periodic;

  // per local node, from pre_force: the force without the ring/axial rest lengths (k sum d
  // - p A_in n - dashpot) and the unit vectors of its springs: ring (left + right), down, up
  std::vector<double> fpart;    // 12 per local atom: f0[3], uring[3], udown[3], uup[3]
  std::vector<double> spr;      // 12 per local atom: right spring d[3], d/|d|[3]; up spring the same
  int nmax_state;

  int grid_index(long long t) const
  {
    const long long k = t - st.first;
    return (k < 0 || k >= (long long) st.nrow * st.ncol) ? -1 : (int) k;
  }
  void grow_state();
  double current_pressure();
  void read_walls();
  void pin_end_rows();
  void update_state();
  void update_state_grid(double *ls, double p);
  std::vector<double> gpos, gout, gcell;    // grid-order work arrays (update_state_grid)
  std::vector<int> gown;                   // local index of each owned node, -1 otherwise
  std::vector<int> gslot;                  // slot of each grid node in the padded arrays
};

}    // namespace LAMMPS_NS

#endif
#endif
