/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: fix sph/open (see doc/fix_sph_open.rst)

   A pressure-prescribed outflow boundary of the SPH pore fluid (buffer-layer scheme of
   weakly compressible SPH, after Federico, Marrone, Colagrossi, Aristodemo & Antuono 2012
   and the buffer zones of DualSPHysics, Tafuni et al. 2018):
     - the plane x_dim = pos splits the domain; the buffer is the layer of thickness T
       (default 2h, the kernel support) on the side "side" of it;
     - every step (pre_force) the fluid particles of the group in the buffer are marked
       (per-atom i_demsph_open = 1, d_demsph_popen = P); pair sph/porous reads the mark in
       its pass 1 and gives them the pressure P instead of the Tait pressure (their density
       and volume stay those of the summation, so they complete the kernel support of the
       fluid next to the plane);
     - buffer particles are not driven by forces (post_force sets f = 0): they move with the
       velocity of the fluid at the plane, from a mass-weighted least-squares line v(d)
       through the fluid layer of thickness L (default 2h) inside it, uniform in the buffer,
       its normal component corrected by (p_plane - P) / (rho0 c0) with p_plane from the same
       fit of the fluid pressure (velocity extrapolate: a characteristic, non-reflecting
       outflow that drives the pressure at the plane to P), or that line continued
       into the buffer (velocity linear: the buffer dilates as the fluid next to it), or keep
       their own (free);
     - a particle farther than T beyond the plane has no fluid within its kernel support: it
       is deleted at the next reneighbouring (pre_exchange) and its mass and count are added
       to the fix's outputs, so fluid inside + fluid expelled = the initial fluid mass;
     - a buffer particle that comes back across the plane is a fluid particle again.
------------------------------------------------------------------------- */

#include "fix_sph_open.h"

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "modify.h"
#include "pair.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static const char *OPEN_FIX = "DEMSPH_SPH_OPEN";
static constexpr double BIG_D = 1.0e300;

/* ----------------------------------------------------------------------
   fix ID group sph/open plane x|y|z POS side above|below pressure P
       [buffer T] [velocity extrapolate|linear|free] [layer L] [inflow DX] [every N]
------------------------------------------------------------------------- */

FixSPHOpen::FixSPHOpen(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  dim = -1;
  pos = 0.0;
  sign = 0;
  pset = 0.0;
  int pset_given = 0;
  thick = -1.0;
  thick_used = 0.0;
  layer = -1.0;
  velmode = VEL_EXTRAPOLATE;
  every = 0;
  inflow = 0.0;
  mass_in = n_in = 0.0;
  h = 0.0;
  idx_open = idx_popen = idx_pf = -1;
  rho0 = c0 = 0.0;
  pplane = 0.0;
  mass_out = n_out = 0.0;
  n_buf = m_buf = 0.0;
  vlayer[0] = vlayer[1] = vlayer[2] = 0.0;
  role = nullptr;
  setting_up = 0;

  int iarg = 3;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "plane") == 0) {
      if (iarg + 3 > narg) error->all(FLERR, "fix sph/open plane needs x|y|z and a position");
      const char *d = arg[iarg + 1];
      if (strcmp(d, "x") == 0) dim = 0;
      else if (strcmp(d, "y") == 0) dim = 1;
      else if (strcmp(d, "z") == 0) dim = 2;
      else error->all(FLERR, "Illegal fix sph/open plane {}: must be x, y or z", d);
      pos = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      iarg += 3;
      continue;
    }
    if (iarg + 2 > narg) error->all(FLERR, "fix sph/open keyword {} needs a value", kw);
    const char *val = arg[iarg + 1];
    if (strcmp(kw, "side") == 0) {
      if (strcmp(val, "above") == 0) sign = 1;
      else if (strcmp(val, "below") == 0) sign = -1;
      else error->all(FLERR, "Illegal fix sph/open side {}: must be above or below", val);
    } else if (strcmp(kw, "pressure") == 0) {
      pset = utils::numeric(FLERR, val, false, lmp);
      pset_given = 1;
    } else if (strcmp(kw, "buffer") == 0) {
      thick = utils::numeric(FLERR, val, false, lmp);
      if (thick <= 0.0) error->all(FLERR, "Illegal fix sph/open buffer {}: must be > 0", val);
    } else if (strcmp(kw, "layer") == 0) {
      layer = utils::numeric(FLERR, val, false, lmp);
      if (layer <= 0.0) error->all(FLERR, "Illegal fix sph/open layer {}: must be > 0", val);
    } else if (strcmp(kw, "velocity") == 0) {
      if (strcmp(val, "extrapolate") == 0) velmode = VEL_EXTRAPOLATE;
      else if (strcmp(val, "linear") == 0) velmode = VEL_LINEAR;
      else if (strcmp(val, "free") == 0) velmode = VEL_FREE;
      else error->all(FLERR, "Illegal fix sph/open velocity {}: must be extrapolate, linear or free", val);
    } else if (strcmp(kw, "inflow") == 0) {
      inflow = utils::numeric(FLERR, val, false, lmp);
      if (inflow <= 0.0) error->all(FLERR, "Illegal fix sph/open inflow {}: must be > 0 (the layer spacing)", val);
    } else if (strcmp(kw, "every") == 0) {
      every = utils::inumeric(FLERR, val, false, lmp);
      if (every < 0) error->all(FLERR, "Illegal fix sph/open every {}: must be >= 0", val);
    } else
      error->all(FLERR, "Unknown fix sph/open keyword {}", kw);
    iarg += 2;
  }
  if (dim < 0) error->all(FLERR, "fix sph/open: missing plane x|y|z POS");
  if (!sign) error->all(FLERR, "fix sph/open: missing side above|below");
  if (!pset_given) error->all(FLERR, "fix sph/open: missing pressure P");
  if (inflow > 0.0 && velmode != VEL_EXTRAPOLATE)
    error->all(FLERR, "fix sph/open inflow needs velocity extrapolate (a buffer moving as one)");
  if (!atom->rmass_flag) error->all(FLERR, "fix sph/open requires per-atom masses (atom_style sphere)");

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 8;
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
  restart_global = 1;
  if (every > 0) {
    force_reneighbor = 1;
    next_reneighbor = (update->ntimestep / every) * every + every;
  }
}

