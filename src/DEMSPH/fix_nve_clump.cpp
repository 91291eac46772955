/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix nve/clump (see doc/fix_nve_clump.rst)

   State per atom: x, v, omega (world frame, atom_style sphere) and the clump axis e
   (d2_clump[1-3]); inertia from the union of the two spheres (demsph_clump.h):
     I(e) = Ip 1 + (Ia - Ip) e e^T.
   Step (kick - drift/rotate - kick, as fix nve/sphere and nve/asphere):
     v += dt/2 F/m, x += dt v, L = I(e) w + dt/2 T,
     e <- rotation of e about L by the angle |L| dt / Ip   (exact for torque-free motion
          of an axisymmetric body: de/dt = w x e = (L/Ip) x e),
     w = I(e)^-1 L;   then after the force:  v += dt/2 F/m,  L = I(e) w + dt/2 T, w = I^-1 L.
   Local damping (Cundall): F_k <- F_k - alpha |F_k| sign(v_k), same for torque and w,
   applied to the new force before the second kick (and so also to the next first kick).
------------------------------------------------------------------------- */

#include "fix_nve_clump.h"

#include "demsph_styles.h"

#include "atom.h"
#include "comm.h"
#include "demsph_clump.h"
#include "demsph_contact.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "modify.h"
#include "memory.h"
#include "domain.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

FixNVEClump::FixNVEClump(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg)
{
  alpha = 0.0;
  jcache = nullptr;
  maxcache = 0;
  adapt_refresh = 0;
  damped_state = 0;
  redamp_pending = 0;
  restart_global = 1;
  time_integrate = 1;
  dynamic_group_allow = 1;
  vector_flag = 1;
  size_vector = 2;
  extvector = 1;

  int iarg = 3;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "damp") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "fix nve/clump damp", error);
      alpha = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (alpha < 0.0 || alpha >= 1.0)
        error->all(FLERR, "Illegal fix nve/clump damp value {}: must be in [0,1)", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "property") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "fix nve/clump property", error);
      geom.parse(arg[iarg + 1]);
      iarg += 2;
    } else
      error->all(FLERR, "Unknown fix nve/clump keyword {}", arg[iarg]);
  }

  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Fix nve/clump requires atom attributes radius, rmass, omega, torque "
               "(atom_style sphere)");

  // damping: per-atom signs of the last damped step (exchange, restart)
  dsign = nullptr;
  if (alpha > 0.0) {
    restart_peratom = 1;
    maxexchange = 6;
    FixNVEClump::grow_arrays(atom->nmax);
    atom->add_callback(Atom::GROW);
    atom->add_callback(Atom::RESTART);
    for (int i = 0; i < atom->nlocal; i++) FixNVEClump::set_arrays(i);
  }
}

FixNVEClump::~FixNVEClump()
{
  if (dsign) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(dsign);
  memory->destroy(jcache);
}

/* ---------------------------------------------------------------------- */

int FixNVEClump::setmask()
{
  return INITIAL_INTEGRATE | FINAL_INTEGRATE | POST_NEIGHBOR;
}

/* ----------------------------------------------------------------------
   per-atom cache {Ia, Ip, 1/Ia, 1/Ip, 1/m}: mass and geometry of an atom change between
   runs (set_clump, set) or by fix adapt, and its index at re-neighboring (exchange, sort,
   inserted atoms), so the cache is refreshed at every setup (also of "run pre no"), after
   every neighbor list build, and every step when a fix adapt is defined.  It holds every
   local atom, in the group or not, so that atoms entering a dynamic group are integrated
   with their own inertia; an atom that is not a valid body (mass or radius <= 0, half
   length outside [0, radius), clump without unit axis) gets zeros and stops the run with
   an error if it is ever integrated.
------------------------------------------------------------------------- */

static inline void inertia_of(double m, double radius, double a, double &ia, double &ip);

double **FixNVEClump::clump_array()
{
  return geom.view(atom).cl;
}

