/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix wall/clump (see doc/fix_wall_clump.rst)

   Each sphere s of a body i (centre x_i + r_s, r_s = +-a e; a single sphere has r_s = 0)
   touches a wall when its distance d from the wall (demsph_wall.h) is below its radius R:
   overlap delta = R - d, normal n from the wall to the sphere centre, contact point in the
   middle of the overlap (as pair granular/clump), relative velocity of that material point
   minus the wall's velocity, and the grain contact law DEMSPH::linear_contact with the
   body's mass (the wall is immovable).  The tangential spring of each sphere-wall contact
   is a per-atom history (nwall x 2 spheres x 3 values), zeroed when the contact opens and
   never advanced by the force evaluation of the run setup.  Walls are fixed, move along
   their outward normal at a constant velocity (a cylinder: its radius at dR/dt = V), or
   are servoed to a mean normal stress with the platen servo law of demsph_servo.h.
------------------------------------------------------------------------- */

#include "fix_wall_clump.h"

#include "demsph_styles.h"

#include "atom.h"
#include "comm.h"
#include "demsph_clump.h"
#include "demsph_material.h"
#include "demsph_servo.h"
#include "domain.h"
#include "error.h"
#include "input.h"
#include "memory.h"
#include "update.h"
#include "variable.h"

#include <cmath>
#include <cstring>
#include <vector>

using namespace LAMMPS_NS;
using namespace FixConst;

static const char *const WALLSTYLES[] = {"xplane", "yplane", "zplane", "zcylinder"};

/* ----------------------------------------------------------------------
   fix ID group wall/clump COEFFS wallstyle args keyword value ...
     COEFFS = file FILE ENTRY | kn KN kt KT mu MU [dampn Z] [dampt Z]
     wallstyle = xplane|yplane|zplane LO HI | zcylinder R
     keywords: centre XC YC, motion fixed|velocity V|servo P ALPHA VMAX, area A, height H,
               friction yes|no, property NAME|none, dtcheck error|warn|no, dtsafety S
------------------------------------------------------------------------- */

