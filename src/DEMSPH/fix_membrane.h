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

#include "demsph_clump_geometry.h"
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
  double compute_vector(int) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;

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
  double dt_limit;
  DEMSPH::DtLimits dtlimits;

  // grid-order arrays: slot g = row W + col + 1 (W = ncol + 2; the padding columns 0 and
  // ncol + 1 repeat columns ncol - 1 and 0), NQ arrays of NG = nrow W doubles
  enum {
    PX, PY, PZ, VX, VY, VZ,           // positions and velocities of the local and ghost nodes
    F0X, F0Y, F0Z,                    // pressure + dashpot force
    IR, LR,                           // right spring: 1 / |d|, |d| (d from the positions)
    IU, LU,                           // up spring
    AVX, AVY, AVZ, INN,               // area vector A n, inner fraction (r - r_m) / r
    ARP, RAD,                         // radial projection of the inner area, radius
    CV, CA,                           // cell volume and area
    FX, FY, FZ,                       // the force of the step
    NQ
  };
  int W, NG;
  std::vector<double> gbuf;
  double *G[NQ];
  std::vector<int> gstamp;    // gather stamp per slot: the node is on this rank (local or ghost)
  int gather_count;
  std::vector<int> gslot;     // slot of grid node k
  std::vector<int> rowown;    // 1 for the rows this rank owns nodes in
  int rlo, rhi;               // first and last of those rows (rhi < rlo: none)
  // lists of the last neighbour build (build_lists)
  std::vector<int> gl_i, gl_g;      // local and ghost nodes: local index and slot
  std::vector<int> own_i, own_g;    // owned nodes: local index and slot
  std::vector<int> own_sorted;      // the owned slots in grid order
  std::vector<int> end_i, end_e;    // owned end-row nodes and their end (0 bottom, 1 top)
  int ends_valid, lists_nlocal, lists_nall;
  bigint lists_call;
  std::vector<int> gatom;     // local (else ghost) atom index of each slot, -1: not here

  // backstop of the grains against the membrane surface (keyword backstop GROUP K)
  std::string bs_group;       // the grains ("" = no backstop)
  int bs_groupbit;
  double bs_k;                // its stiffness (N/m)
  DEMSPH::ClumpGeometry bs_geom{"Fix membrane"};
  int bs_nmax;
  double **bs_f;              // per atom (local + ghost): backstop force on the nodes
  std::vector<double> bs_r2min;    // per row: smallest squared axis distance of its nodes here
  double bs_loc[2], bs_all[2];     // spheres held and largest delta of this step (local, global)
  bigint bs_stamp_all;

  int grid_index(long long t) const
  {
    const long long k = t - st.first;
    return (k < 0 || k >= (long long) st.nrow * st.ncol) ? -1 : (int) k;
  }
  double current_pressure();
  void read_walls();
  void pin_end_rows();
  void update_state();
  void grow_grid();
  void gather();
  void build_lists();
  void grid_pass(double p);
  void local_sums(double *ls);
  void grid_forces();
  void backstop();
};

}    // namespace LAMMPS_NS

#endif
#endif
