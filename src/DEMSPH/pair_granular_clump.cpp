/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   pair_style granular/clump (see doc/pair_granular_clump.rst)

   Each LAMMPS atom is a body: a single sphere or a two-sphere clump. The clump's
   per-atom data live in the custom array d2_clump (4 columns, fix property/atom):
   unit axis e and half centre distance a; atom->radius is the bounding radius R + a,
   so LAMMPS's size-based neighbor lists and neighbor history work unchanged.
------------------------------------------------------------------------- */

#include "pair_granular_clump.h"

#include "atom.h"
#include "citeme.h"
#include "comm.h"
#include "demsph_clump.h"
#include "demsph_material.h"
#include "demsph_styles.h"
#include "domain.h"
#include "error.h"
#include "fix.h"
#include "fix_dummy.h"
#include "fix_neigh_history.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

using namespace LAMMPS_NS;
using DEMSPH::ContactCoeffs;

static const char cite_demsph[] =
    "DEMSPH package (coupled DEM-SPH for saturated sand): doi:10.22060/ceej.2023.21590.7772\n\n"
    "@Article{Khalili2024,\n"
    " author = {Khalili, A. and Mahboubi, A. and Haji-Sotoudeh, M.},\n"
    " title = {Coupled {DEM-SPH} Modeling of Saturated Sand},\n"
    " journal = {Amirkabir Journal of Civil Engineering},\n"
    " year = 2024, volume = 55, number = 11,\n"
    " doi = {10.22060/ceej.2023.21590.7772}\n"
    "}\n\n";

// the sub-contact loop is inlined into compute(): it is the pair style's hot loop
#if defined(__GNUC__)
#define DEMSPH_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define DEMSPH_ALWAYS_INLINE inline
#endif

static constexpr int HISTSIZE = PairGranularClump::MAXSUB * PairGranularClump::NHIST;

/* ---------------------------------------------------------------------- */

PairGranularClump::PairGranularClump(LAMMPS *lmp) : Pair(lmp)
{
  if (lmp->citeme) lmp->citeme->add(cite_demsph);
  single_enable = 1;
  no_virial_fdotr_compute = 1;
  finitecutflag = 1;
  centroidstressflag = CENTROID_SAME;
  comm_forward = 3;
  beyond_contact = 0;
  nondefault_history_transfer = 1;
  single_extra = 4;
  svector = new double[single_extra];
  nextra = 2;
  pvector = new double[nextra];

  dt = update->dt;
  dtsafety = 0.5;
  clump = nullptr;
  sph = nullptr;
  maxsph = 0;
  coeffs = nullptr;
  filemix = nullptr;
  onerad_dynamic = onerad_frozen = maxrad_dynamic = maxrad_frozen = nullptr;
  freeze_group_bit = 0;
  contact_stats[0] = contact_stats[1] = 0.0;

  // placeholder so the history fix keeps its place in the fix list (before integrators)
  fix_history = nullptr;
  fix_dummy = dynamic_cast<FixDummy *>(
      modify->add_fix("NEIGH_HISTORY_CLUMP_DUMMY all DUMMY"));
  DEMSPH::ensure_dtguard(lmp);
}

/* ---------------------------------------------------------------------- */

PairGranularClump::~PairGranularClump()
{
  delete[] svector;
  delete[] pvector;
  memory->destroy(sph);
  if (modify->nfix) {
    if (!fix_history)
      modify->delete_fix("NEIGH_HISTORY_CLUMP_DUMMY");
    else
      modify->delete_fix("NEIGH_HISTORY_CLUMP");
  }
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(coeffs);
    memory->destroy(filemix);
    delete[] onerad_dynamic;
    delete[] onerad_frozen;
    delete[] maxrad_dynamic;
    delete[] maxrad_frozen;
  }
}

/* ----------------------------------------------------------------------
   sphere data of body i: centres of its spheres (+a e, -a e), sphere radius, count
------------------------------------------------------------------------- */

void PairGranularClump::sphere_data(const DEMSPH::ClumpView &cv, int i, double *s) const
{
  const int ns = cv.nspheres(i);
  cv.centre(i, 0, s);
  if (ns == 2)
    cv.centre(i, 1, s + 3);
  else
    s[3] = s[0], s[4] = s[1], s[5] = s[2];
  s[6] = cv.sphere_radius(i);
  s[7] = ns;
}

/* ----------------------------------------------------------------------
   all sphere-sphere contacts between bodies i and j (sphere data si, sj)
   returns the number of touching sub-contacts; fi = force on i, ti/tj torques on i/j
------------------------------------------------------------------------- */