FixWallClump::FixWallClump(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), area_var(nullptr), area_ivar(-1), history(nullptr)
{
  const char *style = "fix wall/clump";
  dtsafety = 0.5;
  if (narg < 6) utils::missing_cmd_args(FLERR, style, error);

  // contact coefficients: a material entry or inline (the parser of the package)
  int iarg = 3;
  if (strcmp(arg[iarg], "file") == 0) {
    if (iarg + 3 > narg) utils::missing_cmd_args(FLERR, "fix wall/clump file FILE ENTRY", error);
    coeffs = DEMSPH::read_material(lmp, arg[iarg + 1], arg[iarg + 2], style).c;
    iarg += 3;
  } else if (strcmp(arg[iarg], "kn") == 0 || strcmp(arg[iarg], "kt") == 0 ||
             strcmp(arg[iarg], "mu") == 0 || strcmp(arg[iarg], "dampn") == 0 ||
             strcmp(arg[iarg], "dampt") == 0) {
    iarg += DEMSPH::parse_contact_coeffs(lmp, narg, arg, iarg, style, coeffs);
  } else
    error->all(FLERR, "Fix wall/clump: expected the contact coefficients (file FILE ENTRY or kn KN "
               "kt KT mu MU ...) after the style name, got {}", arg[iarg]);

  // the wall style
  if (iarg >= narg)
    error->all(FLERR, "Fix wall/clump: missing wallstyle (xplane, yplane, zplane or zcylinder)");
  wallstyle = -1;
  for (int k = 0; k < 4; k++)
    if (strcmp(arg[iarg], WALLSTYLES[k]) == 0) wallstyle = k;
  if (wallstyle < 0)
    error->all(FLERR, "Unknown fix wall/clump wallstyle {}: must be xplane, yplane, zplane or "
               "zcylinder", arg[iarg]);
  nwall = 0;
  for (auto &w : wall) w = {wallstyle, 0, 0.0, 0.0, 0.0};
  slot[0] = slot[1] = 0;
  if (wallstyle == DEMSPH::WALL_ZCYLINDER) {
    if (iarg + 2 > narg) error->all(FLERR, "Fix wall/clump zcylinder needs a radius");
    const double r = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    if (r <= 0.0)
      error->all(FLERR, "Illegal fix wall/clump zcylinder radius {}: must be > 0", arg[iarg + 1]);
    wall[0].pos = r;
    nwall = 1;
    nout = 1;
    iarg += 2;
  } else {
    if (iarg + 3 > narg)
      error->all(FLERR, "Fix wall/clump {} needs LO HI (either may be NULL)", arg[iarg]);
    const char *lim[2] = {arg[iarg + 1], arg[iarg + 2]};
    double val[2] = {0.0, 0.0};
    for (int side = 0; side < 2; side++) {
      if (strcmp(lim[side], "NULL") == 0) continue;
      val[side] = utils::numeric(FLERR, lim[side], false, lmp);
      wall[nwall] = {wallstyle, side, val[side], 0.0, 0.0};
      slot[nwall] = side;
      nwall++;
    }
    if (nwall == 0)
      error->all(FLERR, "Fix wall/clump {} NULL NULL: at least one of LO and HI must be a wall",
                 arg[iarg]);
    if (nwall == 2 && val[1] <= val[0])
      error->all(FLERR, "Illegal fix wall/clump {} {} {}: HI must be above LO", arg[iarg],
                 lim[0], lim[1]);
    nout = 2;
    iarg += 3;
  }

  // keywords
  motion = MOTION_FIXED;
  vwall[0] = vwall[1] = 0.0;
  servo_p = servo_alpha = servo_vmax = 0.0;
  area = height = 0.0;
  servo_started = 0;
  frictional = 1;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    auto need = [&](int n) {
      if (iarg + n + 1 > narg)
        utils::missing_cmd_args(FLERR, fmt::format("fix wall/clump {}", kw), error);
    };
    if (strcmp(kw, "centre") == 0 || strcmp(kw, "center") == 0) {
      need(2);
      if (wallstyle != DEMSPH::WALL_ZCYLINDER)
        error->all(FLERR, "Fix wall/clump keyword {} is for wallstyle zcylinder only", kw);
      wall[0].xc = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      wall[0].yc = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      iarg += 3;
    } else if (strcmp(kw, "motion") == 0) {
      parse_motion(narg, arg, iarg);
    } else if (strcmp(kw, "area") == 0) {
      need(1);
      delete[] area_var;
      area_var = nullptr;
      if (utils::strmatch(arg[iarg + 1], "^v_")) {
        area_var = utils::strdup(arg[iarg + 1] + 2);
        area = 0.0;
      } else {
        area = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        if (area <= 0.0) error->all(FLERR, "Illegal fix wall/clump area {}: must be > 0", arg[iarg + 1]);
      }
      iarg += 2;
    } else if (strcmp(kw, "height") == 0) {
      need(1);
      if (wallstyle != DEMSPH::WALL_ZCYLINDER)
        error->all(FLERR, "Fix wall/clump keyword height is for wallstyle zcylinder only");
      height = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (height <= 0.0)
        error->all(FLERR, "Illegal fix wall/clump height {}: must be > 0", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "friction") == 0) {
      need(1);
      frictional = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (strcmp(kw, "property") == 0) {
      need(1);
      geom.parse(arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "dtcheck") == 0) {
      need(1);
      dtlimits.mode = DEMSPH::parse_dtcheck(lmp, style, arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "dtsafety") == 0) {
      need(1);
      dtsafety = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (dtsafety <= 0.0 || dtsafety > 1.0)
        error->all(FLERR, "Illegal fix wall/clump dtsafety value {}: must be in (0,1]", arg[iarg + 1]);
      iarg += 2;
    } else
      error->all(FLERR, "Unknown fix wall/clump keyword {}", kw);
  }
  if (motion == MOTION_SERVO && area <= 0.0 && !area_var &&
      !(wallstyle == DEMSPH::WALL_ZCYLINDER && height > 0.0))
    error->all(FLERR, "Fix wall/clump motion servo needs the area of the stress: area A (or, for "
               "zcylinder, height H for the lateral area 2 pi R H)");
  if (!frictional) coeffs.kt = coeffs.mu = coeffs.zt = 0.0;

  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Fix wall/clump requires atom attributes radius, rmass, omega, torque "
               "(atom_style sphere)");

  vector_flag = 1;
  size_vector = nout * NOUT;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  dynamic_group_allow = 1;
  // the wall forces enter the virial (thermo press, compute stress/atom); fix_modify virial no
  virial_global_flag = virial_peratom_flag = 1;
  thermo_virial = 1;
  for (double &o : out) o = 0.0;

  nhist = frictional ? nwall * 2 * 3 : 0;
  if (nhist) {
    restart_peratom = 1;
    maxexchange = nhist;
    FixWallClump::grow_arrays(atom->nmax);
    atom->add_callback(Atom::GROW);
    atom->add_callback(Atom::RESTART);
    for (int i = 0; i < atom->nlocal; i++) FixWallClump::set_arrays(i);
  }
  publish_geometry();    // readable from the start (a compute may be initialised first)
}

