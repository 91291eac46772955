/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   compute contact/local/clump: one row per touching sphere-sphere sub-contact of pair
   granular/clump (grain-grain and grain-membrane) for fabric tensors and force chains
   (doc/compute_contact_local_clump.rst).
------------------------------------------------------------------------- */

#ifdef COMPUTE_CLASS
// clang-format off
ComputeStyle(contact/local/clump,ComputeContactLocalClump);
// clang-format on
#else

#ifndef LMP_COMPUTE_CONTACT_LOCAL_CLUMP_H
#define LMP_COMPUTE_CONTACT_LOCAL_CLUMP_H

#include "compute.h"
#include "pair_granular_clump.h"

#include <vector>

namespace LAMMPS_NS {

class ComputeContactLocalClump : public Compute {
 public:
  static constexpr int NCOL = 17;    // doc/compute_contact_local_clump.rst, column table
  ComputeContactLocalClump(class LAMMPS *, int, char **);
  ~ComputeContactLocalClump() override;
  void init() override;
  void compute_local() override;
  double memory_usage() override;

 protected:
  class PairGranularClump *pair;
  std::vector<PairGranularClump::SubContact> rows;
  int nmax;
  double **alocal;
};

}    // namespace LAMMPS_NS

#endif
#endif