DEMSPH_ALWAYS_INLINE int PairGranularClump::contact_pair(int i, int j, const double *si,
                                                         const double *sj, double *hist,
                                                         int hist_update, int want_energy,
                                                         double *fi, double *ti, double *tj,
                                                         double &energy,
                                                         std::vector<SubContact> *record)
{
  double **x = atom->x;
  double **v = atom->v;
  double **omega = atom->omega;
  const ContactCoeffs c = coeffs[atom->type[i]][atom->type[j]];    // copy: stays in registers
  const double dt = this->dt;
  const int ni = (si[7] > 1.5) ? 2 : 1, nj = (sj[7] > 1.5) ? 2 : 1;
  const double radsum = si[6] + sj[6];
  const double radsq = radsum * radsum;

  double meff = 0.0;    // only the dashpots need it
  if (c.zn > 0.0 || c.zt > 0.0) {
    const double *rmass = atom->rmass;
    const int *mask = atom->mask;
    meff = rmass[i] * rmass[j] / (rmass[i] + rmass[j]);
    if (mask[i] & freeze_group_bit) meff = rmass[j];
    if (mask[j] & freeze_group_bit) meff = rmass[i];
  }

  fi[0] = fi[1] = fi[2] = 0.0;
  ti[0] = ti[1] = ti[2] = 0.0;
  tj[0] = tj[1] = tj[2] = 0.0;
  energy = 0.0;
  int nsub = 0;
  const double *xi = x[i], *xj = x[j], *wi = omega[i], *wj = omega[j];

  DEMSPH::ContactResult res;
  for (int sa = 0; sa < ni; sa++) {
    const double *pa = si + 3 * sa;
    for (int sb = 0; sb < nj; sb++) {
      const double *pb = sj + 3 * sb;
      double *h = hist + NHIST * (2 * sa + sb);
      const double d[3] = {pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]};
      const double rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      if (rsq >= radsq || rsq == 0.0) {
        if (hist_update) h[0] = h[1] = h[2] = 0.0;
        continue;
      }
      const double r = sqrt(rsq);
      const double rinv = 1.0 / r;
      const double n[3] = {d[0] * rinv, d[1] * rinv, d[2] * rinv};
      const double delta = radsum - r;
      // contact point: middle of the overlap; lever arms from the body centres
      const double li = si[6] - 0.5 * delta;
      const double cpt[3] = {pa[0] - li * n[0], pa[1] - li * n[1], pa[2] - li * n[2]};
      const double ri[3] = {cpt[0] - xi[0], cpt[1] - xi[1], cpt[2] - xi[2]};
      const double rj[3] = {cpt[0] - xj[0], cpt[1] - xj[1], cpt[2] - xj[2]};  // for w_j x r_j
      const double vrel[3] = {
          v[i][0] + wi[1] * ri[2] - wi[2] * ri[1] - v[j][0] - (wj[1] * rj[2] - wj[2] * rj[1]),
          v[i][1] + wi[2] * ri[0] - wi[0] * ri[2] - v[j][1] - (wj[2] * rj[0] - wj[0] * rj[2]),
          v[i][2] + wi[0] * ri[1] - wi[1] * ri[0] - v[j][2] - (wj[0] * rj[1] - wj[1] * rj[0])};

      DEMSPH::linear_contact(n, delta, vrel, meff, dt, c, h, hist_update, want_energy, res);

      const double *F = res.f;
      if (record) {    // local_contacts() only (compute() passes none)
        SubContact sc;
        sc.i = i;
        sc.j = j;
        double ft2 = 0.0;
        for (int k = 0; k < 3; k++) {
          sc.point[k] = cpt[k];
          sc.normal[k] = n[k];
          sc.ft[k] = F[k] - res.fn * n[k];
          ft2 += sc.ft[k] * sc.ft[k];
        }
        sc.delta = delta;
        sc.fn = res.fn;
        sc.slip = (sqrt(ft2) >= (1.0 - 1.0e-9) * c.mu * fabs(res.fn)) ? 1 : 0;
        record->push_back(sc);
      }
      fi[0] += F[0];
      fi[1] += F[1];
      fi[2] += F[2];
      ti[0] += ri[1] * F[2] - ri[2] * F[1];
      ti[1] += ri[2] * F[0] - ri[0] * F[2];
      ti[2] += ri[0] * F[1] - ri[1] * F[0];
      energy += res.energy;
      nsub++;
    }
  }
  // torque on j: -sum (c - x_j) x F = -t_i - (x_i - x_j) x f_i  (c - x_j = c - x_i + x_i - x_j)
  if (nsub) {
    const double dx[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    tj[0] = -ti[0] - (dx[1] * fi[2] - dx[2] * fi[1]);
    tj[1] = -ti[1] - (dx[2] * fi[0] - dx[0] * fi[2]);
    tj[2] = -ti[2] - (dx[0] * fi[1] - dx[1] * fi[0]);
  }
  return nsub;
}

