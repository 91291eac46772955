/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix membrane/wall: the boundary of a cylindrical triaxial specimen: a flexible membrane
   of particles on a square grid (springs, confining pressure along the deformed normal
   times the deformed tributary area) and two rigid frictionless platens (bottom fixed,
   top servo-controlled or moving at a prescribed velocity); specimen volume, strains and
   stresses as global outputs (see doc/fix_membrane_wall.rst).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(membrane/wall,FixMembraneWall);
// clang-format on
#else

#ifndef LMP_FIX_MEMBRANE_WALL_H
#define LMP_FIX_MEMBRANE_WALL_H

#include "demsph_clump_geometry.h"
#include "demsph_contact.h"
#include "demsph_dtguard.h"
#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixMembraneWall : public Fix {
 public:
  enum { TOP_FIXED = 0, TOP_VELOCITY = 1, TOP_SERVO = 2 };

  FixMembraneWall(class LAMMPS *, int, char **);
  ~FixMembraneWall() override;
  int setmask() override;
  void post_constructor() override;
  void init() override;
  void setup(int) override;
  void post_integrate() override;
  void post_force(int) override;
  double compute_vector(int) override;
  int modify_param(int, char **) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

  // ghost SPH boundary particles (keyword boundary): per-atom anchors with exchange and
  // restart, their positions and velocities set before every force computation
  void setup_pre_force(int) override;
  void pre_force(int) override;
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
  void *extract(const char *, int &) override;

 protected:
  // grid: membrane atom with tag first + row * ncol + col, col counterclockwise about z
  int nrow, ncol;
  tagint first;
  double xc, yc;                // axis of the cylinder (vertical)
  double pressure;              // confining pressure (Pa), or from an equal-style variable
  char *pvar;
  int pvar_index;
  double kspring;               // grid spring stiffness (N/m)
  double lt0;                   // initial circumferential spacing (mean)
  std::vector<double> ltrow;    // rest length of the ring springs of each row
  std::vector<double> lzrow;    // rest length of the axial springs between rows r and r+1
  int rest_follow;              // 1: ring rest lengths follow the rows' current spacing
  int clamp_ends;               // 1: the end rows keep their radius
  double axial_pre;             // axial pretension strain of the membrane springs
  double cdamp;                 // relative dashpot of the nodes (kg/s)
  double rm;                    // membrane particle radius (from the atoms, at init)
  // platens: planes z = zbot (normal +z) and z = ztop (normal -z)
  double zbot, ztop, vtop;
  int top_mode;
  double servo_p, servo_gain, servo_vmax;    // servo_gain: alpha of demsph_servo.h
  DEMSPH::ContactCoeffs platen;
  int grain_group, grain_bit;
  int check_every;
  double vref, href;            // reference volume and height of the strains
  int ref_set;

  // per step
  double ftop, fbot;            // forces of the grains on the platens (N, >= 0 in compression)
  double sigma_r;               // radial component of the grain contact forces on the membrane
                                // per inner-face area projected on the cylinder, rows
                                // 1 .. nrow-2 (not the rows on the platens)
  double sigma_r_mid;           // the same over the middle half of the rows
  int nescape, warned_escape;
  int ntop_contacts;            // sphere contacts with the top platen
  double dt_limit;

  std::vector<double> mx;       // gathered membrane positions (3 per grid node)
  bigint mx_stamp;
  double geo[4];                // volume, lateral area, top area, height
  bigint geo_stamp;
  std::vector<double> sums;     // per-row spacings and geometry sums (local_sums)
  bigint sums_stamp;

  DEMSPH::ClumpGeometry geom{"Fix membrane/wall"};
  DEMSPH::DtLimits dtlimits;    // the spring net's limit, checked by fix DEMSPH_DTGUARD
  double grain_volume;          // total solid volume of the grains (for the porosity)

  // ghost SPH boundary particles: anchor[i] = {code, o1, o2, o3}; code 0: not attached yet,
  // > 0: tag of the membrane node it follows, offsets (o1, o2, o3) along the node's
  // (normal, ring tangent, binormal); -1 / -2: bottom / top platen, o1 = z - z_platen
  int bgroup, bbit;
  double **anchor;

  void init_boundary();
  void attach_boundary();
  void place_boundary();

  void gather();
  void geometry();
  void local_sums();
  void check_escapes();
  int grid_index(tagint) const;
  double current_pressure();
  void parse_top(int, char **, int &);
  void ring_spacing(std::vector<double> &);
  void pin_end_rows();
  void axial_spacing(std::vector<double> &);
};

}    // namespace LAMMPS_NS

#endif
#endif