void FixNVEClump::refresh_cache()
{
  if (atom->nmax > maxcache) {
    maxcache = atom->nmax;
    memory->destroy(jcache);
    memory->create(jcache, maxcache, 5, "nve/clump:jcache");
  }
  double **cl = clump_array();
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  for (int i = 0; i < atom->nlocal; i++) {
    const double a = cl ? cl[i][3] : 0.0;
    bool ok = rmass[i] > 0.0 && radius[i] > 0.0 && a >= 0.0 && a < radius[i];
    if (ok && a > 0.0)
      ok = fabs(cl[i][0] * cl[i][0] + cl[i][1] * cl[i][1] + cl[i][2] * cl[i][2] - 1.0) <= 1.0e-6;
    if (!ok) {
      for (int k = 0; k < 5; k++) jcache[i][k] = 0.0;
      continue;
    }
    double ia, ip;
    inertia_of(rmass[i], radius[i], a, ia, ip);
    jcache[i][0] = ia;
    jcache[i][1] = ip;
    jcache[i][2] = 1.0 / ia;
    jcache[i][3] = 1.0 / ip;
    jcache[i][4] = 1.0 / rmass[i];
  }
}

void FixNVEClump::bad_body(int i)
{
  const double a = clump_array() ? clump_array()[i][3] : 0.0;
  error->one(FLERR, "Fix nve/clump: atom {} in group {} is not a valid body (mass {}, radius {}, "
             "clump half-length {}, or a clump without unit axis): set it with set_clump",
             atom->tag[i], group->names[igroup], atom->rmass[i], atom->radius[i], a);
}

void FixNVEClump::setup(int)
{
  refresh_cache();
  // at the first step of the run, when every fix has added its set-up force
  redamp_pending = (alpha > 0.0 && damped_state) ? 1 : 0;
}

/* ----------------------------------------------------------------------
   Cundall damping across a run boundary.  Within a run, the damped force of final_integrate
   (damped with the signs of the half-step velocity and spin) also drives the next first
   kick.  A new run (or a restart) recomputes the forces undamped at its set-up, so without
   more "run N; run N" would differ from "run 2N".  The signs are not a function of the
   state at the run boundary (two signs can be consistent with the full-step velocity), so
   final_integrate stores them per atom (dsign, with exchange and restart), and the first
   step of the next run damps the set-up forces with them, after every fix has added its
   set-up force.  A scene without damping allocates nothing.
------------------------------------------------------------------------- */

// branch-free (the signs of the velocity components are random: a branch mispredicts half
// the time); the same values as (x > 0) ? 1 : ((x < 0) ? -1 : 0)
static inline double sgn(double x)
{
  return (double) ((x > 0.0) - (x < 0.0));
}

void FixNVEClump::redamp_setup_forces()
{
  double **f = atom->f;
  double **torque = atom->torque;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    for (int d = 0; d < 3; d++) {
      f[i][d] = DEMSPH::local_damping(f[i][d], dsign[i][d], alpha);
      torque[i][d] = DEMSPH::local_damping(torque[i][d], dsign[i][3 + d], alpha);
    }
  }
}

void FixNVEClump::grow_arrays(int nmax)
{
  memory->grow(dsign, nmax, 6, "nve/clump:dsign");
}

void FixNVEClump::copy_arrays(int i, int j, int)
{
  for (int k = 0; k < 6; k++) dsign[j][k] = dsign[i][k];
}

void FixNVEClump::set_arrays(int i)
{
  for (int k = 0; k < 6; k++) dsign[i][k] = 0.0;
}

int FixNVEClump::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < 6; k++) buf[k] = dsign[i][k];
  return 6;
}

int FixNVEClump::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < 6; k++) dsign[nlocal][k] = buf[k];
  return 6;
}

int FixNVEClump::pack_restart(int i, double *buf)
{
  buf[0] = 7;
  for (int k = 0; k < 6; k++) buf[1 + k] = dsign[i][k];
  return 7;
}