// the per-atom mark read by pair sph/porous (shared by every fix sph/open); added here, not
// in the constructor, since Modify is still placing this fix while the constructor runs
void FixSPHOpen::post_constructor()
{
  int flag, cols;
  if (atom->find_custom("demsph_open", flag, cols) < 0)
    modify->add_fix(fmt::format("{} all property/atom i_demsph_open d_demsph_popen ghost no", OPEN_FIX));
}

int FixSPHOpen::setmask()
{
  return PRE_FORCE | POST_FORCE | PRE_EXCHANGE;
}

/* ---------------------------------------------------------------------- */

void FixSPHOpen::init()
{
  Pair *pair = force->pair_match("sph/porous", 0);
  if (!pair) error->all(FLERR, "fix sph/open requires pair_style sph/porous");
  int d;
  h = *(double *) pair->extract("h", d);
  rho0 = *(double *) pair->extract("rho0", d);
  c0 = *(double *) pair->extract("c0", d);
  role = (const int *) pair->extract("role", d);
  thick_used = thick > 0.0 ? thick : 2.0 * h;
  if (layer <= 0.0) layer = 2.0 * h;

  int flag, cols;
  idx_open = atom->find_custom("demsph_open", flag, cols);
  if (idx_open < 0 || flag != 0 || cols != 0)
    error->all(FLERR, "fix sph/open requires the per-atom property i_demsph_open");
  idx_popen = atom->find_custom("demsph_popen", flag, cols);
  if (idx_popen < 0 || flag != 1 || cols != 0)
    error->all(FLERR, "fix sph/open requires the per-atom property d_demsph_popen");
  idx_pf = atom->find_custom("demsph_pf", flag, cols);
  if (idx_pf < 0 || flag != 1 || cols != 0)
    error->all(FLERR, "fix sph/open requires the per-atom property d_demsph_pf of pair sph/porous");

  // the group holds fluid particles of the pair only
  int bad = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && role[atom->type[i]] != 1) bad = 1;
  int allbad;
  MPI_Allreduce(&bad, &allbad, 1, MPI_INT, MPI_MAX, world);
  if (allbad)
    error->all(FLERR, "fix sph/open: group {} has atoms that are not fluid particles of pair "
               "sph/porous", group->names[igroup]);

  // the buffer particles' force is cleared in post_force: a force fix defined later would
  // act on them again
  int me = -1;
  for (int i = 0; i < modify->nfix; i++)
    if (modify->fix[i] == this) me = i;
  for (int i = me + 1; i < modify->nfix; i++)
    if ((modify->fmask[i] & POST_FORCE) && strcmp(modify->fix[i]->style, "sph/open") != 0 &&
        comm->me == 0)
      error->warning(FLERR, "fix sph/open {}: fix {} is defined after it and adds forces in "
                     "post_force, also on the buffer particles", id, modify->fix[i]->id);
}