/* ---------------------------------------------------------------------- */

FixWallClump::~FixWallClump()
{
  if (nhist) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(history);
  delete[] area_var;
}

void FixWallClump::post_constructor()
{
  DEMSPH::ensure_dtguard(lmp);
}

int FixWallClump::setmask()
{
  return POST_INTEGRATE | POST_FORCE;
}

void *FixWallClump::extract(const char *str, int &dim)
{
  dim = 0;
  if (strcmp(str, DEMSPH::ClumpGeometry::EXTRACT_KEY) == 0) return (void *) &geom;
  if (strcmp(str, DEMSPH::DtLimits::EXTRACT_KEY) == 0) return (void *) &dtlimits;
  if (strcmp(str, DEMSPH::WallState::EXTRACT_KEY) == 0) return (void *) &state;
  return nullptr;
}

/* ----------------------------------------------------------------------
   fix_modify ID motion fixed | velocity V | servo P ALPHA VMAX: a new motion from the
   walls' current positions (e.g. servo in consolidation, then velocity in shearing); a
   servo switched on starts from rest at the next run
------------------------------------------------------------------------- */

int FixWallClump::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "motion") != 0) return 0;
  int iarg = 0;
  parse_motion(narg, arg, iarg);
  if (motion == MOTION_SERVO && area <= 0.0 && !area_var &&
      !(wallstyle == DEMSPH::WALL_ZCYLINDER && height > 0.0))
    error->all(FLERR, "Fix wall/clump motion servo needs the area of the stress: area A (or, for "
               "zcylinder, height H for the lateral area 2 pi R H)");
  servo_started = 0;
  publish_geometry();
  return iarg;
}

/* ----------------------------------------------------------------------
   motion fixed | motion velocity V | motion servo P ALPHA VMAX
------------------------------------------------------------------------- */

void FixWallClump::parse_motion(int narg, char **arg, int &iarg)
{
  if (iarg + 2 > narg)
    error->all(FLERR, "Fix wall/clump motion needs fixed, velocity V or servo P ALPHA VMAX");
  const char *mode = arg[iarg + 1];
  if (strcmp(mode, "fixed") == 0) {
    motion = MOTION_FIXED;
    vwall[0] = vwall[1] = 0.0;
    iarg += 2;
  } else if (strcmp(mode, "velocity") == 0) {
    if (iarg + 3 > narg) error->all(FLERR, "Fix wall/clump motion velocity needs a value V");
    motion = MOTION_VELOCITY;
    vwall[0] = vwall[1] = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
    iarg += 3;
  } else if (strcmp(mode, "servo") == 0) {
    if (iarg + 5 > narg) error->all(FLERR, "Fix wall/clump motion servo needs P ALPHA VMAX");
    motion = MOTION_SERVO;
    vwall[0] = vwall[1] = 0.0;
    servo_p = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
    servo_alpha = utils::numeric(FLERR, arg[iarg + 3], false, lmp);
    servo_vmax = utils::numeric(FLERR, arg[iarg + 4], false, lmp);
    if (servo_p < 0.0)
      error->all(FLERR, "Illegal fix wall/clump motion servo P {}: must be >= 0", arg[iarg + 2]);
    if (servo_alpha <= 0.0 || servo_alpha > 1.0)
      error->all(FLERR, "Illegal fix wall/clump motion servo ALPHA {}: must be in (0,1]", arg[iarg + 3]);
    if (servo_vmax <= 0.0)
      error->all(FLERR, "Illegal fix wall/clump motion servo VMAX {}: must be > 0", arg[iarg + 4]);
    iarg += 5;
  } else
    error->all(FLERR, "Illegal fix wall/clump motion {}: must be fixed, velocity V or servo P "
               "ALPHA VMAX", mode);
}