void FixNVEClump::unpack_restart(int nlocal, int nth)
{
  // a restart written with damping, read by a fix of the same ID without it: nothing to keep
  if (!dsign) return;
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  for (int k = 0; k < 6; k++) dsign[nlocal][k] = extra[nlocal][m++];
}

int FixNVEClump::maxsize_restart()
{
  return 7;
}

int FixNVEClump::size_restart(int)
{
  return 7;
}

void FixNVEClump::write_restart(FILE *fp)
{
  const int flag = (alpha > 0.0 && damped_state) ? 1 : 0;
  if (comm->me == 0) {
    int size = sizeof(int);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&flag, sizeof(int), 1, fp);
  }
}

void FixNVEClump::restart(char *buf)
{
  damped_state = *((int *) buf);
}

void FixNVEClump::setup_post_neighbor()
{
  refresh_cache();
}

void FixNVEClump::post_neighbor()
{
  refresh_cache();
}

/* ---------------------------------------------------------------------- */

void FixNVEClump::init()
{
  if (domain->dimension != 3) error->all(FLERR, "Fix nve/clump requires a 3d simulation");
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Fix nve/clump does not support run_style respa");
  dtv = update->dt;
  dtf = 0.5 * update->dt * force->ftm2v;

  // the clump geometry: an error if the array is missing, unless "property none" says
  // explicitly that every atom is a single sphere
  geom.init(lmp, true);
  adapt_refresh = modify->get_fix_by_style("^adapt").empty() ? 0 : 1;

  double **cl = clump_array();
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  int *mask = atom->mask;
  int bad = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) {
      const double a = cl ? cl[i][3] : 0.0;
      if (rmass[i] <= 0.0 || radius[i] <= 0.0 || a < 0.0 || a >= radius[i]) bad = 1;
      if (a > 0.0 &&
          fabs(cl[i][0] * cl[i][0] + cl[i][1] * cl[i][1] + cl[i][2] * cl[i][2] - 1.0) > 1.0e-6)
        bad = 1;
    }
  int allbad;
  MPI_Allreduce(&bad, &allbad, 1, MPI_INT, MPI_MAX, world);
  if (allbad)
    error->all(FLERR, "Fix nve/clump: atoms with mass or radius <= 0, clump half-length outside "
               "[0, radius), or a clump without unit axis: set them with set_clump");
}

/* ---------------------------------------------------------------------- */

static inline void inertia_of(double m, double radius, double a, double &ia, double &ip)
{
  DEMSPH::clump_inertia_per_mass(radius - a, a, ia, ip);
  ia *= m;
  ip *= m;
}

// L = I(e) w  and  w = I(e)^-1 L for the axisymmetric inertia
static inline void angmom_of(const double *w, const double *e, double ia, double ip, double *L)
{
  const double we = w[0] * e[0] + w[1] * e[1] + w[2] * e[2];
  const double c = (ia - ip) * we;
  L[0] = ip * w[0] + c * e[0];
  L[1] = ip * w[1] + c * e[1];
  L[2] = ip * w[2] + c * e[2];
}

static inline void omega_of(const double *L, const double *e, double ia, double ip, double *w)
{
  const double le = L[0] * e[0] + L[1] * e[1] + L[2] * e[2];
  const double c = (1.0 / ia - 1.0 / ip) * le;
  w[0] = L[0] / ip + c * e[0];
  w[1] = L[1] / ip + c * e[1];
  w[2] = L[2] / ip + c * e[2];
}

// the same with the inverse inertias of the cache (no division)
static inline void omega_of_cached(const double *L, const double *e, const double *j, double *w)
{
  const double iai = j[2], ipi = j[3];
  const double c = (iai - ipi) * (L[0] * e[0] + L[1] * e[1] + L[2] * e[2]);
  w[0] = L[0] * ipi + c * e[0];
  w[1] = L[1] * ipi + c * e[1];
  w[2] = L[2] * ipi + c * e[2];
}

