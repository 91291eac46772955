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
       mean velocity of the fluid layer of thickness L (default h) inside the plane (velocity
       extrapolate, zero-gradient outflow) or keep their own (velocity free);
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

/* ----------------------------------------------------------------------
   fix ID group sph/open plane x|y|z POS side above|below pressure P
       [buffer T] [velocity extrapolate|free] [layer L] [every N]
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
  h = 0.0;
  idx_open = idx_popen = -1;
  mass_out = n_out = 0.0;
  n_buf = m_buf = 0.0;
  vlayer[0] = vlayer[1] = vlayer[2] = 0.0;
  role = nullptr;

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
      else if (strcmp(val, "free") == 0) velmode = VEL_FREE;
      else error->all(FLERR, "Illegal fix sph/open velocity {}: must be extrapolate or free", val);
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
  if (!atom->rmass_flag) error->all(FLERR, "fix sph/open requires per-atom masses (atom_style sphere)");

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 5;
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
  restart_global = 1;
  if (every > 0) {
    force_reneighbor = 1;
    next_reneighbor = (update->ntimestep / every) * every + every;
  }

  // the per-atom mark read by pair sph/porous (shared by every fix sph/open)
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
  role = (const int *) pair->extract("role", d);
  thick_used = thick > 0.0 ? thick : 2.0 * h;
  if (layer <= 0.0) layer = h;

  int flag, cols;
  idx_open = atom->find_custom("demsph_open", flag, cols);
  if (idx_open < 0 || flag != 0 || cols != 0)
    error->all(FLERR, "fix sph/open requires the per-atom property i_demsph_open");
  idx_popen = atom->find_custom("demsph_popen", flag, cols);
  if (idx_popen < 0 || flag != 1 || cols != 0)
    error->all(FLERR, "fix sph/open requires the per-atom property d_demsph_popen");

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
    if (modify->fmask[i] & POST_FORCE && comm->me == 0)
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

void FixSPHOpen::setup(int vflag)
{
  post_force(vflag);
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

  double loc[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, all[6];
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double d = outside(x[i]);
    if (d > 0.0) {
      loc[4] += 1.0;
      loc[5] += rmass[i];
    } else if (d > -layer) {
      loc[0] += rmass[i];
      for (int c = 0; c < 3; c++) loc[1 + c] += rmass[i] * v[i][c];
    }
  }
  MPI_Allreduce(loc, all, 6, MPI_DOUBLE, MPI_SUM, world);
  n_buf = all[4];
  m_buf = all[5];
  if (all[0] > 0.0)
    for (int c = 0; c < 3; c++) vlayer[c] = all[1 + c] / all[0];
  const int setv = (velmode == VEL_EXTRAPOLATE) && all[0] > 0.0;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (!(outside(x[i]) > 0.0)) continue;
    f[i][0] = f[i][1] = f[i][2] = 0.0;
    if (setv)
      for (int c = 0; c < 3; c++) v[i][c] = vlayer[c];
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
  }
  return 0.0;
}

/* ---------------------------------------------------------------------- */

void FixSPHOpen::write_restart(FILE *fp)
{
  double d[2] = {mass_out, n_out};
  int n = 2 * sizeof(double);
  if (comm->me == 0) {
    fwrite(&n, sizeof(int), 1, fp);
    fwrite(d, sizeof(double), 2, fp);
  }
}

void FixSPHOpen::restart(char *buf)
{
  auto *d = (double *) buf;
  mass_out = d[0];
  n_out = d[1];
}