/* ----------------------------------------------------------------------
   stable time step of a body against an immovable wall: one contact of stiffness
   k = max(kn, kt) at a point of inverse mass w = 1/m + r^2/I (translation and rotation, as
   pair granular/clump's guard) oscillates at sqrt(k w); velocity Verlet needs
   dt < 2 / sqrt(k w).  Safety factor 0.5 for bodies with several contacts.
------------------------------------------------------------------------- */

void FixWallClump::init()
{
  geom.init(lmp, true);
  if (area_var) {
    area_ivar = input->variable->find(area_var);
    if (area_ivar < 0) error->all(FLERR, "Fix wall/clump {} area: variable {} does not exist", id, area_var);
    if (!input->variable->equalstyle(area_ivar))
      error->all(FLERR, "Fix wall/clump {} area: variable {} is not equal-style", id, area_var);
  }
  publish_geometry();

  dtlimits.clear();
  const DEMSPH::ClumpView cv = geom.view(atom);
  // Cundall local damping alpha of a body's integrator: w (1 + alpha), as in the pair
  const DEMSPH::Damping damping = DEMSPH::damping_of_integrators(lmp);
  double wmax = 0.0, amax = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || atom->rmass[i] <= 0.0) continue;
    const double alpha = damping.of(atom->mask[i]);
    const double w = DEMSPH::contact_mobility(atom->rmass[i], atom->radius[i], cv.half_length(i), alpha);
    if (w > wmax) wmax = w, amax = alpha;
  }
  struct {
    double w;
    int rank;
  } mine = {wmax, comm->me}, all = {0.0, 0};
  MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE_INT, MPI_MAXLOC, world);
  const double allmax = all.w;
  MPI_Bcast(&amax, 1, MPI_DOUBLE, all.rank, world);
  const double k = MAX(coeffs.kn, coeffs.kt);
  if (allmax > 0.0 && k > 0.0)
    dtlimits.add(dtsafety * 2.0 / sqrt(k * allmax),
                 fmt::format("wall contact springs, dtsafety {:.6g} x 2/sqrt(k w_max) with k = {:.6g}, "
                             "w_max = (1/m + r^2/I)(1 + alpha) of the most agile body = {:.6g} (its "
                             "Cundall damping alpha = {:.3g})",
                             dtsafety, k, allmax, amax));
}

void FixWallClump::setup(int vflag)
{
  post_force(vflag);
}

/* ----------------------------------------------------------------------
   the walls move (after the atoms, before the forces of the new step)
------------------------------------------------------------------------- */

void FixWallClump::post_integrate()
{
  const double dt = update->dt;
  for (int w = 0; w < nwall; w++) {
    // outward normal: -axis for a lo plane, +axis for a hi plane, +radius for the cylinder
    const double sign = (wallstyle != DEMSPH::WALL_ZCYLINDER && wall[w].side == 0) ? -1.0 : 1.0;
    wall[w].pos += sign * vwall[w] * dt;
  }
  if (wallstyle == DEMSPH::WALL_ZCYLINDER && wall[0].pos <= 0.0)
    error->all(FLERR, "Fix wall/clump {}: the cylinder radius shrank to {} at step {}", id,
               wall[0].pos, update->ntimestep);
  publish_geometry();
}

// the walls' geometry and rates in the shared state (forces: post_force)
void FixWallClump::publish_geometry()
{
  state.nwall = nwall;
  for (int w = 0; w < nwall; w++) {
    state.wall[w] = wall[w];
    const double sign = (wallstyle != DEMSPH::WALL_ZCYLINDER && wall[w].side == 0) ? -1.0 : 1.0;
    state.rate[w] = sign * vwall[w];
  }
}

double FixWallClump::wall_area(int w)
{
  if (area_var) {
    if (area_ivar < 0) area_ivar = input->variable->find(area_var);
    if (area_ivar < 0) error->all(FLERR, "Fix wall/clump {} area: variable {} does not exist", id, area_var);
    const double a = input->variable->compute_equal(area_ivar);
    if (!(a > 0.0))
      error->all(FLERR, "Fix wall/clump {} area: variable {} gives {} at step {}: must be > 0", id,
                 area_var, a, update->ntimestep);
    return a;
  }
  if (area > 0.0) return area;
  if (wallstyle == DEMSPH::WALL_ZCYLINDER && height > 0.0) return 2.0 * M_PI * wall[w].pos * height;
  return 0.0;
}