/* ---------------------------------------------------------------------- */

void PairGranularClump::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  const DEMSPH::ClumpView cv = geom.view(atom);
  clump = cv.cl;
  if (clump) comm->forward_comm(this);    // current axes of ghost clumps

  // sphere centres and radii of all local and ghost bodies, once per step
  const int nall = atom->nlocal + atom->nghost;
  if (nall > maxsph) {
    maxsph = atom->nmax;
    memory->destroy(sph);
    memory->create(sph, maxsph, 8, "pair:sph");
  }
  const int *type = atom->type;
  for (int i = 0; i < nall; i++)
    if (usedtype[type[i]]) sphere_data(cv, i, sph[i]);

  double **x = atom->x;
  double **f = atom->f;
  double **torque = atom->torque;
  double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;

  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  int **firsttouch = fix_history->firstflag;
  double **firsthistory = fix_history->firstvalue;

  // the force evaluation of run setup must not advance the springs (else "run N" and
  // "run N/2; run N/2" would differ by one increment)
  const int hist_update = update->setupflag ? 0 : 1;
  double nsub_total = 0.0, npair_total = 0.0;
  double fi[3], ti[3], tj[3], energy;
  // the sums the readers registered (demsph_tally.h): zero, then per grain-node contact
  const int tallybit = tallies.anybit;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  for (auto &t : tallies.list) t.sum[0] = t.sum[1] = 0.0;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    int *touch = firsttouch[i];
    double *allhistory = firsthistory[i];
    int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2], radi = radius[i];

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      double *hist = &allhistory[HISTSIZE * jj];
      const double dx = xi - x[j][0];
      const double dy = yi - x[j][1];
      const double dz = zi - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radsum = radi + radius[j];
      if (rsq >= radsum * radsum) {
        if (touch[jj] && hist_update) {
          touch[jj] = 0;
          for (int k = 0; k < HISTSIZE; k++) hist[k] = 0.0;
        }
        continue;
      }
      const int nsub = contact_pair(i, j, sph[i], sph[j], hist, hist_update, eflag, fi, ti, tj,
                                    energy);
      touch[jj] = (nsub > 0) ? 1 : 0;
      if (!nsub) continue;

      const double w = (newton_pair || j < nlocal) ? 1.0 : 0.5;
      nsub_total += w * nsub;
      npair_total += w;

      f[i][0] += fi[0];
      f[i][1] += fi[1];
      f[i][2] += fi[2];
      torque[i][0] += ti[0];
      torque[i][1] += ti[1];
      torque[i][2] += ti[2];
      if (newton_pair || j < nlocal) {
        f[j][0] -= fi[0];
        f[j][1] -= fi[1];
        f[j][2] -= fi[2];
        torque[j][0] += tj[0];
        torque[j][1] += tj[1];
        torque[j][2] += tj[2];
      }
      if (evflag)
        ev_tally_xyz(i, j, nlocal, newton_pair, energy, 0.0, fi[0], fi[1], fi[2], dx, dy, dz);
      if ((mask[i] | mask[j]) & tallybit)
        for (auto &t : tallies.list) {
          // the force on the node: -f_i if the node is j, f_i if it is i
          if ((mask[j] & t.nodebit) && (mask[i] & t.grainbit)) {
            if (newton_pair || j < nlocal) {
              const double fm[3] = {-fi[0], -fi[1], -fi[2]};
              DEMSPH::RadialTallies::add_force(t, x[j], tag[j], fm);
            }
          } else if ((mask[i] & t.nodebit) && (mask[j] & t.grainbit))
            DEMSPH::RadialTallies::add_force(t, x[i], tag[i], fi);
        }
    }
  }
  for (auto &t : tallies.list) t.stamp = update->ntimestep;
  pvector[0] = nsub_total;
  pvector[1] = npair_total;
}