// half-kick of the rotation by the torque t, with j = {Ia, Ip, 1/Ia, 1/Ip, 1/m} of the atom:
// a single sphere (a = 0) updates w directly and returns false; a clump gets
// L = I(e) w + dtf t and returns true (the caller then sets w = I(e)^-1 L)
static inline bool spin_kick(double a, const double *j, const double *e, double *w,
                             const double *t, double dtf, double *L)
{
  const double ia = j[0], ip = j[1];
  if (a <= 0.0) {
    const double dtirot = dtf * j[2];
    w[0] += dtirot * t[0];
    w[1] += dtirot * t[1];
    w[2] += dtirot * t[2];
    return false;
  }
  angmom_of(w, e, ia, ip, L);
  L[0] += dtf * t[0];
  L[1] += dtf * t[1];
  L[2] += dtf * t[2];
  return true;
}

/* ---------------------------------------------------------------------- */

void FixNVEClump::initial_integrate(int /*vflag*/)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **omega = atom->omega;
  double **torque = atom->torque;
  double *rmass = atom->rmass;
  int *mask = atom->mask;
  if (adapt_refresh) refresh_cache();
  if (redamp_pending) {
    redamp_setup_forces();
    redamp_pending = 0;
  }
  double **cl = clump_array();
  int nlocal = atom->nlocal;
  if (igroup == atom->firstgroup) nlocal = atom->nfirst;
  // local copies: the compiler cannot keep members in registers across stores to doubles
  const double dtf = this->dtf, dtv = this->dtv;
  double **jcache = this->jcache;
  const int groupbit = this->groupbit;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double *j = jcache[i];
    if (j[4] == 0.0) bad_body(i);
    const double dtfm = dtf * j[4];
    v[i][0] += dtfm * f[i][0];
    v[i][1] += dtfm * f[i][1];
    v[i][2] += dtfm * f[i][2];
    x[i][0] += dtv * v[i][0];
    x[i][1] += dtv * v[i][1];
    x[i][2] += dtv * v[i][2];

    if (!cl) {    // property none: every atom is a single sphere
      spin_kick(0.0, j, nullptr, omega[i], torque[i], dtf, nullptr);
      continue;
    }
    double *e = cl[i];
    double L[3];
    if (!spin_kick(e[3], j, e, omega[i], torque[i], dtf, L)) continue;
    // Rodrigues rotation of e about L by theta = |L| dt / Ip, written with the unnormalised
    // L so that the usual small angles need neither sqrt nor division:
    //   e' = e cos(theta) + (L x e) sin(theta)/|L| + L (L.e) (1 - cos(theta))/|L|^2
    const double h = dtv * j[3];    // dt / Ip
    const double L2 = L[0] * L[0] + L[1] * L[1] + L[2] * L[2];
    const double t2 = L2 * h * h;   // theta^2
    double ct, s1, c1;
    if (t2 < 1.0e-6) {    // Taylor series, truncation < theta^6/720 < 2e-21
      ct = 1.0 - t2 * (0.5 - t2 * (1.0 / 24.0));
      s1 = h * (1.0 - t2 * (1.0 / 6.0 - t2 * (1.0 / 120.0)));
      c1 = h * h * (0.5 - t2 * (1.0 / 24.0 - t2 * (1.0 / 720.0)));
    } else {
      const double theta = sqrt(t2);
      ct = cos(theta);
      s1 = h * sin(theta) / theta;
      c1 = h * h * (1.0 - ct) / t2;
    }
    const double le = L[0] * e[0] + L[1] * e[1] + L[2] * e[2];
    const double lxe[3] = {L[1] * e[2] - L[2] * e[1], L[2] * e[0] - L[0] * e[2],
                           L[0] * e[1] - L[1] * e[0]};
    double en[3];
    for (int d = 0; d < 3; d++) en[d] = e[d] * ct + lxe[d] * s1 + L[d] * le * c1;
    // back to unit length by one Newton step for 1/sqrt (|e|^2 - 1 goes from eps to ~eps^2)
    const double fix = 1.5 - 0.5 * (en[0] * en[0] + en[1] * en[1] + en[2] * en[2]);
    e[0] = en[0] * fix;
    e[1] = en[1] * fix;
    e[2] = en[2] * fix;
    omega_of_cached(L, e, j, omega[i]);
  }
}

