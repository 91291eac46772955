/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix sph/drag: two-way solid-fluid drag (Ergun / Wen-Yu) between grains and the SPH
   particles of pair sph/porous, with exact action-reaction (see doc/fix_sph_drag.rst).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(sph/drag,FixSPHDrag);
// clang-format on
#else

#ifndef LMP_FIX_SPH_DRAG_H
#define LMP_FIX_SPH_DRAG_H

#include "demsph_clump_geometry.h"
#include "demsph_kernel.h"
#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixSPHDrag : public Fix {
 public:
  FixSPHDrag(class LAMMPS *, int, char **);
  ~FixSPHDrag() override;
  void post_constructor() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_vector(int) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;
  void *extract(const char *, int &) override;

 protected:
  double mu, rhof;             // viscosity and fluid density of the drag law
  int mu_set, rhof_set;
  int apply_spheres;           // 0: one point at the centre, 1: each sphere of a clump
  int diam_equivalent;         // 1: volume-equivalent diameter, 0: the sphere's
  double epsclamp;             // lower bound of the porosity in the drag law
  int transition;              // DEMSPH::DRAG_SHARP or DRAG_SMOOTH
  int dtcheck;                 // DEMSPH::DTCHECK_NO, _WARN or _ERROR (default)
  int warned;
  int open_skip;               // 1 (default): no drag on grain points beyond a fix sph/open plane
  std::vector<const class FixSPHOpen *> opens;    // those fixes (found in init)

  class PairSPHPorous *pair;
  const DEMSPH::WendlandC2 *kernel;
  const int *role;
  class NeighList *list;
  int idx_rho, idx_eps;
  int every, idx_dhold, hold_ready;    // pair sph/porous every N: drag held in between
  DEMSPH::ClumpGeometry geom{"Fix sph/drag"};    // grain points and their velocities

  int nmax;
  double **react;     // per atom (local + ghost): reaction force (3), drag rate sum (1),
                      // per-atom virial (6) of ghost fluid particles (vflag_atom only)
  int comm_size;      // values per atom in the reverse communication (4 or 10)
  double **fdrag;     // per atom (local): drag force on the grain (3), eps, |w|
  double totals[11], totals_all[11];
  int totals_done;
  std::vector<int> jbuf;       // fluid neighbours of the current grain point
  std::vector<double> wbuf;    // and their weights omega_j W
  int nbuf;

  void grow();
  void check_dt(double);
  bool beyond_open(const double *xs) const;
};

}    // namespace LAMMPS_NS

#endif
#endif