/* ----------------------------------------------------------------------
   the touching sub-contacts of the current neighbor list, evaluated as single() does (the
   springs as stored, not advanced); with newton off a pair with a ghost is kept on the
   rank of the lower ID only
------------------------------------------------------------------------- */

void PairGranularClump::local_contacts(std::vector<SubContact> &out, int groupbit)
{
  out.clear();
  if (!list || !fix_history) return;
  const DEMSPH::ClumpView cv = geom.view(atom);
  clump = cv.cl;
  double **x = atom->x;
  double *radius = atom->radius;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  double si[8], sj[8], fi[3], ti[3], tj[3], energy;
  double hist[HISTSIZE];
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    if (!(mask[i] & groupbit)) continue;
    const int *jlist = list->firstneigh[i];
    const double *allhistory = fix_history->firstvalue[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!(mask[j] & groupbit)) continue;
      if (!newton_pair && j >= nlocal && tag[i] > tag[j]) continue;
      const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
      const double radsum = radius[i] + radius[j];
      if (dx * dx + dy * dy + dz * dz >= radsum * radsum) continue;
      memcpy(hist, &allhistory[HISTSIZE * jj], sizeof(hist));
      sphere_data(cv, i, si);
      sphere_data(cv, j, sj);
      contact_pair(i, j, si, sj, hist, 0, 1, fi, ti, tj, energy, &out);
    }
  }
}

/* ----------------------------------------------------------------------
   pair_style granular/clump [dtcheck error|warn|no] [dtsafety S] [property NAME|none]
------------------------------------------------------------------------- */

void PairGranularClump::settings(int narg, char **arg)
{
  // every setting back to its default: re-issuing the style keeps nothing of the last one
  dtlimits.mode = DEMSPH::DTCHECK_ERROR;
  dtsafety = 0.5;
  geom.reset();

  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "dtcheck") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "pair_style granular/clump dtcheck", error);
      dtlimits.mode = DEMSPH::parse_dtcheck(lmp, "pair_style granular/clump", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "dtsafety") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "pair_style granular/clump dtsafety", error);
      dtsafety = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (dtsafety <= 0.0 || dtsafety > 1.0)
        error->all(FLERR, "Illegal pair_style granular/clump dtsafety value {}: must be in (0,1]", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "property") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "pair_style granular/clump property", error);
      geom.parse(arg[iarg + 1]);
      iarg += 2;
    } else
      error->all(FLERR, "Unknown pair_style granular/clump keyword {}", arg[iarg]);
  }
}

/* ---------------------------------------------------------------------- */

void PairGranularClump::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  memory->create(coeffs, n + 1, n + 1, "pair:coeffs");
  memory->create(filemix, n + 1, n + 1, "pair:filemix");
  for (int i = 0; i <= n; i++)
    for (int j = 0; j <= n; j++) {
      setflag[i][j] = 0;
      filemix[i][j] = 0;
      coeffs[i][j] = {0.0, 0.0, 0.0, 0.0, 0.0};
    }
  onerad_dynamic = new double[n + 1];
  onerad_frozen = new double[n + 1];
  maxrad_dynamic = new double[n + 1];
  maxrad_frozen = new double[n + 1];
}

/* ----------------------------------------------------------------------
   pair_coeff I J kn KN kt KT mu MU [dampn Z] [dampt Z]
   pair_coeff * * file FILE mat_1 ... mat_ntypes   (NULL = leave type unset)
------------------------------------------------------------------------- */

