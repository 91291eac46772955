/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   pair_style granular/clump: linear contact between two-sphere clumps (and spheres),
   one LAMMPS atom per clump, one history slot per sphere-sphere sub-contact.
------------------------------------------------------------------------- */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(granular/clump,PairGranularClump);
// clang-format on
#else

#ifndef LMP_PAIR_GRANULAR_CLUMP_H
#define LMP_PAIR_GRANULAR_CLUMP_H

#include "demsph_clump_geometry.h"
#include "demsph_contact.h"
#include "demsph_dtguard.h"
#include "demsph_tally.h"
#include "pair.h"

#include <vector>

namespace LAMMPS_NS {

class PairGranularClump : public Pair {
 public:
  PairGranularClump(class LAMMPS *);
  ~PairGranularClump() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  void setup() override;
  void reset_dt() override;
  double single(int, int, int, int, double, double, double, double &) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  void transfer_history(double *, double *, int, int) override;
  double memory_usage() override;
  void *extract(const char *, int &) override;

  static constexpr int MAXSUB = 4;    // sub-contacts per clump pair (2 x 2 spheres)
  static constexpr int NHIST = 3;     // history values per sub-contact

  // per-atom clump data: axis (3) and half centre distance a; nullptr if unavailable
  double **clump;

  // one touching sphere-sphere sub-contact as the pair evaluates it (compute
  // contact/local/clump); n points from body j to body i, fn n + ft is the force on i
  struct SubContact {
    int i, j;              // local index of i, local or ghost index of j
    double point[3];       // contact point (middle of the overlap)
    double normal[3];      // unit normal from j's sphere to i's sphere
    double delta;          // overlap
    double fn;             // normal force (positive: repulsive)
    double ft[3];          // tangential force on i
    int slip;              // 1: |ft| at the Coulomb limit mu |fn| (to 1e-9 relative)
  };
  // read-only: every touching sub-contact of the current neighbor list with both bodies in
  // groupbit, each once over all ranks; history and forces are not modified
  void local_contacts(std::vector<SubContact> &out, int groupbit);

 protected:
  double dt;
  int freeze_group_bit;
  double dtsafety;      // time step must be <= dtsafety * 2 sqrt(m_min / k_max)
  DEMSPH::ClumpGeometry geom{"Pair granular/clump"};
  DEMSPH::DtLimits dtlimits;    // mode = the dtcheck keyword
  DEMSPH::RadialTallies tallies;    // sums for readers (compute triaxial), demsph_tally.h

  DEMSPH::ContactCoeffs **coeffs;    // per type pair (after mixing)
  int **filemix;    // 1: pair I,J set by mixing in the file form of pair_coeff (not explicit)
  double *onerad_dynamic, *onerad_frozen, *maxrad_dynamic, *maxrad_frozen;

  class FixDummy *fix_dummy;
  class FixNeighHistory *fix_history;
  double contact_stats[2];

  void allocate();
  void check_clump_data();
  void timestep_limit();
  double **sph;    // per local+ghost body: sphere centres (2 x 3), sphere radius, count
  int maxsph;
  // per type: 1 if this style has coefficients for it (in pair hybrid the types it leaves
  // to other sub-styles, e.g. SPH particles, get no sphere data and no clump-axis comm)
  std::vector<char> usedtype;
  void sphere_data(const DEMSPH::ClumpView &cv, int i, double *s) const;
  int contact_pair(int i, int j, const double *si, const double *sj, double *hist,
                   int hist_update, int want_energy, double *fi, double *ti, double *tj,
                   double &energy, std::vector<SubContact> *record = nullptr);
};

}    // namespace LAMMPS_NS

#endif
#endif