/* ---------------------------------------------------------------------- */

void FixWallClump::post_force(int vflag)
{
  v_init(vflag);

  double **x = atom->x;
  double **f = atom->f;
  double **torque = atom->torque;
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double dt = update->dt;
  // the force evaluation of the run setup must not advance the springs
  const int hist_update = update->setupflag ? 0 : 1;
  const DEMSPH::ClumpView cv = geom.view(atom);

  // per wall: force on the wall (3), normal force, contacts, sum of the outward velocities
  double loc[2][6] = {{0.0}}, all[2][6];
  double zero[3] = {0.0, 0.0, 0.0};    // the spring of a frictionless wall (never written)

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double R = cv.sphere_radius(i);
    const int ns = cv.nspheres(i);
    for (int w = 0; w < nwall; w++) {
      const DEMSPH::WallGeometry &wg = wall[w];
      double *hw = nhist ? &history[i][6 * w] : nullptr;
      // bounding sphere clear of the wall: no sphere touches it
      if (DEMSPH::wall_gap(wg, x[i]) >= radius[i]) {
        if (hw && hist_update)
          for (int k = 0; k < 6; k++) hw[k] = 0.0;
        continue;
      }
      for (int s = 0; s < ns; s++) {
        double *h = hw ? hw + 3 * s : zero;
        double c[3], n[3];
        cv.centre(i, s, c);
        const double d = DEMSPH::wall_distance(wg, c, n);
        const double delta = R - d;
        if (delta <= 0.0) {
          if (hw && hist_update) h[0] = h[1] = h[2] = 0.0;
          continue;
        }
        // contact point in the middle of the overlap; lever arm from the body centre
        const double li = R - 0.5 * delta;
        const double r[3] = {c[0] - li * n[0] - x[i][0], c[1] - li * n[1] - x[i][1],
                             c[2] - li * n[2] - x[i][2]};
        double vp[3];
        cv.point_velocity(i, r, vp);
        // the wall point moves along the outward normal -n at vwall
        const double vrel[3] = {vp[0] + vwall[w] * n[0], vp[1] + vwall[w] * n[1],
                                vp[2] + vwall[w] * n[2]};
        DEMSPH::ContactResult res;
        DEMSPH::linear_contact(n, delta, vrel, rmass[i], dt, coeffs, h, hw ? hist_update : 0,
                               0, res);
        const double *F = res.f;
        f[i][0] += F[0];
        f[i][1] += F[1];
        f[i][2] += F[2];
        torque[i][0] += r[1] * F[2] - r[2] * F[1];
        torque[i][1] += r[2] * F[0] - r[0] * F[2];
        torque[i][2] += r[0] * F[1] - r[1] * F[0];
        loc[w][0] -= F[0];
        loc[w][1] -= F[1];
        loc[w][2] -= F[2];
        loc[w][3] += res.fn;
        loc[w][4] += 1.0;
        // outward velocity of the sphere centre (servo feed-forward)
        double vc[3];
        double rs[3];
        cv.offset(i, s, rs);
        cv.point_velocity(i, rs, vc);
        loc[w][5] -= vc[0] * n[0] + vc[1] * n[1] + vc[2] * n[2];
        if (evflag) {
          // virial of the wall force: (x_i - foot of the sphere centre on the wall) (x) F
          const double rw[3] = {x[i][0] - (c[0] - d * n[0]), x[i][1] - (c[1] - d * n[1]),
                                x[i][2] - (c[2] - d * n[2])};
          double v6[6] = {rw[0] * F[0], rw[1] * F[1], rw[2] * F[2],
                          rw[0] * F[1], rw[0] * F[2], rw[1] * F[2]};
          v_tally(i, v6);
        }
      }
    }
  }
  MPI_Allreduce(&loc[0][0], &all[0][0], 12, MPI_DOUBLE, MPI_SUM, world);

  for (double &o : out) o = 0.0;
  // area v_name: evaluated once per force evaluation, after the contact sums
  const double avar = area_var ? wall_area(0) : 0.0;
  for (int w = 0; w < nwall; w++) {
    // servo for the next step (not at a setup after the first: a continuation keeps the
    // velocity of the step before, so "run N" equals "run N/2; run N/2" and restarts)
    const int nc = (int) lround(all[w][4]);
    const double A = area_var ? avar : wall_area(w);
    const double sigma = (A > 0.0) ? all[w][3] / A : 0.0;
    if (motion == MOTION_SERVO && !(update->setupflag && servo_started)) {
      const double vfollow = nc ? all[w][5] / nc : 0.0;
      vwall[w] = DEMSPH::platen_servo_velocity(sigma, servo_p, A, coeffs.kn, nc, dt, servo_alpha,
                                               servo_vmax, vfollow);
    }
    double *o = &out[NOUT * slot[w]];
    o[0] = all[w][0];
    o[1] = all[w][1];
    o[2] = all[w][2];
    o[3] = wall[w].pos;
    const double sign = (wallstyle != DEMSPH::WALL_ZCYLINDER && wall[w].side == 0) ? -1.0 : 1.0;
    o[4] = sign * vwall[w];    // rate of the coordinate (dR/dt for the cylinder)
    o[5] = all[w][4];
    o[6] = all[w][3];
    o[7] = sigma;
  }
  if (motion == MOTION_SERVO) servo_started = 1;
  publish_geometry();
  for (int w = 0; w < nwall; w++) {
    state.fn[w] = all[w][3];
    state.ncontacts[w] = (int) lround(all[w][4]);
  }
  state.stamp = update->ntimestep;
}