void PairGranularClump::coeff(int narg, char **arg)
{
  if (narg < 3) utils::missing_cmd_args(FLERR, "pair_coeff granular/clump", error);
  if (!allocated) allocate();
  const int ntypes = atom->ntypes;

  if (strcmp(arg[2], "file") == 0) {
    if (strcmp(arg[0], "*") != 0 || strcmp(arg[1], "*") != 0)
      error->all(FLERR, "pair_coeff granular/clump file form must be pair_coeff * * file FILE mat ...");
    if (narg != 4 + ntypes)
      error->all(FLERR, "pair_coeff granular/clump file needs one material name per atom type ({}), got {}",
                 ntypes, narg - 4);
    for (int t = 1; t <= ntypes; t++) {
      if (strcmp(arg[3 + t], "NULL") == 0) continue;
      auto mat = DEMSPH::read_material(lmp, arg[3], arg[3 + t], "pair granular/clump");
      coeffs[t][t] = mat.c;
      setflag[t][t] = 1;
    }
    // the mixed pairs of the named types are set here too (not left to init_one): pair
    // hybrid maps a type pair to a sub-style only where that style's setflag is set, so
    // with a second sub-style that covers every pair (sph/porous, zero) unset mixed pairs
    // such as grain-membrane went to that style alone and had no contact at all.  A pair
    // set explicitly (pair_coeff I J ...) is kept; a file-mixed pair is mixed again at
    // every init_one, as an unset one would be
    for (int t = 1; t <= ntypes; t++)
      for (int u = t + 1; u <= ntypes; u++) {
        if (strcmp(arg[3 + t], "NULL") == 0 || strcmp(arg[3 + u], "NULL") == 0) continue;
        if (setflag[t][u] && !filemix[t][u]) continue;
        coeffs[t][u] = coeffs[u][t] = DEMSPH::mix_coeffs(coeffs[t][t], coeffs[u][u]);
        setflag[t][u] = 1;
        filemix[t][u] = 1;
      }
    return;
  }

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, ntypes, jlo, jhi, error);

  // the one parser of the contact coefficients (shared with fix wall/clump)
  ContactCoeffs c;
  const int used = DEMSPH::parse_contact_coeffs(lmp, narg, arg, 2, "pair_coeff granular/clump", c);
  if (2 + used < narg) error->all(FLERR, "Unknown pair_coeff granular/clump keyword {}", arg[2 + used]);

  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      coeffs[i][j] = coeffs[j][i] = c;
      setflag[i][j] = 1;
      filemix[i][j] = 0;
      count++;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients");
}

/* ---------------------------------------------------------------------- */

void PairGranularClump::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Pair granular/clump requires atom attributes radius, rmass, omega, torque "
               "(atom_style sphere)");
  if (comm->ghost_velocity == 0)
    error->all(FLERR, "Pair granular/clump requires ghost atoms store velocity: use comm_modify vel yes");
  if (domain->dimension != 3) error->all(FLERR, "Pair granular/clump requires a 3d simulation");

  // the clump geometry: an error if the array is missing, unless "property none" says
  // explicitly that every atom is a single sphere
  geom.init(lmp, true);
  check_clump_data();

  neighbor->add_request(this, NeighConst::REQ_SIZE | NeighConst::REQ_HISTORY);
  dt = update->dt;
  const int nt = atom->ntypes;
  usedtype.assign(nt + 1, 0);
  for (int t = 1; t <= nt; t++)
    for (int u = 1; u <= nt; u++)
      if (setflag[t][u] || setflag[u][t]) usedtype[t] = 1;

  if (fix_history == nullptr) {
    // fixed ID (as pair granular): a restart file's history is found again whatever number
    // of pair styles the reading process created before
    // NEIGH_HISTORY/CLUMP: LAMMPS's FixNeighHistory with restart files of the write_restart
    // command that keep every contact's history (fix_neigh_history_clump.h)
    auto cmd = fmt::format("NEIGH_HISTORY_CLUMP all NEIGH_HISTORY/CLUMP {}", HISTSIZE);
    fix_history = dynamic_cast<FixNeighHistory *>(
        modify->replace_fix("NEIGH_HISTORY_CLUMP_DUMMY", cmd, 1));
    fix_history->pair = this;
  } else {
    fix_history = dynamic_cast<FixNeighHistory *>(
        modify->get_fix_by_id("NEIGH_HISTORY_CLUMP"));
    if (!fix_history) error->all(FLERR, "Could not find pair granular/clump fix neigh history");
  }

  auto fixlist = modify->get_fix_by_style("^freeze");
  if (fixlist.size() > 1) error->all(FLERR, "Only one fix freeze command at a time allowed");
  freeze_group_bit = fixlist.empty() ? 0 : fixlist.front()->groupbit;

  for (const auto &ifix : modify->get_fix_list())
    if (ifix->rigid_flag)
      error->all(FLERR, "Pair granular/clump does not work with fix {} (a clump is one atom: "
                 "use fix nve/clump)", ifix->style);

  const int ntypes = atom->ntypes;
  double *radius = atom->radius;
  int *mask = atom->mask;
  int *type = atom->type;
  for (int t = 1; t <= ntypes; t++) onerad_dynamic[t] = onerad_frozen[t] = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (mask[i] & freeze_group_bit)
      onerad_frozen[type[i]] = MAX(onerad_frozen[type[i]], radius[i]);
    else
      onerad_dynamic[type[i]] = MAX(onerad_dynamic[type[i]], radius[i]);
  }
  MPI_Allreduce(&onerad_dynamic[1], &maxrad_dynamic[1], ntypes, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&onerad_frozen[1], &maxrad_frozen[1], ntypes, MPI_DOUBLE, MPI_MAX, world);
}