/* ----------------------------------------------------------------------
   mark the group's particles in the buffer: pair sph/porous gives them the pressure P
------------------------------------------------------------------------- */

void FixSPHOpen::mark()
{
  int *open = atom->ivector[idx_open];
  double *popen = atom->dvector[idx_popen];
  double **x = atom->x;
  int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (outside(x[i]) > 0.0) {
      open[i] = 1;
      popen[i] = pset;
    } else
      open[i] = 0;
  }
}

void FixSPHOpen::setup_pre_force(int)
{
  mark();
}

void FixSPHOpen::pre_force(int)
{
  mark();
}

// set-up of a run: forces of the buffer cleared, velocities kept (they were set in the last
// step of the run before, or read from the restart file), so that "run N" equals
// "run N/2; run N/2" and a restart
void FixSPHOpen::setup(int)
{
  setting_up = 1;
  post_force(0);
  setting_up = 0;
}

/* ----------------------------------------------------------------------
   buffer particles: no force; velocity of the fluid layer next to the plane (extrapolate)
------------------------------------------------------------------------- */

void FixSPHOpen::post_force(int)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double *rmass = atom->rmass;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;

  // mass-weighted least-squares line v(d) = v0 + d dv/dd through the fluid layer
  // -layer < d <= 0 (d the signed distance beyond the plane), per component
  double *pf = atom->dvector[idx_pf];
  double loc[17], all[17];
  for (double &l : loc) l = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double d = outside(x[i]);
    if (d > 0.0) {
      loc[13] += 1.0;
      loc[14] += rmass[i];
    } else if (d > -layer) {
      const double m = rmass[i];
      loc[0] += m;
      loc[1] += m * d;
      loc[2] += m * d * d;
      for (int c = 0; c < 3; c++) {
        loc[3 + c] += m * v[i][c];
        loc[6 + c] += m * v[i][c] * d;
      }
      loc[9] += 1.0;
      loc[15] += m * pf[i];
      loc[16] += m * pf[i] * d;
    }
  }
  MPI_Allreduce(loc, all, 17, MPI_DOUBLE, MPI_SUM, world);
  n_buf = all[13];
  m_buf = all[14];
  double slope[3] = {0.0, 0.0, 0.0};
  if (all[0] > 0.0) {
    const double dm = all[1] / all[0];
    const double var = all[2] / all[0] - dm * dm;
    for (int c = 0; c < 3; c++) {
      const double vm = all[3 + c] / all[0];
      // a line needs particles at two distances at least; else the layer mean
      if (var > 1.0e-6 * layer * layer) slope[c] = (all[6 + c] / all[0] - vm * dm) / var;
      vlayer[c] = vm - slope[c] * dm;    // value at the plane, d = 0
    }
    // pressure of the fluid at the plane, from the same least-squares line
    const double pm = all[15] / all[0];
    double pslope = 0.0;
    if (var > 1.0e-6 * layer * layer) pslope = (all[16] / all[0] - pm * dm) / var;
    pplane = pm - pslope * dm;
    // extrapolate: the value at the plane, uniform in the buffer (no gradient beyond it),
    // plus the acoustic (characteristic) correction of its normal component: the buffer
    // recedes faster while the fluid at the plane is above P and slower while below, so
    // that the pressure at the plane relaxes to P (in about dx / c0) instead of keeping the
    // compression or suction of a particle-spacing mismatch (summation density)
    if (velmode != VEL_LINEAR) slope[0] = slope[1] = slope[2] = 0.0;
    if (velmode == VEL_EXTRAPOLATE) vlayer[dim] += sign * (pplane - pset) / (rho0 * c0);
  }
  const int setv = (velmode != VEL_FREE) && all[0] > 0.0 && !setting_up;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double d = outside(x[i]);
    if (!(d > 0.0)) continue;
    f[i][0] = f[i][1] = f[i][2] = 0.0;
    if (setv)
      for (int c = 0; c < 3; c++) v[i][c] = vlayer[c] + slope[c] * d;
  }
}