double FixWallClump::compute_vector(int n)
{
  return out[n];
}

/* ----------------------------------------------------------------------
   restart: wall positions and velocities (a continuation goes on from where it stopped)
------------------------------------------------------------------------- */

void FixWallClump::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  const double list[6] = {(double) nwall, wall[0].pos, wall[1].pos, vwall[0], vwall[1],
                          (double) servo_started};
  int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 6, fp);
}

void FixWallClump::restart(char *buf)
{
  auto *list = (double *) buf;
  if ((int) list[0] != nwall)
    error->all(FLERR, "Fix wall/clump {}: the restart file has {} walls, the command {}", id,
               (int) list[0], nwall);
  // the walls' positions are state (as fix move's displacement): they continue from the
  // file, and the log says so when they differ from the command's
  for (int w = 0; w < nwall; w++)
    if (comm->me == 0 && list[1 + w] != wall[w].pos)
      utils::logmesg(lmp, "Fix wall/clump {}: wall {} at {} from the restart file (the command gives {})\n",
                     id, w + 1, list[1 + w], wall[w].pos);
  wall[0].pos = list[1];
  wall[1].pos = list[2];
  // the servo goes on with its last velocity; fixed and velocity walls take the command's
  if (motion == MOTION_SERVO) {
    vwall[0] = list[3];
    vwall[1] = list[4];
    servo_started = (int) list[5];
  }
  publish_geometry();
}

/* ----------------------------------------------------------------------
   per-atom contact history
------------------------------------------------------------------------- */

void FixWallClump::grow_arrays(int nmax)
{
  if (nhist) memory->grow(history, nmax, nhist, "wall/clump:history");
}

void FixWallClump::copy_arrays(int i, int j, int)
{
  for (int k = 0; k < nhist; k++) history[j][k] = history[i][k];
}

void FixWallClump::set_arrays(int i)
{
  for (int k = 0; k < nhist; k++) history[i][k] = 0.0;
}

int FixWallClump::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < nhist; k++) buf[k] = history[i][k];
  return nhist;
}

int FixWallClump::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < nhist; k++) history[nlocal][k] = buf[k];
  return nhist;
}

int FixWallClump::pack_restart(int i, double *buf)
{
  buf[0] = nhist + 1;
  for (int k = 0; k < nhist; k++) buf[k + 1] = history[i][k];
  return nhist + 1;
}

void FixWallClump::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  const int n = static_cast<int>(extra[nlocal][m]) - 1;
  if (n != nhist)
    error->one(FLERR, "Fix wall/clump {}: the restart file has {} history values per atom, the "
               "command needs {} (same wallstyle, walls and friction setting)", id, n, nhist);
  m++;
  for (int k = 0; k < nhist; k++) history[nlocal][k] = extra[nlocal][m++];
}

int FixWallClump::size_restart(int)
{
  return nhist + 1;
}

int FixWallClump::maxsize_restart()
{
  return nhist + 1;
}

double FixWallClump::memory_usage()
{
  return (double) atom->nmax * nhist * sizeof(double);
}
