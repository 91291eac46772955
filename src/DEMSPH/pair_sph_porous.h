/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   pair_style sph/porous: weakly compressible SPH on the locally averaged (Anderson-Jackson)
   equations, Wendland C2 kernel, porosity from the grains, Tait EOS, Monaghan viscosity.
------------------------------------------------------------------------- */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(sph/porous,PairSPHPorous);
// clang-format on
#else

#ifndef LMP_PAIR_SPH_POROUS_H
#define LMP_PAIR_SPH_POROUS_H

#include "demsph_clump_geometry.h"
#include "demsph_dtguard.h"
#include "demsph_kernel.h"
#include "pair.h"

namespace LAMMPS_NS {

class PairSPHPorous : public Pair {
 public:
  enum { NONE = 0, FLUID = 1, BOUNDARY = 2, SOLID = 3 };
  // the fix property/atom holding d_demsph_bvol (wall image; created by the pair's init or by
  // set_sph ... boundary VOL, whichever comes first)
  static constexpr const char *BVOL_FIX = "DEMSPH_SPH_BVOL";

  PairSPHPorous(class LAMMPS *);
  ~PairSPHPorous() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  void init_list(int, class NeighList *) override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  void *extract(const char *, int &) override;

  DEMSPH::WendlandC2 kernel;    // the one kernel object (fetched by other DEMSPH styles)
  DEMSPH::ClumpGeometry geom{"Pair sph/porous"};    // solid volume of the grains
  DEMSPH::DtLimits dtlimits;    // acoustic and viscous limits (read by fix DEMSPH/DTGUARD)

 protected:
  double h, rho0, c0, mu, lambda, alpha, epsmin, pback;
  int lambda_set, visc_all, dtcheck;
  int every;                       // full evaluation every N steps, forces held in between
  int hold_ready, idx_hold, nmax_fbuf;
  double neval;                    // full evaluations so far (extract "neval": fixes that only
                                   // need the fields when they change)
  double hold_eng, hold_virial[6];
  double **fbuf;                   // every > 1: this style's forces of a full evaluation    // dtcheck: DEMSPH::DTCHECK_NO, _WARN, _ERROR
  int wall_extrapolate;            // boundary pressure: 0 summation + Tait, 1 extrapolated,
                                   // 2 extrapolated and the walls an image of the fluid's
                                   // number density and porosity (wall image)
  int eps_normalized;              // porosity: each grain's volume spread over the fluid
                                   // particles in reach with weights summing to one (1), or
                                   // the plain kernel sum (0, the default)
  double wallsolid;                // solid fraction of the boundary particles' volumes in the
                                   // fluid's porosity sum (wallsolid PHI; 0: walls count as
                                   // pore space, the default)
  double gvec[3];                  // gravity for the extrapolated wall pressure
  int *role;                       // per type: NONE, FLUID, BOUNDARY, SOLID
  double B;                        // Tait stiffness c0^2 rho0 / gamma
  int idx_rho, idx_eps, idx_p;     // custom per-atom arrays d_demsph_rhobar, d_demsph_eps, d_demsph_pf
  int idx_bvol;                    // wall image: d_demsph_bvol, the boundary particles' lattice volumes
  int bvol_checked;                // wall image: the m_b / rho0 fallback checked in this run
  double vmax_seen;
  int pback_auto, warned_tensile;
  double amax;                     // largest clump half-length a among the grains

  class NeighList *listhalf;       // half list for the SPH pair forces (list: the full one)
  double *vbuf;                    // per atom: SPH volume m / rhobar (0 for grains)
  // the full list's rows partitioned once per neighbor list build: the SOLID neighbours
  // first (nsolid[i] of them), then the SPH ones, so that each pass walks only its part
  int *nsolid;
  int nmax_part;
  int part_stale;                  // 1: the list was built since the last partition
  void partition_rows();
  double **gforce;                 // per atom: corrected pressure gradient G of SPH particles
  double *sbuf;                    // per atom, one value forward-communicated (COMM_SCALAR):
                                   // 1/sigma of a fluid particle, then 1/A_k of a grain
  int nmax_grain;
  double **imgbuf;                 // wall image, per atom: [0] s_b, [1] phi_b of a boundary
                                   // particle (forward-communicated, COMM_IMAGE); [2] the
                                   // fluid neighbours' number density, [3] the grains' solid of
                                   // an SPH particle (this evaluation's, kept over the sweeps)
  int nmax_img;
  enum { COMM_FIELDS = 0, COMM_GRAIN = 1, COMM_SCALAR = 2, COMM_IMAGE = 3 };
  int comm_stage;                  // which fields forward_comm carries

  void allocate();
  void grow_grain();
  void grow_image();
  void check_bvol_fallback(const double *);
  void find_fields();
  void set_defaults();
  void check_particle_radii();
  void ensure_hold();
};

}    // namespace LAMMPS_NS

#endif
#endif