/* ----------------------------------------------------------------------
   every clump atom must carry a unit axis and 0 <= a < radius
------------------------------------------------------------------------- */

void PairGranularClump::check_clump_data()
{
  if (geom.spheres_only()) return;
  double **cl = atom->darray[geom.array_index()];
  const char *clump_name = geom.property().c_str();
  double *radius = atom->radius;
  tagint *tag = atom->tag;
  tagint bad[2] = {0, 0};    // first atom with bad half-length, with bad axis
  // only the bodies of the types this style sees (in pair hybrid, not e.g. SPH particles)
  const int ntypes = atom->ntypes;
  std::vector<int> seen(ntypes + 1, 0);
  for (int t = 1; t <= ntypes; t++)
    for (int u = 1; u <= ntypes; u++)
      if (setflag[MIN(t, u)][MAX(t, u)]) seen[t] = 1;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!seen[atom->type[i]]) continue;
    const double a = cl[i][3];
    if ((a < 0.0 || a >= radius[i]) && !bad[0]) bad[0] = tag[i];
    if (a > 0.0) {
      const double e2 = cl[i][0] * cl[i][0] + cl[i][1] * cl[i][1] + cl[i][2] * cl[i][2];
      if (fabs(e2 - 1.0) > 1.0e-6 && !bad[1]) bad[1] = tag[i];
    }
  }
  tagint allbad[2];
  MPI_Allreduce(bad, allbad, 2, MPI_LMP_TAGINT, MPI_MAX, world);
  if (allbad[0])
    error->all(FLERR, "Pair granular/clump: atom {} has clump half-length d2_{}[4] outside "
               "[0, radius): set the clump geometry with set_clump", allbad[0], clump_name);
  if (allbad[1])
    error->all(FLERR, "Pair granular/clump: clump atom {} has no unit axis in d2_{}[1-3]: set the "
               "orientation with set_clump (axis keyword) or the data file", allbad[1], clump_name);
}

/* ---------------------------------------------------------------------- */

double PairGranularClump::init_one(int i, int j)
{
  if (setflag[i][j] == 0 || filemix[i][j]) {
    if (!setflag[i][i] || !setflag[j][j])
      error->all(FLERR, "Pair granular/clump coefficients for types {} {} are not set", i, j);
    coeffs[i][j] = DEMSPH::mix_coeffs(coeffs[i][i], coeffs[j][j]);
    did_mix = true;
  } else
    did_mix = false;
  coeffs[j][i] = coeffs[i][j];

  // cutoff: largest bounding radii of the two types (frozen-frozen pairs do not interact)
  double cutoff = 0.0;
  if ((maxrad_dynamic[i] > 0.0 && maxrad_dynamic[j] > 0.0) ||
      (maxrad_dynamic[i] > 0.0 && maxrad_frozen[j] > 0.0) ||
      (maxrad_frozen[i] > 0.0 && maxrad_dynamic[j] > 0.0)) {
    cutoff = maxrad_dynamic[i] + maxrad_dynamic[j];
    cutoff = MAX(cutoff, maxrad_frozen[i] + maxrad_dynamic[j]);
    cutoff = MAX(cutoff, maxrad_dynamic[i] + maxrad_frozen[j]);
  }
  return cutoff;
}

/* ----------------------------------------------------------------------
   stable time step guard.  A contact point of body i at lever arm r moves under a contact
   force F with acceleration F w_i, w_i = 1/m_i + r^2/I_i (translation plus rotation):
   we take the larger of (bounding radius)^2 / I_perp and (sphere radius)^2 / I_axis, which
   gives 3.5/m for a sphere and 3.8/m for the 80 % clump.  One contact of stiffness k between bodies i and j is then an
   oscillator of frequency sqrt(k (w_i + w_j)), and velocity Verlet is stable for
   dt < dt_crit = 2 / sqrt(k_max (w_i + w_j)); we bound w_i + w_j by 2 w_max.
   A body with z contacts lowers the limit by up to sqrt(z): hence dtsafety (default 0.5).
   Cundall local damping alpha of the body's integrator multiplies w by (1 + alpha) (the
   damped Verlet limit, DEMSPH::damped_step_factor).
   Bodies that no time-integrating fix moves (and frozen ones) are walls: w = 0.
------------------------------------------------------------------------- */