/* ----------------------------------------------------------------------
   delete the group's particles beyond the buffer (at reneighbouring), count their mass
------------------------------------------------------------------------- */

void FixSPHOpen::pre_exchange()
{
  if (every > 0 && update->ntimestep >= next_reneighbor)
    next_reneighbor = (update->ntimestep / every) * every + every;

  double **x = atom->x;
  int *mask = atom->mask;
  double *rmass = atom->rmass;
  int nlocal = atom->nlocal;
  double loc[2] = {0.0, 0.0}, all[2];
  int i = 0;
  while (i < nlocal) {
    if ((mask[i] & groupbit) && outside(x[i]) > thick_used) {
      loc[0] += rmass[i];
      loc[1] += 1.0;
      atom->avec->copy(nlocal - 1, i, 1);
      nlocal--;
    } else
      i++;
  }
  atom->nlocal = nlocal;
  MPI_Allreduce(loc, all, 2, MPI_DOUBLE, MPI_SUM, world);
  if (all[1] > 0.0) {
    mass_out += all[0];
    n_out += all[1];
    atom->natoms -= (bigint) std::llround(all[1]);
    // the ghosts are stale after the deletion: rebuild the map now (as fix evaporate)
    if (atom->map_style != Atom::MAP_NONE) {
      atom->nghost = 0;
      atom->map_init();
      atom->map_set();
    }
  }
  if (inflow > 0.0) refill();
}

/* ----------------------------------------------------------------------
   inflow: while the buffer's outermost layer is a spacing or more inside its outer edge
   (the buffer moves inward as one), clone that layer a spacing farther out (same lateral
   positions, mass, velocity and every per-atom property; new atom IDs); the created mass is
   counted as inflow
------------------------------------------------------------------------- */

void FixSPHOpen::refill()
{
  double mloc = 0.0, nloc = 0.0;
  for (int pass = 0; pass < 100; pass++) {
    double dl = -BIG_D, dg;
    const int nlocal = atom->nlocal;
    for (int i = 0; i < nlocal; i++)
      if ((atom->mask[i] & groupbit) && outside(atom->x[i]) > 0.0) dl = MAX(dl, outside(atom->x[i]));
    MPI_Allreduce(&dl, &dg, 1, MPI_DOUBLE, MPI_MAX, world);
    if (dg <= 0.0 || thick_used - dg < inflow) break;    // empty buffer, or filled to its edge
    for (int i = 0; i < nlocal; i++) {
      if (!(atom->mask[i] & groupbit)) continue;
      if (outside(atom->x[i]) <= dg - 0.5 * inflow) continue;
      if (atom->nlocal == atom->nmax) atom->avec->grow(0);
      const int j = atom->nlocal;
      atom->avec->copy(i, j, 0);
      atom->x[j][dim] += sign * inflow;
      atom->tag[j] = 0;
      atom->nlocal++;
      mloc += atom->rmass[j];
      nloc += 1.0;
    }
  }
  double loc[2] = {mloc, nloc}, all[2];
  MPI_Allreduce(loc, all, 2, MPI_DOUBLE, MPI_SUM, world);
  if (all[1] > 0.0) {
    mass_in += all[0];
    n_in += all[1];
    atom->natoms += (bigint) std::llround(all[1]);
    atom->tag_extend();
    if (atom->map_style != Atom::MAP_NONE) {
      atom->nghost = 0;
      atom->map_init();
      atom->map_set();
    }
  }
}

/* ---------------------------------------------------------------------- */

double FixSPHOpen::compute_scalar()
{
  return mass_out;
}

double FixSPHOpen::compute_vector(int n)
{
  switch (n) {
    case 0: return mass_out;
    case 1: return n_out;
    case 2: return n_buf;
    case 3: return m_buf;
    case 4: return vlayer[dim];
    case 5: return pplane;
    case 6: return mass_in;
    case 7: return n_in;
  }
  return 0.0;
}

/* ---------------------------------------------------------------------- */

void FixSPHOpen::write_restart(FILE *fp)
{
  double d[4] = {mass_out, n_out, mass_in, n_in};
  int n = 4 * sizeof(double);
  if (comm->me == 0) {
    fwrite(&n, sizeof(int), 1, fp);
    fwrite(d, sizeof(double), 4, fp);
  }
}

void FixSPHOpen::restart(char *buf)
{
  auto *d = (double *) buf;
  mass_out = d[0];
  n_out = d[1];
  mass_in = d[2];
  n_in = d[3];
}
