/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   compute triaxial: volume, height, strains and stresses of a triaxial specimen from the
   shared state of fix membrane, the walls of fix wall/clump and the grain-membrane contacts
   re-evaluated with the coefficients of pair granular/clump (doc/compute_triaxial.rst).
------------------------------------------------------------------------- */

#ifdef COMPUTE_CLASS
// clang-format off
ComputeStyle(triaxial,ComputeTriaxial);
// clang-format on
#else

#ifndef LMP_COMPUTE_TRIAXIAL_H
#define LMP_COMPUTE_TRIAXIAL_H

#include "compute.h"
#include "demsph_clump_geometry.h"
#include "demsph_contact.h"
#include "demsph_membrane.h"
#include "demsph_tally.h"
#include "demsph_wall.h"

#include <string>
#include <utility>
#include <vector>

namespace LAMMPS_NS {

class ComputeTriaxial : public Compute {
 public:
  static constexpr int NOUT = 15;    // doc/compute_triaxial.rst, output table
  ComputeTriaxial(class LAMMPS *, int, char **);
  ~ComputeTriaxial() override;
  void init() override;
  double compute_scalar() override;
  void compute_vector() override;
  // for fix servo/undrained (no collective, no contact evaluation): the specimen volume and
  // height of this step (fix membrane's state) and the grains' volume (taken at init)
  double specimen_volume();
  double specimen_height();
  double grains_volume() const { return grain_volume; }
  // no modify_param: Compute::modify_params of LAMMPS 4Feb2025 does not advance past a
  // keyword a style accepts (compute_modify would hang); uncompute + compute retakes the reference

 protected:
  std::string mem_id, wall_id[2];
  const DEMSPH::MembraneState *mem;
  const DEMSPH::WallState *walls[2];
  int wall_index[2];
  // the pair's radial sums of this compute: (registry, index)
  std::vector<std::pair<DEMSPH::RadialTallies *, int>> tallies;
  double vref, href;
  int ref_set;
  double grain_volume;
  double contact[3];          // radial force sums (all, middle half), escapes
  bigint contact_stamp;
  std::vector<double> r2min;    // work array of contacts(): per row, squared node radius
  std::vector<int> rowtab;      // row of each grid node
  DEMSPH::ClumpGeometry geom{"Compute triaxial"};

  void contacts();
  bool outside_surface(const double *p, bool &decided);
  // per grid node of this rank (local or ghost): its atom index (-1: not here); per cell
  // (r, c) with its four nodes here: z range, angle of node (r, c) about the axis and the
  // range of the four nodes' angles relative to it (cellok 0: not here); per cell row r
  // (rows r, r + 1): the z range of its nodes here
  std::vector<int> nodeidx, cellok, cand;
  std::vector<double> cellgeo, rowzlo, rowzhi;
};

}    // namespace LAMMPS_NS

#endif
#endif