void PairGranularClump::timestep_limit()
{
  dtlimits.clear();
  double wmax = 0.0;
  // bodies that some fix integrates (all of them if none does, e.g. before the integrator
  // is defined); a body no fix moves is a wall, as one in a fix freeze group
  int moving_bits = 0;
  for (const auto &ifix : modify->get_fix_list())
    if (ifix->time_integrate) moving_bits |= ifix->groupbit;
  if (!moving_bits) moving_bits = ~0;
  // Cundall local damping alpha of a body's integrator lowers its stable step by
  // 1/sqrt(1 + alpha) (DEMSPH::damped_step_factor): folded into w as w (1 + alpha)
  const DEMSPH::Damping damping = DEMSPH::damping_of_integrators(lmp);
  double **cl = geom.view(atom).cl;
  double amax = 0.0;    // the damping of the most agile (damped) body
  for (int i = 0; i < atom->nlocal; i++) {
    if ((atom->mask[i] & freeze_group_bit) || atom->rmass[i] <= 0.0) continue;
    if (!(atom->mask[i] & moving_bits)) continue;    // no fix moves it: a wall
    // only bodies this style sees (in pair hybrid, e.g. not the SPH particles)
    if (!setflag[atom->type[i]][atom->type[i]]) continue;
    // rotation about a perpendicular axis: lever arm up to r (the tips); about the clump
    // axis: up to the sphere radius r - a
    const double alpha = damping.of(atom->mask[i]);
    const double w = DEMSPH::contact_mobility(atom->rmass[i], atom->radius[i], cl ? cl[i][3] : 0.0, alpha);
    if (w > wmax) wmax = w, amax = alpha;
  }
  struct {
    double w;
    int rank;
  } mine = {wmax, comm->me}, all;
  MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE_INT, MPI_MAXLOC, world);
  const double allmax = all.w;
  MPI_Bcast(&amax, 1, MPI_DOUBLE, all.rank, world);
  double kmax = 0.0;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) kmax = MAX(kmax, MAX(coeffs[i][j].kn, coeffs[i][j].kt));
  if (allmax <= 0.0 || kmax <= 0.0) return;
  const double dtcrit = 2.0 / sqrt(2.0 * kmax * allmax);
  dtlimits.add(dtsafety * dtcrit,
               fmt::format("contact springs, dtsafety {:.3g} x 2/sqrt(2 k_max w_max) with k_max = "
                           "{:.6g}, w_max = (1/m + r^2/I)(1 + alpha) of the most agile body = "
                           "{:.6g} (its Cundall damping alpha = {:.3g})",
                           dtsafety, kmax, allmax, amax));
}

/* ---------------------------------------------------------------------- */

void PairGranularClump::setup()
{
  dt = update->dt;
  timestep_limit();    // read and checked by the DEMSPH time-step guard (fix DEMSPH_DTGUARD)
}

/* ---------------------------------------------------------------------- */

void PairGranularClump::reset_dt()
{
  dt = update->dt;
}

/* ---------------------------------------------------------------------- */

void PairGranularClump::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (setflag[i][j]) fwrite(&coeffs[i][j], sizeof(ContactCoeffs), 1, fp);
    }
}

void PairGranularClump::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  const int me = comm->me;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (setflag[i][j]) {
        if (me == 0) utils::sfread(FLERR, &coeffs[i][j], sizeof(ContactCoeffs), 1, fp, nullptr, error);
        MPI_Bcast(&coeffs[i][j], 5, MPI_DOUBLE, 0, world);
        coeffs[j][i] = coeffs[i][j];
        }
    }
}

void PairGranularClump::write_restart_settings(FILE *fp)
{
  fwrite(&dtlimits.mode, sizeof(int), 1, fp);
  fwrite(&dtsafety, sizeof(double), 1, fp);
  const std::string &name = geom.given_name();
  int n = name.size() + 1;
  fwrite(&n, sizeof(int), 1, fp);
  fwrite(name.c_str(), sizeof(char), n, fp);
  const int ex = geom.is_explicit() ? 1 : 0;
  fwrite(&ex, sizeof(int), 1, fp);
}