/* ---------------------------------------------------------------------- */

void FixNVEClump::final_integrate()
{
  double **v = atom->v;
  double **f = atom->f;
  double **omega = atom->omega;
  double **torque = atom->torque;
  double *rmass = atom->rmass;
  int *mask = atom->mask;
  if (adapt_refresh) refresh_cache();
  double **cl = clump_array();
  int nlocal = atom->nlocal;
  if (igroup == atom->firstgroup) nlocal = atom->nfirst;
  const double dtf = this->dtf, alpha = this->alpha;
  double **jcache = this->jcache;
  const int groupbit = this->groupbit;

  damped_state = (alpha > 0.0) ? 1 : 0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (alpha > 0.0) {
      for (int d = 0; d < 3; d++) {
        f[i][d] = DEMSPH::local_damping(f[i][d], v[i][d], alpha);
        torque[i][d] = DEMSPH::local_damping(torque[i][d], omega[i][d], alpha);
        dsign[i][d] = sgn(v[i][d]);
        dsign[i][3 + d] = sgn(omega[i][d]);
      }
    }
    const double *j = jcache[i];
    if (j[4] == 0.0) bad_body(i);
    const double dtfm = dtf * j[4];
    v[i][0] += dtfm * f[i][0];
    v[i][1] += dtfm * f[i][1];
    v[i][2] += dtfm * f[i][2];

    double L[3];
    if (!cl)
      spin_kick(0.0, j, nullptr, omega[i], torque[i], dtf, nullptr);
    else if (spin_kick(cl[i][3], j, cl[i], omega[i], torque[i], dtf, L))
      omega_of_cached(L, cl[i], j, omega[i]);
  }
}

/* ---------------------------------------------------------------------- */

void FixNVEClump::reset_dt()
{
  dtv = update->dt;
  dtf = 0.5 * update->dt * force->ftm2v;
}

/* ----------------------------------------------------------------------
   1 = translational, 2 = rotational kinetic energy of the group (with union inertia)
------------------------------------------------------------------------- */

void *FixNVEClump::extract(const char *str, int &dim)
{
  dim = 0;
  if (strcmp(str, DEMSPH::ClumpGeometry::EXTRACT_KEY) == 0) return (void *) &geom;
  if (strcmp(str, DEMSPH::Damping::DAMPING_KEY) == 0) return (void *) &alpha;
  return nullptr;
}

/* ---------------------------------------------------------------------- */

double FixNVEClump::compute_vector(int n)
{
  double **v = atom->v;
  double **omega = atom->omega;
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  int *mask = atom->mask;
  // the array as resolved at the last init (before any run: the name as given)
  double **cl = nullptr;
  if (geom.array_index() >= 0)
    cl = clump_array();
  else if (geom.property() != "none") {
    int flag, cols;
    const int idx = atom->find_custom(geom.property().c_str(), flag, cols);
    if (idx >= 0 && flag == 1 && cols == 4) cl = atom->darray[idx];
  }
  double ke = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (n == 0) {
      ke += rmass[i] * (v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
    } else {
      double ia, ip, L[3];
      const double a = cl ? cl[i][3] : 0.0;
      inertia_of(rmass[i], radius[i], a, ia, ip);
      if (a > 0.0) angmom_of(omega[i], cl[i], ia, ip, L);
      else L[0] = ia * omega[i][0], L[1] = ia * omega[i][1], L[2] = ia * omega[i][2];
      ke += omega[i][0] * L[0] + omega[i][1] * L[1] + omega[i][2] * L[2];
    }
  }
  ke *= 0.5 * force->mvv2e;
  double all;
  MPI_Allreduce(&ke, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}
