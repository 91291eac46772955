/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: fix sph/drag (see doc/fix_sph_drag.rst)

   For every grain point s (the centre of a grain atom, or each sphere centre of a clump), with
   the one interpolation convention of the DEMSPH styles (demsph_interp.h):
     S_s   = sum_j omega_j W(x_s - x_j),  omega_j = m_j / rhobar_j   (fluid and boundary
             particles j: a fixed boundary particle brings the wall's velocity, zero)
     phi_j = omega_j W(x_s - x_j) / S_s                               (Shepard weights)
     u_s   = sum_j phi_j v_j,  eps_s = sum_j phi_j eps_j  (clamped to [epsclamp, 1])
     w     = u_s - v_s,  F_s = V_s coef(eps_s, |w|, d) w                (demsph_drag.h)
   A grain point beyond the plane of a fix sph/open (in the outside, where the pore pressure
   is prescribed) has no drag (open skip, the default): the outside is the reservoir of an
   ideal drained platen, whose fluid is kinematic and whose reactions would be discarded.
   The grain gets F_s (and r_s x F_s about its centre), fluid particle j gets -phi_j F_s:
   sum_j phi_j = 1, so the interaction forces add up to zero to round-off.  Reactions on
   ghost fluid particles go to their owners by reverse communication.

   Virial: each grain point - fluid particle pair (s, j) exchanges f_sj = phi_j F_s, so the
   fix's virial is sum_(s,j) (x_s - x_j) (x) phi_j F_s, with x_s the application point of the
   grain point (the centre, or the sphere centre with apply spheres).  The rank that owns the
   grain tallies the whole pair in the global virial; per atom, half goes to the grain and
   half to the fluid particle (to its owner by the reverse communication).

   The pressure-gradient (buoyancy) force -V grad p is not applied here: pair sph/porous
   gives it to every grain (the grains' share of the mixture pressure force, with the exact
   reaction on the SPH particles), and adding it again would count it twice.

   Time-step guard (explicit drag): the linearised coupling dv/dt = -A v has, by
   Gershgorin, |lambda| <= 2 max(K_s / m_k, sum_s phi_js K_s / m_j) with K_s = V_s slope, and
   explicit integration is stable for dt |lambda| < 2, hence
     dt_drag = min( m_k / K_s , m_j / sum_s phi_js K_s ).
------------------------------------------------------------------------- */

#include "fix_sph_drag.h"

#include "atom.h"
#include "citeme.h"
#include "comm.h"
#include "demsph_clump.h"
#include "demsph_drag.h"
#include "demsph_interp.h"
#include "demsph_dtguard.h"
#include "error.h"
#include "fix_sph_open.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "pair.h"
#include "pair_sph_porous.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static const char cite_sun2013[] =
    "fix sph/drag (DEMSPH): doi:10.1016/j.jcp.2013.04.019\n\n"
    "@Article{Sun2013,\n"
    " author = {Sun, X. and Sakai, M. and Yamada, Y.},\n"
    " title = {Three-dimensional simulation of a solid-liquid flow by the {DEM-SPH} method},\n"
    " journal = {Journal of Computational Physics},\n"
    " year = 2013, volume = 248, pages = {147--176},\n"
    " doi = {10.1016/j.jcp.2013.04.019}\n"
    "}\n\n";

/* ----------------------------------------------------------------------
   fix ID group sph/drag [mu MU] [rhof RHO] [apply centre|spheres]
                         [diameter equivalent|sphere] [epsclamp E]
                         [transition sharp|smooth] [property NAME|none]
                         [dtcheck error|warn|no] [open skip|keep]
------------------------------------------------------------------------- */

FixSPHDrag::FixSPHDrag(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), pair(nullptr), kernel(nullptr), role(nullptr), list(nullptr),
    nmax(0), react(nullptr), fdrag(nullptr), nbuf(0)
{
  if (lmp->citeme) lmp->citeme->add(cite_sun2013);
  mu = rhof = 0.0;
  mu_set = rhof_set = 0;
  apply_spheres = 0;
  diam_equivalent = 1;
  epsclamp = 0.3;
  transition = DEMSPH::DRAG_SHARP;
  dtcheck = DEMSPH::DTCHECK_ERROR;
  warned = 0;
  open_skip = 1;
  idx_rho = idx_eps = -1;
  every = 1;
  idx_dhold = -1;
  hold_ready = 0;

  int iarg = 3;
  while (iarg < narg) {
    if (iarg + 2 > narg) error->all(FLERR, "Fix sph/drag keyword {} needs a value", arg[iarg]);
    const char *kw = arg[iarg];
    const char *val = arg[iarg + 1];
    if (strcmp(kw, "mu") == 0) {
      mu = utils::numeric(FLERR, val, false, lmp);
      if (mu <= 0.0) error->all(FLERR, "Illegal fix sph/drag mu {}: must be > 0", val);
      mu_set = 1;
    } else if (strcmp(kw, "rhof") == 0) {
      rhof = utils::numeric(FLERR, val, false, lmp);
      if (rhof <= 0.0) error->all(FLERR, "Illegal fix sph/drag rhof {}: must be > 0", val);
      rhof_set = 1;
    } else if (strcmp(kw, "apply") == 0) {
      if (strcmp(val, "centre") == 0 || strcmp(val, "center") == 0) apply_spheres = 0;
      else if (strcmp(val, "spheres") == 0) apply_spheres = 1;
      else error->all(FLERR, "Illegal fix sph/drag apply {}: must be centre or spheres", val);
    } else if (strcmp(kw, "diameter") == 0) {
      if (strcmp(val, "equivalent") == 0) diam_equivalent = 1;
      else if (strcmp(val, "sphere") == 0) diam_equivalent = 0;
      else error->all(FLERR, "Illegal fix sph/drag diameter {}: must be equivalent or sphere", val);
    } else if (strcmp(kw, "epsclamp") == 0) {
      epsclamp = utils::numeric(FLERR, val, false, lmp);
      if (epsclamp <= 0.0 || epsclamp >= 1.0)
        error->all(FLERR, "Illegal fix sph/drag epsclamp {}: must be in (0,1)", val);
    } else if (strcmp(kw, "transition") == 0) {
      if (strcmp(val, "sharp") == 0) transition = DEMSPH::DRAG_SHARP;
      else if (strcmp(val, "smooth") == 0) transition = DEMSPH::DRAG_SMOOTH;
      else error->all(FLERR, "Illegal fix sph/drag transition {}: must be sharp or smooth", val);
    } else if (strcmp(kw, "dtcheck") == 0) {
      dtcheck = DEMSPH::parse_dtcheck(lmp, "fix sph/drag", val);
    } else if (strcmp(kw, "property") == 0) {
      geom.parse(val);
    } else if (strcmp(kw, "open") == 0) {
      if (strcmp(val, "skip") == 0) open_skip = 1;
      else if (strcmp(val, "keep") == 0) open_skip = 0;
      else error->all(FLERR, "Illegal fix sph/drag open {}: must be skip or keep", val);
    } else
      error->all(FLERR, "Unknown fix sph/drag keyword {}", kw);
    iarg += 2;
  }

  if (!atom->rmass_flag || !atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Fix sph/drag requires atom_style sphere (rmass, radius, omega, torque)");

  vector_flag = 1;
  size_vector = 10;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 5;
  peratom_freq = 1;
  comm_reverse = 10;
  comm_size = 4;
  // virial of the drag pairs, in the thermo pressure by default (fix_modify virial no: out)
  virial_global_flag = virial_peratom_flag = 1;
  thermo_virial = 1;
  totals_done = 0;
  for (double &t : totals) t = 0.0;
  for (double &t : totals_all) t = 0.0;
  grow();
}

FixSPHDrag::~FixSPHDrag()
{
  memory->destroy(react);
  memory->destroy(fdrag);
}

// the time-step guard fix of the DEMSPH styles (never created from the constructor)
void FixSPHDrag::post_constructor()
{
  DEMSPH::ensure_dtguard(lmp);
}

int FixSPHDrag::setmask()
{
  return POST_FORCE;
}

/* ---------------------------------------------------------------------- */

void FixSPHDrag::grow()
{
  if (atom->nmax <= nmax) return;
  nmax = atom->nmax;
  memory->destroy(react);
  memory->destroy(fdrag);
  memory->create(react, nmax, 10, "sph/drag:react");
  memory->create(fdrag, nmax, 5, "sph/drag:fdrag");
  array_atom = fdrag;
  for (int i = 0; i < nmax; i++)
    for (int k = 0; k < 5; k++) fdrag[i][k] = 0.0;
}

void FixSPHDrag::init()
{
  pair = dynamic_cast<PairSPHPorous *>(force->pair_match("sph/porous", 0));
  if (!pair) error->all(FLERR, "Fix sph/drag requires pair_style sph/porous (alone or in hybrid/overlay)");
  int dim;
  kernel = (const DEMSPH::WendlandC2 *) pair->extract("kernel", dim);
  role = (const int *) pair->extract("role", dim);
  if (!kernel || !role) error->all(FLERR, "Fix sph/drag: pair sph/porous is not set up");
  if (!mu_set) {
    mu = *(double *) pair->extract("mu", dim);
    if (mu <= 0.0)
      error->all(FLERR, "Fix sph/drag: pair sph/porous has mu = {} (lambda given): set fix sph/drag mu > 0", mu);
  }
  if (!rhof_set) rhof = *(double *) pair->extract("rho0", dim);
  if (!comm->ghost_velocity) error->all(FLERR, "Fix sph/drag requires comm_modify vel yes");

  int flag, cols;
  idx_rho = atom->find_custom("demsph_rhobar", flag, cols);
  idx_eps = atom->find_custom("demsph_eps", flag, cols);
  if (idx_rho < 0 || idx_eps < 0) error->all(FLERR, "Fix sph/drag requires the per-atom fields of pair sph/porous");
  // the coupling interval of the pair: the drag is evaluated on the pair's full steps (when
  // its fields are fresh) and held in between
  every = *(int *) pair->extract("every", dim);
  hold_ready = 0;
  idx_dhold = -1;
  if (every > 1) {
    idx_dhold = atom->find_custom("demsph_dhold", flag, cols);
    if (idx_dhold < 0 || flag != 1 || cols != 6)
      error->all(FLERR, "Fix sph/drag: pair sph/porous every {} but no per-atom array d2_demsph_dhold", every);
  }
  geom.init(lmp, true);

  // the group must hold grains (role solid) and nothing else
  int bad = 0, nsolid = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    if (role[atom->type[i]] == PairSPHPorous::SOLID) nsolid++;
    else bad++;
  }
  int all[2], loc[2] = {bad, nsolid};
  MPI_Allreduce(loc, all, 2, MPI_INT, MPI_SUM, world);
  if (all[0])
    error->all(FLERR, "Fix sph/drag group {} contains {} atoms whose type is not a solid of pair sph/porous",
               group->names[igroup], all[0]);
  if (!all[1]) error->all(FLERR, "Fix sph/drag group {} contains no grains", group->names[igroup]);

  // open boundaries: grain points beyond their planes get no drag (open skip)
  opens.clear();
  if (open_skip)
    for (auto *f : modify->get_fix_by_style("^sph/open$")) {
      auto *fo = dynamic_cast<FixSPHOpen *>(f);
      if (fo) opens.push_back(fo);
    }

  // no list of its own: the fix reads pair sph/porous's full list (cutoff 2h + a_max for
  // grain-fluid pairs), built every step before the pair and this fix run, at no extra cost
}

void FixSPHDrag::setup(int vflag)
{
  warned = 0;
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

void FixSPHDrag::post_force(int vflag)
{
  v_init(vflag);
  // pair sph/porous every N > 1: between its full evaluations the drag of the last one is
  // added again (force and torque per owned atom); outputs are those of that evaluation
  if (every > 1 && hold_ready && !update->setupflag && update->ntimestep % every != 0) {
    double **fa = atom->f;
    double **ta = atom->torque;
    double **dh = atom->darray[idx_dhold];
    for (int i = 0; i < atom->nlocal; i++) {
      fa[i][0] += dh[i][0];
      fa[i][1] += dh[i][1];
      fa[i][2] += dh[i][2];
      ta[i][0] += dh[i][3];
      ta[i][1] += dh[i][4];
      ta[i][2] += dh[i][5];
    }
    return;
  }
  grow();
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **torque = atom->torque;
  double *rmass = atom->rmass;
  int *type = atom->type;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  double *rho = atom->dvector[idx_rho];
  double *eps = atom->dvector[idx_eps];
  const auto cv = geom.view(atom);
  comm_size = vflag_atom ? 10 : 4;

  for (int i = 0; i < nall; i++)
    for (int k = 0; k < comm_size; k++) react[i][k] = 0.0;
  for (int i = 0; i < nlocal; i++)
    for (int k = 0; k < 5; k++) fdrag[i][k] = 0.0;
  for (double &t : totals) t = 0.0;
  double dt_grain = 1.0e300;

  list = pair->list;
  if (!list) error->all(FLERR, "Fix sph/drag: pair sph/porous has no neighbor list");
  const double cutsq = kernel->cutsq;
  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    if (!(mask[i] & groupbit)) continue;
    const double vol = cv.volume(i);
    const double d = diam_equivalent ? cbrt(6.0 * vol / DEMSPH::PI) : 2.0 * cv.sphere_radius(i);
    const int npt = apply_spheres ? cv.nspheres(i) : 1;
    const double vpt = vol / npt;
    int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double ftot[3] = {0.0, 0.0, 0.0}, ttot[3] = {0.0, 0.0, 0.0}, epsum = 0.0, wsum = 0.0;
    int nwith = 0;

    for (int s = 0; s < npt; s++) {
      // the point: centre, or sphere centre x +/- a e with its lever arm r
      double r[3] = {0.0, 0.0, 0.0};
      if (npt == 2) cv.offset(i, s, r);
      const double xs[3] = {x[i][0] + r[0], x[i][1] + r[1], x[i][2] + r[2]};
      if (beyond_open(xs)) {
        totals[10] += 1.0;
        continue;
      }

      // pass 1: Shepard sums; the fluid neighbours and their weights are kept for pass 2
      double S = 0.0, u[3] = {0.0, 0.0, 0.0}, e = 0.0;
      nbuf = 0;
      for (int jj = 0; jj < jnum; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        const int rj = role[type[j]];
        if (rj != PairSPHPorous::FLUID && rj != PairSPHPorous::BOUNDARY) continue;
        const double dx = xs[0] - x[j][0], dy = xs[1] - x[j][1], dz = xs[2] - x[j][2];
        const double rsq = dx * dx + dy * dy + dz * dz;
        if (rsq >= cutsq) continue;
        const double wv = DEMSPH::interp_volume(rmass[j], rho[j]) * kernel->w(sqrt(rsq));
        S += wv;
        u[0] += wv * v[j][0];
        u[1] += wv * v[j][1];
        u[2] += wv * v[j][2];
        e += wv * eps[j];
        if (nbuf == (int) jbuf.size()) {
          jbuf.resize(2 * nbuf + 64);
          wbuf.resize(2 * nbuf + 64);
        }
        jbuf[nbuf] = j;
        wbuf[nbuf++] = wv;
      }
      if (S <= 0.0) continue;    // no fluid around this grain point: no drag
      const double invS = 1.0 / S;
      e *= invS;
      if (e < epsclamp) {
        e = epsclamp;
        totals[8] += 1.0;
      } else if (e > 1.0)
        e = 1.0;
      // slip velocity w = u_f - v_point, v_point = v + omega x r
      double vp[3];
      cv.point_velocity(i, r, vp);
      const double w[3] = {u[0] * invS - vp[0], u[1] * invS - vp[1], u[2] * invS - vp[2]};
      const double wmag = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
      const DEMSPH::DragResult dr = DEMSPH::drag_law(e, wmag, d, mu, rhof, transition);
      const double K = vpt * dr.coef;
      const double Klin = vpt * dr.slope;
      const double F[3] = {K * w[0], K * w[1], K * w[2]};

      // grain: force and torque about its centre
      f[i][0] += F[0];
      f[i][1] += F[1];
      f[i][2] += F[2];
      const double tq[3] = {r[1] * F[2] - r[2] * F[1], r[2] * F[0] - r[0] * F[2],
                            r[0] * F[1] - r[1] * F[0]};
      torque[i][0] += tq[0];
      torque[i][1] += tq[1];
      torque[i][2] += tq[2];
      for (int k = 0; k < 3; k++) ttot[k] += tq[k];
      for (int k = 0; k < 3; k++) ftot[k] += F[k];
      epsum += e;
      wsum += wmag;
      nwith++;
      dt_grain = MIN(dt_grain, rmass[i] / (npt * Klin));

      // pass 2: reaction on the fluid with the same weights (sum phi_j = 1)
      for (int n = 0; n < nbuf; n++) {
        const int j = jbuf[n];
        const double phi = wbuf[n] * invS;
        react[j][0] -= phi * F[0];
        react[j][1] -= phi * F[1];
        react[j][2] -= phi * F[2];
        react[j][3] += phi * Klin;
        if (evflag) {
          // pair virial (x_s - x_j) (x) phi F (the force on the grain point)
          const double del[3] = {xs[0] - x[j][0], xs[1] - x[j][1], xs[2] - x[j][2]};
          const double fp[3] = {phi * F[0], phi * F[1], phi * F[2]};
          const double vv[6] = {del[0] * fp[0], del[1] * fp[1], del[2] * fp[2],
                                del[0] * fp[1], del[0] * fp[2], del[1] * fp[2]};
          if (vflag_global)
            for (int k = 0; k < 6; k++) virial[k] += vv[k];
          if (vflag_atom)
            for (int k = 0; k < 6; k++) {
              vatom[i][k] += 0.5 * vv[k];
              react[j][4 + k] += 0.5 * vv[k];    // the fluid's half, to its owner
            }
        }
      }
    }
    fdrag[i][0] = ftot[0];
    fdrag[i][1] = ftot[1];
    fdrag[i][2] = ftot[2];
    if (every > 1) {
      double *dh = atom->darray[idx_dhold][i];
      for (int k = 0; k < 3; k++) {
        dh[k] = ftot[k];
        dh[3 + k] = ttot[k];
      }
    }
    fdrag[i][3] = nwith ? epsum / nwith : 1.0;
    fdrag[i][4] = nwith ? wsum / nwith : 0.0;
    for (int k = 0; k < 3; k++) totals[k] += ftot[k];
    totals[6] += wsum;
    totals[7] += nwith;
  }

  // reactions (and per-atom virials) on ghost fluid particles to their owners
  comm->reverse_comm(this, comm_size);
  if (vflag_atom)
    for (int j = 0; j < nlocal; j++)
      for (int k = 0; k < 6; k++) vatom[j][k] += react[j][4 + k];

  double dt_fluid = 1.0e300;
  if (every > 1) {
    // held reactions of the SPH particles (grains keep what the loop above stored)
    double **dh = atom->darray[idx_dhold];
    for (int j = 0; j < nlocal; j++) {
      if (mask[j] & groupbit) continue;
      for (int k = 0; k < 6; k++) dh[j][k] = (k < 3) ? react[j][k] : 0.0;
    }
    hold_ready = 1;
  }
  for (int j = 0; j < nlocal; j++) {
    if (react[j][3] == 0.0) continue;
    f[j][0] += react[j][0];
    f[j][1] += react[j][1];
    f[j][2] += react[j][2];
    totals[3] += react[j][0];
    totals[4] += react[j][1];
    totals[5] += react[j][2];
    // boundary particles are not integrated: no time-step limit from them
    if (role[type[j]] == PairSPHPorous::FLUID) dt_fluid = MIN(dt_fluid, rmass[j] / react[j][3]);
  }
  totals[9] = MIN(dt_grain, dt_fluid);
  totals_done = 0;
  if (dtcheck != DEMSPH::DTCHECK_NO && (update->setupflag || update->ntimestep % 100 == 0))
    check_dt(totals[9]);
}

/* ----------------------------------------------------------------------
   explicit drag is stable for dt < dt_drag (see the header comment)
------------------------------------------------------------------------- */

void FixSPHDrag::check_dt(double dtlocal)
{
  double dtmin;
  MPI_Allreduce(&dtlocal, &dtmin, 1, MPI_DOUBLE, MPI_MIN, world);
  // with pair sph/porous every N the drag is held for N steps: N dt must stay below the limit
  if (update->dt * every <= dtmin || warned) return;
  const auto mesg = fmt::format("Fix sph/drag: timestep {:.6g}{} exceeds the explicit drag limit {:.6g} "
                                "(particle relaxation time; reduce the timestep, or run unprotected "
                                "with dtcheck warn)", update->dt,
                                every > 1 ? fmt::format(" x every {}", every) : std::string(), dtmin);
  if (dtcheck == DEMSPH::DTCHECK_ERROR) error->all(FLERR, mesg);
  if (comm->me == 0) error->warning(FLERR, mesg);
  warned = 1;
}

/* ----------------------------------------------------------------------
   a grain point in the outside of a fix sph/open (beyond its plane) has no drag
------------------------------------------------------------------------- */

bool FixSPHDrag::beyond_open(const double *xs) const
{
  for (const auto *fo : opens)
    if (fo->outside(xs) > 0.0) return true;
  return false;
}

/* ---------------------------------------------------------------------- */

double FixSPHDrag::compute_vector(int n)
{
  if (!totals_done) {
    MPI_Allreduce(totals, totals_all, 9, MPI_DOUBLE, MPI_SUM, world);
    MPI_Allreduce(&totals[9], &totals_all[9], 1, MPI_DOUBLE, MPI_MIN, world);
    MPI_Allreduce(&totals[10], &totals_all[10], 1, MPI_DOUBLE, MPI_SUM, world);
    totals_done = 1;
  }
  // 0-2 drag on grains, 3-5 reaction on fluid, 6 mean slip speed, 7 clamp events, 8 dt
  // limit, 9 grain points beyond an open plane (no drag)
  if (n < 6) return totals_all[n];
  if (n == 6) return (totals_all[7] > 0.0) ? totals_all[6] / totals_all[7] : 0.0;
  if (n == 7) return totals_all[8];
  if (n == 8) return totals_all[9];
  return totals_all[10];
}

/* ---------------------------------------------------------------------- */

int FixSPHDrag::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int k = 0; k < comm_size; k++) buf[m++] = react[i][k];
  return m;
}

void FixSPHDrag::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    for (int c = 0; c < comm_size; c++) react[j][c] += buf[m++];
  }
}

double FixSPHDrag::memory_usage()
{
  double bytes = (double) nmax * 15 * sizeof(double);
  if (vatom) bytes += (double) maxvatom * 6 * sizeof(double);
  return bytes;
}

/* ---------------------------------------------------------------------- */

void *FixSPHDrag::extract(const char *str, int &dim)
{
  dim = 0;
  if (strcmp(str, DEMSPH::ClumpGeometry::EXTRACT_KEY) == 0) return (void *) &geom;
  return nullptr;
}