void PairGranularClump::read_restart_settings(FILE *fp)
{
  int n = 0, ex = 0;
  if (comm->me == 0) {
    utils::sfread(FLERR, &dtlimits.mode, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &dtsafety, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &n, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&dtlimits.mode, 1, MPI_INT, 0, world);
  MPI_Bcast(&dtsafety, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&n, 1, MPI_INT, 0, world);
  std::vector<char> name(n);
  if (comm->me == 0) {
    utils::sfread(FLERR, name.data(), sizeof(char), n, fp, nullptr, error);
    utils::sfread(FLERR, &ex, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(name.data(), n, MPI_CHAR, 0, world);
  MPI_Bcast(&ex, 1, MPI_INT, 0, world);
  geom.restore(std::string(name.data()), ex != 0);
}

/* ----------------------------------------------------------------------
   force between bodies i and j without touching the contact history
   svector: fx fy fz on i, number of touching sub-contacts
------------------------------------------------------------------------- */

double PairGranularClump::single(int i, int j, int /*itype*/, int /*jtype*/, double rsq,
                                 double /*factor_coul*/, double /*factor_lj*/, double &fforce)
{
  fforce = 0.0;
  for (int k = 0; k < single_extra; k++) svector[k] = 0.0;
  const double radsum = atom->radius[i] + atom->radius[j];
  if (rsq >= radsum * radsum) return 0.0;

  // find the history of this pair in i's neighbor list (without modifying it)
  double zero[HISTSIZE] = {0.0};
  double hist[HISTSIZE];
  memcpy(hist, zero, sizeof(hist));
  int *jlist = list->firstneigh[i];
  const int jnum = list->numneigh[i];
  for (int jj = 0; jj < jnum; jj++)
    if ((jlist[jj] & NEIGHMASK) == j) {
      memcpy(hist, &fix_history->firstvalue[i][HISTSIZE * jj], sizeof(hist));
      break;
    }
  const DEMSPH::ClumpView cv = geom.view(atom);
  clump = cv.cl;
  double si[8], sj[8], fi[3], ti[3], tj[3], energy;
  sphere_data(cv, i, si);
  sphere_data(cv, j, sj);
  const int nsub = contact_pair(i, j, si, sj, hist, 0, 1, fi, ti, tj, energy);
  double **x = atom->x;
  const double d[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
  if (rsq > 0.0) fforce = (fi[0] * d[0] + fi[1] * d[1] + fi[2] * d[2]) / rsq;
  svector[0] = fi[0];
  svector[1] = fi[1];
  svector[2] = fi[2];
  svector[3] = nsub;
  return energy;
}

/* ----------------------------------------------------------------------
   history of sub-contact (a,b) of i-j is sub-contact (b,a) of j-i, with the
   tangential spring (global frame) negated
------------------------------------------------------------------------- */

void PairGranularClump::transfer_history(double *source, double *target, int, int)
{
  for (int sa = 0; sa < 2; sa++)
    for (int sb = 0; sb < 2; sb++)
      for (int k = 0; k < NHIST; k++)
        target[NHIST * (2 * sb + sa) + k] = -source[NHIST * (2 * sa + sb) + k];
}

/* ---------------------------------------------------------------------- */

int PairGranularClump::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  // only the atoms of this style's types (the receiver skips the same ones: a ghost's type
  // is its owner's)
  const int *type = atom->type;
  int m = 0;
  for (int k = 0; k < n; k++) {
    if (!usedtype[type[list[k]]]) continue;
    const double *c = clump[list[k]];
    buf[m++] = c[0];
    buf[m++] = c[1];
    buf[m++] = c[2];
  }
  return m;
}

void PairGranularClump::unpack_forward_comm(int n, int first, double *buf)
{
  const int *type = atom->type;
  int m = 0;
  for (int i = first; i < first + n; i++) {
    if (!usedtype[type[i]]) continue;
    clump[i][0] = buf[m++];
    clump[i][1] = buf[m++];
    clump[i][2] = buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

void *PairGranularClump::extract(const char *str, int &dim)
{
  dim = 0;
  if (strcmp(str, DEMSPH::ClumpGeometry::EXTRACT_KEY) == 0) return (void *) &geom;
  if (strcmp(str, DEMSPH::DtLimits::EXTRACT_KEY) == 0) return (void *) &dtlimits;
  if (strcmp(str, DEMSPH::RadialTallies::EXTRACT_KEY) == 0) return (void *) &tallies;
  // the mixed coefficients per type pair (ContactCoeffs **, [itype][jtype], after init_one)
  if (strcmp(str, "demsph:contact_coeffs") == 0) {
    dim = 2;
    return (void *) coeffs;
  }
  return nullptr;
}

/* ---------------------------------------------------------------------- */

double PairGranularClump::memory_usage()
{
  return Pair::memory_usage() + (double) maxsph * 8 * sizeof(double);
}
