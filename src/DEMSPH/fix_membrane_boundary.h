/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix membrane/boundary: ghost SPH boundary particles that follow the nodes of a fix
   membrane and the end walls (fix wall/clump zplane) of a triaxial specimen.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(membrane/boundary,FixMembraneBoundary);
// clang-format on
#else

#ifndef LMP_FIX_MEMBRANE_BOUNDARY_H
#define LMP_FIX_MEMBRANE_BOUNDARY_H

#include "demsph_membrane.h"
#include "demsph_wall.h"
#include "fix.h"

#include <string>

namespace LAMMPS_NS {

class FixMembraneBoundary : public Fix {
 public:
  FixMembraneBoundary(class LAMMPS *, int, char **);
  ~FixMembraneBoundary() override;
  int setmask() override;
  void init() override;
  void setup_pre_force(int) override;
  void pre_force(int) override;
  void post_integrate() override;
  double compute_scalar() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  double memory_usage() override;

 protected:
  std::string membrane_id, wall_id[2];
  const DEMSPH::MembraneState *mem;
  const DEMSPH::WallState *wall_state[2];
  int wall_index[2];
  int periodic;
  int contain_group, contain_bit;    // fluid group kept inside (keyword contain), -1: none
  double ncontained;                 // fluid atoms this rank reflected (the scalar sums the ranks)
  int warned_contain;
  int open_end[2];                   // keyword open: no reflection beyond the bottom [0] / top [1] plane
  const int *every;                  // pair sph/porous every N: placed only before its full evaluations
  // per atom: {code, o1, o2, o3}; code 0: not attached yet, > 0: tag of the membrane node
  // it follows, offsets along the node's (normal, ring tangent, binormal); -1 / -2: bottom /
  // top end plane, o1 = z - z_plane
  double **anchor;

  void plane(int e, double &z, double &vz) const;
  void attach();
  void place();
};

}    // namespace LAMMPS_NS

#endif
#endif
