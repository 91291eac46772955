/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: fix membrane (see doc/fix_membrane.rst)

   The laws are those of demsph_membrane.h.  Per
   step:
     post_integrate  the end planes are read from the wall fixes (or stay at fixed z) and the
                     end rows are pinned to them (z, v_z; clamped: also v_x = v_y = 0)
     pre_force       the shared state from the positions of the step (after the ghost
                     communication): per local node its neighbours, normal, tributary and
                     inner-face areas; per row the ring spacing, the axial distance, the mean
                     radius and height; the volume, lateral area, top cross-section: one
                     MPI_Allreduce of 8 nrow + 5 doubles (the only one per step)
     post_force      F_i = -p A_i (r_i - r_m)/r_i n_i - c (v_i - <v_nbr>) + sum springs;
                     end rows: F_z = 0 (clamped: F = 0)
------------------------------------------------------------------------- */

#include "fix_membrane.h"

#include "atom.h"
#include "comm.h"
#include "demsph_styles.h"
#include "domain.h"
#include "error.h"
#include "group.h"
#include "input.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"
#include "variable.h"

#include <cmath>
#include <algorithm>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

// the grid loops are also compiled for AVX2 (4 doubles per instruction instead of the 2 of
// the x86-64 baseline), chosen at run time by the CPU; no FMA, so both give the same
// rounding (IEEE sqrt and division, the same operations in the same order)
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(DEMSPH_NO_CLONES)
#define DEMSPH_GRID_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define DEMSPH_GRID_CLONES
#endif

/* ----------------------------------------------------------------------
   fix ID group membrane grid NROW NCOL FIRST axis XC YC pressure P|v_name kspring K
       (walls BOTTOM_ID TOP_ID | planes ZBOT ZTOP) keyword value ...
   keywords: ends free|clamped, rest follow|fixed, tension T, damping C, dtcheck MODE
------------------------------------------------------------------------- */

FixMembrane::FixMembrane(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg), pvar(nullptr)
{
  const char *style = "fix membrane";
  pressure = -1.0;
  pvar_index = -1;
  kspring = -1.0;
  axial_pre = 0.1;
  cdamp = 0.0;
  rest_follow = 1;
  clamp_ends = 0;
  wall_state[0] = wall_state[1] = nullptr;
  wall_index[0] = wall_index[1] = -1;
  zend[0] = zend[1] = vend[0] = vend[1] = 0.0;
  dt_limit = 0.0;
  W = NG = 0;
  gather_count = 0;
  rlo = 0;
  rhi = -1;
  ends_valid = lists_nlocal = lists_nall = 0;
  lists_call = -1;
  bs_groupbit = 0;
  bs_k = 0.0;
  bs_nmax = 0;
  bs_f = nullptr;
  bs_loc[0] = bs_loc[1] = bs_all[0] = bs_all[1] = 0.0;
  bs_stamp_all = -1;

  int have_grid = 0, have_axis = 0, have_ends = 0;
  int iarg = 3;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    auto need = [&](int n) {
      if (iarg + n >= narg) utils::missing_cmd_args(FLERR, fmt::format("{} {}", style, kw), error);
    };
    if (strcmp(kw, "grid") == 0) {
      need(3);
      st.nrow = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      st.ncol = utils::inumeric(FLERR, arg[iarg + 2], false, lmp);
      st.first = utils::tnumeric(FLERR, arg[iarg + 3], false, lmp);
      if (st.nrow < 2) error->all(FLERR, "Illegal fix membrane grid rows {}: must be >= 2", arg[iarg + 1]);
      if (st.ncol < 4) error->all(FLERR, "Illegal fix membrane grid columns {}: must be >= 4", arg[iarg + 2]);
      if (st.first < 1) error->all(FLERR, "Illegal fix membrane grid first ID {}: must be >= 1", arg[iarg + 3]);
      have_grid = 1;
      iarg += 4;
    } else if (strcmp(kw, "axis") == 0) {
      need(2);
      st.xc = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      st.yc = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      have_axis = 1;
      iarg += 3;
    } else if (strcmp(kw, "pressure") == 0) {
      need(1);
      delete[] pvar;
      pvar = nullptr;
      if (utils::strmatch(arg[iarg + 1], "^v_")) {
        pvar = utils::strdup(arg[iarg + 1] + 2);
        pressure = 0.0;
      } else {
        pressure = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        if (pressure < 0.0) error->all(FLERR, "Illegal fix membrane pressure {}: must be >= 0", arg[iarg + 1]);
      }
      iarg += 2;
    } else if (strcmp(kw, "kspring") == 0) {
      need(1);
      kspring = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (kspring <= 0.0) error->all(FLERR, "Illegal fix membrane kspring {}: must be > 0", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "walls") == 0) {
      need(2);
      wall_id[0] = arg[iarg + 1];
      wall_id[1] = arg[iarg + 2];
      have_ends = 1;
      iarg += 3;
    } else if (strcmp(kw, "planes") == 0) {
      need(2);
      zend[0] = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      zend[1] = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (zend[1] <= zend[0])
        error->all(FLERR, "Illegal fix membrane planes {} {}: ZTOP must be above ZBOT", arg[iarg + 1], arg[iarg + 2]);
      wall_id[0].clear();
      wall_id[1].clear();
      have_ends = 1;
      iarg += 3;
    } else if (strcmp(kw, "ends") == 0) {
      need(1);
      if (strcmp(arg[iarg + 1], "free") == 0) clamp_ends = 0;
      else if (strcmp(arg[iarg + 1], "clamped") == 0) clamp_ends = 1;
      else error->all(FLERR, "Illegal fix membrane ends {}: must be free or clamped", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "rest") == 0) {
      need(1);
      if (strcmp(arg[iarg + 1], "follow") == 0) rest_follow = 1;
      else if (strcmp(arg[iarg + 1], "fixed") == 0) rest_follow = 0;
      else error->all(FLERR, "Illegal fix membrane rest {}: must be follow or fixed", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "tension") == 0) {
      need(1);
      axial_pre = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (axial_pre < 0.0 || axial_pre >= 0.5)
        error->all(FLERR, "Illegal fix membrane tension {}: must be in [0, 0.5)", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "damping") == 0) {
      need(1);
      cdamp = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (cdamp < 0.0) error->all(FLERR, "Illegal fix membrane damping {}: must be >= 0", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "dtcheck") == 0) {
      need(1);
      dtlimits.mode = DEMSPH::parse_dtcheck(lmp, style, arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "backstop") == 0) {
      need(2);
      bs_group = arg[iarg + 1];
      bs_k = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (bs_k <= 0.0) error->all(FLERR, "Illegal fix membrane backstop stiffness {}: must be > 0", arg[iarg + 2]);
      iarg += 3;
    } else
      error->all(FLERR, "Unknown fix membrane keyword {}", kw);
  }
  if (!have_grid) error->all(FLERR, "Fix membrane: missing keyword grid NROW NCOL FIRST");
  if (!have_axis) error->all(FLERR, "Fix membrane: missing keyword axis XC YC");
  if (pressure < 0.0) error->all(FLERR, "Fix membrane: missing keyword pressure P|v_name");
  if (kspring < 0.0) error->all(FLERR, "Fix membrane: missing keyword kspring K");
  if (!have_ends) error->all(FLERR, "Fix membrane: missing keyword walls BOTTOM_ID TOP_ID or planes ZBOT ZTOP");
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "Fix membrane requires atom attributes radius and rmass (atom_style sphere)");
  if (atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "Fix membrane requires an atom map (atom_modify map array or hash)");

  st.groupbit = groupbit;
  restart_global = 1;
  dynamic_group_allow = 0;
  // outputs: the backstop's held grain spheres and largest overlap of the step
  vector_flag = 1;
  size_vector = 2;
  global_freq = 1;
  extvector = 0;
  if (!bs_group.empty()) {
    if (!atom->torque_flag)
      error->all(FLERR, "Fix membrane backstop requires atom attribute torque (atom_style sphere)");
    comm_reverse = 3;
  }
}

FixMembrane::~FixMembrane()
{
  delete[] pvar;
  memory->destroy(bs_f);
}

int FixMembrane::setmask()
{
  return POST_INTEGRATE | PRE_FORCE | POST_FORCE;
}

void FixMembrane::post_constructor()
{
  DEMSPH::ensure_dtguard(lmp);
}

void *FixMembrane::extract(const char *str, int &dim)
{
  dim = 0;
  if (strcmp(str, DEMSPH::MembraneState::EXTRACT_KEY) == 0) return (void *) &st;
  if (strcmp(str, DEMSPH::DtLimits::EXTRACT_KEY) == 0) return (void *) &dtlimits;
  return nullptr;
}

double FixMembrane::current_pressure()
{
  if (!pvar) return pressure;
  if (pvar_index < 0) pvar_index = input->variable->find(pvar);
  if (pvar_index < 0) error->all(FLERR, "Fix membrane {}: variable {} does not exist", id, pvar);
  const double p = input->variable->compute_equal(pvar_index);
  if (p < 0.0) error->all(FLERR, "Fix membrane {}: variable {} gives a negative pressure {}", id, pvar, p);
  return p;
}

/* ---------------------------------------------------------------------- */

void FixMembrane::init()
{
  if (pvar) {
    pvar_index = input->variable->find(pvar);
    if (pvar_index < 0) error->all(FLERR, "Fix membrane {}: variable {} does not exist", id, pvar);
    if (!input->variable->equalstyle(pvar_index))
      error->all(FLERR, "Fix membrane {}: variable {} is not equal-style", id, pvar);
  }
  if (domain->zperiodic)
    error->all(FLERR, "Fix membrane {} needs a box that is not periodic in z (the axis of the membrane)", id);

  // the end planes: the lo wall of the bottom fix, the hi wall of the top fix (zplane
  // walls of fix wall/clump defined before this fix: their post_integrate moves them first)
  const int me_index = modify->find_fix(id);
  for (int e = 0; e < 2; e++) {
    wall_state[e] = nullptr;
    if (wall_id[e].empty()) continue;
    const int ifix = modify->find_fix(wall_id[e]);
    if (ifix < 0) error->all(FLERR, "Fix membrane {} walls: fix {} does not exist", id, wall_id[e]);
    Fix *f = modify->fix[ifix];
    int dim = 0;
    auto *ws = (const DEMSPH::WallState *) f->extract(DEMSPH::WallState::EXTRACT_KEY, dim);
    if (!ws)
      error->all(FLERR, "Fix membrane {} walls: fix {} is not a fix wall/clump (it is {})", id, wall_id[e], f->style);
    if (ifix > me_index)
      error->all(FLERR, "Fix membrane {} walls: fix wall/clump {} must be defined before fix membrane", id, wall_id[e]);
    wall_index[e] = -1;
    for (int w = 0; w < ws->nwall; w++)
      if (ws->wall[w].style == DEMSPH::WALL_ZPLANE && ws->wall[w].side == e) wall_index[e] = w;
    if (wall_index[e] < 0)
      error->all(FLERR, "Fix membrane {} walls: fix {} has no zplane {} wall", id, wall_id[e], e ? "HI" : "LO");
    wall_state[e] = ws;
  }

  // the group must be exactly the grid's atoms
  int nbad = 0, nmem = 0;
  double rmax = 0.0, mmin = 1.0e300, mdmin = 1.0e300;
  // Cundall local damping alpha of a node's integrator lowers its stable step by
  // 1/sqrt(1 + alpha) (DEMSPH::damped_step_factor): the springs' limit uses m / (1 + alpha)
  const DEMSPH::Damping damping = DEMSPH::damping_of_integrators(lmp);
  for (int i = 0; i < atom->nlocal; i++) {
    const int k = grid_index(atom->tag[i]);
    const bool inmem = atom->mask[i] & groupbit;
    if (inmem) {
      if (k < 0) nbad++;
      nmem++;
      rmax = MAX(rmax, atom->radius[i]);
      mmin = MIN(mmin, atom->rmass[i]);
      mdmin = MIN(mdmin, atom->rmass[i] / (1.0 + damping.of(atom->mask[i])));
    } else if (k >= 0)
      nbad++;
  }
  int loc[2] = {nbad, nmem}, all[2];
  MPI_Allreduce(loc, all, 2, MPI_INT, MPI_SUM, world);
  if (all[0])
    error->all(FLERR, "Fix membrane {}: {} atoms break the grid: group {} must be exactly the atoms with IDs {} to {}",
               id, all[0], group->names[igroup], st.first, st.first + (long long) st.nrow * st.ncol - 1);
  if (all[1] != st.nrow * st.ncol)
    error->all(FLERR, "Fix membrane {}: group {} has {} atoms, the grid {} x {} needs {}", id,
               group->names[igroup], all[1], st.nrow, st.ncol, st.nrow * st.ncol);
  MPI_Allreduce(&rmax, &st.rm, 1, MPI_DOUBLE, MPI_MAX, world);
  double mall, mdall;
  MPI_Allreduce(&mmin, &mall, 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&mdmin, &mdall, 1, MPI_DOUBLE, MPI_MIN, world);

  // the spring net: omega_max = 2 sqrt(2 k / m), factor 2 of safety, and the nodes'
  // Cundall damping (m / (1 + alpha)); the explicit relative dashpot: c dt / m < 2, factor 2
  dt_limit = 0.5 / sqrt(2.0 * kspring / mdall);
  if (cdamp > 0.0) dt_limit = MIN(dt_limit, 0.5 * mall / cdamp);
  bs_groupbit = 0;
  if (!bs_group.empty()) {
    const int ig = group->find(bs_group);
    if (ig < 0) error->all(FLERR, "Fix membrane {} backstop: group {} does not exist", id, bs_group);
    bs_groupbit = group->bitmask[ig];
    int nboth = 0, nall_both = 0;
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & groupbit) && (atom->mask[i] & bs_groupbit)) nboth++;
    MPI_Allreduce(&nboth, &nall_both, 1, MPI_INT, MPI_SUM, world);
    if (nall_both)
      error->all(FLERR, "Fix membrane {} backstop: group {} must not hold membrane atoms ({} do)", id,
                 bs_group, nall_both);
    bs_geom.init(lmp, true);
  }

  dtlimits.clear();
  if (!bs_group.empty()) {
    // a grain sphere held against a triangle: at most k on a node (the weights sum to 1)
    const double dtb = 0.5 / sqrt(2.0 * bs_k / mdall);
    dt_limit = MIN(dt_limit, dtb);
    dtlimits.add(dtb, fmt::format("membrane backstop, 0.5 / sqrt(2 k (1 + alpha) / m_min) with k = {:.6g}, "
                                  "m/(1 + alpha) min = {:.6g} kg", bs_k, mdall));
  }
  dtlimits.add(dt_limit, fmt::format("membrane springs, min(0.5 / sqrt(2 k (1 + alpha) / m_min), "
                                     "0.5 m_min / damping) with k = {:.6g}, m_min = {:.6g} kg, "
                                     "m/(1 + alpha) min = {:.6g} kg (alpha: the nodes' Cundall "
                                     "damping), damping = {:.6g}",
                                     kspring, mall, mdall, cdamp));
}

/* ---------------------------------------------------------------------- */

void FixMembrane::read_walls()
{
  for (int e = 0; e < 2; e++) {
    if (!wall_state[e]) {
      vend[e] = 0.0;
      continue;
    }
    zend[e] = wall_state[e]->wall[wall_index[e]].pos;
    vend[e] = wall_state[e]->rate[wall_index[e]];
  }
}

void FixMembrane::pin_end_rows()
{
  double **x = atom->x;
  double **v = atom->v;
  auto pin = [&](int i, int e) {
    x[i][2] = zend[e];
    v[i][2] = vend[e];
    if (clamp_ends) v[i][0] = v[i][1] = 0.0;
  };
  // the end nodes of the last gather (their local indices hold until the next exchange,
  // which comes after post_integrate); at set-up, or if the atoms changed, from the tags
  if (ends_valid && lists_nlocal == atom->nlocal && lists_call == neighbor->lastcall) {
    for (size_t q = 0; q < end_i.size(); q++) pin(end_i[q], end_e[q]);
    return;
  }
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const int row = grid_index(atom->tag[i]) / st.ncol;
    if (row == 0 || row == st.nrow - 1) pin(i, row ? 1 : 0);
  }
}

void FixMembrane::post_integrate()
{
  read_walls();
  pin_end_rows();
}

void FixMembrane::setup_pre_force(int)
{
  ends_valid = 0;
  read_walls();
  pin_end_rows();
  comm->forward_comm();    // the pinned end rows on the ghosts too (setup only)
  update_state();
  if (st.top_area <= 0.0)
    error->all(FLERR, "Fix membrane {}: grid columns must run counterclockwise about the axis ({} {}): "
               "the top row encloses a signed area {}", id, st.xc, st.yc, st.top_area);
  double rmax = 0.0;
  for (int r = 0; r < st.nrow; r++) rmax = MAX(rmax, st.rrow[r]);
  // the image nearest the axis is the node itself while every node is within half a
  // periodic length of the axis; 0.45 leaves room for the nodes beyond their row's mean
  if ((domain->xperiodic && rmax >= 0.45 * domain->xprd) || (domain->yperiodic && rmax >= 0.45 * domain->yprd))
    error->all(FLERR, "Fix membrane {}: the membrane (mean row radius up to {}) must stay within 0.45 of a "
               "periodic box length ({} x {}) from the axis", id, rmax, domain->xprd, domain->yprd);
}

void FixMembrane::pre_force(int)
{
  update_state();
}

void FixMembrane::setup(int vflag)
{
  post_force(vflag);
}

/* ----------------------------------------------------------------------
   the shared state of this step (see the top of the file)
------------------------------------------------------------------------- */

void FixMembrane::update_state()
{
  const int nrow = st.nrow, ncol = st.ncol;
  const int n = 8 * nrow + 5;
  if ((int) sums.size() != n) sums.resize(n);
  locsums.assign(n, 0.0);
  const double p = current_pressure();
  st.pressure = p;

  gather();
  grid_pass(p);
  local_sums(locsums.data());
  MPI_Allreduce(locsums.data(), sums.data(), n, MPI_DOUBLE, MPI_SUM, world);

  st.ring.resize(nrow);
  st.axial.resize(nrow);
  st.rrow.resize(nrow);
  st.zrow.resize(nrow);
  st.arow.resize(nrow);
  st.xrow.resize(nrow);
  st.yrow.resize(nrow);
  st.th0.resize(nrow);
  for (int r = 0; r < nrow; r++) {
    st.ring[r] = DEMSPH::membrane_ring_spacing(sums[r], ncol);
    st.axial[r] = (r + 1 < nrow) ? sums[nrow + r] / ncol : 0.0;
    st.rrow[r] = sums[2 * nrow + r] / ncol;
    st.zrow[r] = sums[3 * nrow + r] / ncol;
    // the row polygon (shoelace about the axis): area and centroid
    const double *q = &sums[4 * nrow + 5 + 3 * r];
    st.arow[r] = 0.5 * q[0];
    st.xrow[r] = st.xc + ((q[0] != 0.0) ? q[1] / (3.0 * q[0]) : 0.0);
    st.yrow[r] = st.yc + ((q[0] != 0.0) ? q[2] / (3.0 * q[0]) : 0.0);
    st.th0[r] = sums[7 * nrow + 5 + r];
  }
  st.lateral = sums[4 * nrow + 1];
  st.volume = sums[4 * nrow] - st.rm * st.lateral;
  st.top_area = sums[4 * nrow + 2];
  st.area_radial = sums[4 * nrow + 3];
  st.area_radial_mid = sums[4 * nrow + 4];
  st.zbot = zend[0];
  st.ztop = zend[1];
  st.height = zend[1] - zend[0];
  st.stamp = update->ntimestep;

  // the rest lengths of the step: rest follow: the rows' current spacing; rest fixed: frozen
  // at the first step after the switch (or restored from a restart file)
  if (rest_follow || (int) ltrow.size() != nrow) ltrow = st.ring;
  if ((int) lz.size() != nrow + 1) lz.assign(nrow + 1, 0.0);
  for (int r = 0; r + 1 < nrow; r++) lz[r] = DEMSPH::membrane_axial_rest(sums[nrow + r], ncol, axial_pre);
  grid_forces();
}

/* ----------------------------------------------------------------------
   the positions (and velocities) of the local and ghost nodes into the grid arrays, by tag
   (slot g = row W + col + 1, W = ncol + 2; the padding columns 0 and ncol + 1 repeat
   columns ncol - 1 and 0).  In a box periodic in x or y a node's position is taken as the
   image nearest the axis (every node within 0.45 of a periodic length of the axis: checked at set-up), so no
   Domain::closest_image per neighbour.  Records the owned nodes and the rows they are in.
------------------------------------------------------------------------- */

void FixMembrane::grow_grid()
{
  const int nrow = st.nrow, ncol = st.ncol;
  W = ncol + 2;
  NG = nrow * W;
  st.width = W;
  if ((int) gbuf.size() != NQ * NG) {
    gbuf.assign((size_t) NQ * NG, 0.0);
    gstamp.assign(NG, -1);
    gather_count = 0;
  }
  for (int q = 0; q < NQ; q++) G[q] = gbuf.data() + (size_t) q * NG;
  if ((int) gslot.size() != nrow * ncol) {
    gslot.resize((size_t) nrow * ncol);
    for (int k = 0; k < nrow * ncol; k++) gslot[k] = (k / ncol) * W + (k % ncol) + 1;
  }
  st.avec[0] = G[AVX];
  st.avec[1] = G[AVY];
  st.avec[2] = G[AVZ];
  st.inner = G[INN];
}

void FixMembrane::gather()
{
  const int nrow = st.nrow, ncol = st.ncol;
  double **x = atom->x;
  double **v = atom->v;
  grow_grid();
  // the lists change only when the atoms do (a neighbour build, or a new set-up)
  if (lists_call != neighbor->lastcall || lists_nlocal != atom->nlocal || lists_nall != atom->nlocal + atom->nghost ||
      !ends_valid)
    build_lists();
  const bool damp = cdamp > 0.0;
  const bool px = domain->xperiodic, py = domain->yperiodic;
  const double lx = domain->xprd, ly = domain->yprd;
  double *gx = G[PX], *gy = G[PY], *gz = G[PZ], *gvx = G[VX], *gvy = G[VY], *gvz = G[VZ];
  const int n = (int) gl_i.size();
  const int *li = gl_i.data(), *lg = gl_g.data();
  for (int q = 0; q < n; q++) {
    const int i = li[q], g = lg[q];
    gx[g] = x[i][0];
    gy[g] = x[i][1];
    gz[g] = x[i][2];
  }
  if (damp)
    for (int q = 0; q < n; q++) {
      const int i = li[q], g = lg[q];
      gvx[g] = v[i][0];
      gvy[g] = v[i][1];
      gvz[g] = v[i][2];
    }
  // periodic in x or y: a node's position is the image nearest the axis
  if (px || py)
    for (int q = 0; q < n; q++) {
      const int g = lg[q];
      if (px) {
        const double d = gx[g] - st.xc;
        if (d > 0.5 * lx) gx[g] -= lx;
        else if (d < -0.5 * lx) gx[g] += lx;
      }
      if (py) {
        const double d = gy[g] - st.yc;
        if (d > 0.5 * ly) gy[g] -= ly;
        else if (d < -0.5 * ly) gy[g] += ly;
      }
    }
  // padding columns of the rows read by the passes (rlo - 1 .. rhi + 1)
  const int nvec = damp ? 6 : 3;
  const int qs[6] = {PX, PY, PZ, VX, VY, VZ};
  for (int r = MAX(0, rlo - 1); r <= MIN(nrow - 1, rhi + 1); r++)
    for (int q = 0; q < nvec; q++) {
      double *a = G[qs[q]];
      a[r * W] = a[r * W + ncol];
      a[r * W + ncol + 1] = a[r * W + 1];
    }
}

/* ----------------------------------------------------------------------
   after each neighbour build (the local and ghost atoms change only then): the slots of the
   local and ghost nodes, the owned nodes (in local and in grid order), the owned end nodes,
   the rows to process, and the check that every owned node has its grid neighbours here
------------------------------------------------------------------------- */

void FixMembrane::build_lists()
{
  const int nrow = st.nrow, ncol = st.ncol, nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  const int stamp = ++gather_count;
  int *gs = gstamp.data();
  gl_i.clear();
  gl_g.clear();
  own_i.clear();
  own_g.clear();
  end_i.clear();
  end_e.clear();
  rowown.assign(nrow, 0);
  gatom.assign(NG, -1);
  for (int i = 0; i < nall; i++) {
    if (!(mask[i] & groupbit)) continue;
    const int k = grid_index(tag[i]);
    if (k < 0) continue;
    const int g = gslot[k];
    gl_i.push_back(i);
    gl_g.push_back(g);
    gs[g] = stamp;
    if (gatom[g] < 0) gatom[g] = i;    // the local atom (i < nlocal come first), else a ghost
    if (i < nlocal) {
      const int r = g / W;
      rowown[r] = 1;
      own_i.push_back(i);
      own_g.push_back(g);
      if (r == 0 || r == nrow - 1) {
        end_i.push_back(i);
        end_e.push_back(r ? 1 : 0);
      }
    }
  }
  own_sorted = own_g;
  std::sort(own_sorted.begin(), own_sorted.end());
  rlo = nrow;
  rhi = -1;
  for (int r = 0; r < nrow; r++)
    if (rowown[r]) {
      rlo = MIN(rlo, r);
      rhi = r;
    }
  for (int r = 0; r < nrow; r++) {
    gs[r * W] = gs[r * W + ncol];
    gs[r * W + ncol + 1] = gs[r * W + 1];
    gatom[r * W] = gatom[r * W + ncol];
    gatom[r * W + ncol + 1] = gatom[r * W + 1];
  }
  // every owned node needs its grid neighbours (left, right, down, up, upper right) here
  for (size_t q = 0; q < own_g.size(); q++) {
    const int g = own_g[q], r = g / W;
    bool ok = gs[g - 1] == stamp && gs[g + 1] == stamp;
    if (r > 0) ok = ok && gs[g - W] == stamp;
    if (r + 1 < nrow) ok = ok && gs[g + W] == stamp && gs[g + W + 1] == stamp;
    if (!ok)
      error->one(FLERR, "Fix membrane {}: a grid neighbour of membrane atom {} is not on this rank or its "
                 "ghosts: increase comm_modify cutoff", id, tag[own_i[q]]);
  }
  lists_call = neighbor->lastcall;
  lists_nlocal = nlocal;
  lists_nall = nall;
  ends_valid = 1;
}

/* ----------------------------------------------------------------------
   per-node values in grid order, by branch-free loops over the columns of the rows this
   rank owns nodes in (the compiler vectorises them; a per-atom loop was bound by the
   latency of its square roots and divisions): normal, areas, pressure, dashpot, the right
   spring, the up spring (also of the row below the first: it is that row's down spring),
   the cell volumes and areas
------------------------------------------------------------------------- */

DEMSPH_GRID_CLONES void FixMembrane::grid_pass(double p)
{
  const int nrow = st.nrow, ncol = st.ncol;
  if (rhi < rlo) return;
  const bool damp = cdamp > 0.0;
  const double xc = st.xc, yc = st.yc, rm = st.rm, cd = cdamp;
  const double tiny = 1.0e-300;    // guards of the divisions (selects, no branches)
  const double *__restrict X = G[PX], *__restrict Y = G[PY], *__restrict Z = G[PZ];
  const double *__restrict gvx = G[VX], *__restrict gvy = G[VY], *__restrict gvz = G[VZ];
  double *__restrict f0x = G[F0X], *__restrict f0y = G[F0Y], *__restrict f0z = G[F0Z];
  double *__restrict lir = G[IR], *__restrict Lr = G[LR];
  double *__restrict liu = G[IU], *__restrict Lu = G[LU];
  double *__restrict avx = G[AVX], *__restrict avy = G[AVY], *__restrict avz = G[AVZ];
  double *__restrict inn = G[INN], *__restrict arp = G[ARP], *__restrict rad = G[RAD];
  double *__restrict cvol = G[CV], *__restrict carea = G[CA];
  for (int r = MAX(0, rlo - 1); r <= rhi; r++) {
    const int rd = (r > 0) ? r - 1 : r, ru = (r < nrow - 1) ? r + 1 : r;
    const bool up = r + 1 < nrow, own = r >= rlo;
    const int b = r * W + 1, bd = rd * W + 1, bu = ru * W + 1;
    if (own) {
      // the arrays do not overlap: no run-time alias checks (too many for the vectoriser)
#pragma GCC ivdep
      for (int c = 0; c < ncol; c++) {
        const int g = b + c;
        const double px = X[g], py = Y[g], pz = Z[g];
        const double tx = X[g + 1] - X[g - 1], ty = Y[g + 1] - Y[g - 1], tzz = Z[g + 1] - Z[g - 1];
        const double zx = X[bu + c] - X[bd + c], zy = Y[bu + c] - Y[bd + c], zz = Z[bu + c] - Z[bd + c];
        const double Nx = ty * zz - tzz * zy, Ny = tzz * zx - tx * zz, Nz = tx * zy - ty * zx;
        const double rx = px - xc, ry = py - yc, rn = sqrt(rx * rx + ry * ry);
        // rn + tiny == rn for any rn > 1e-284: a guard without a comparison (vectorisable)
        const double irn = 1.0 / (rn + tiny);
        const double dr = rn - rm;
        const double inner = 0.5 * (dr + fabs(dr)) * irn;    // (r - r_m) / r, 0 inside r_m
        const double pa = p * 0.25 * inner;
        avx[g] = 0.25 * Nx;    // the area vector A n (|N| = 4 A)
        avy[g] = 0.25 * Ny;
        avz[g] = 0.25 * Nz;
        inn[g] = inner;
        arp[g] = 0.25 * inner * (Nx * rx + Ny * ry) * irn;
        rad[g] = rn;
        f0x[g] = -pa * Nx;
        f0y[g] = -pa * Ny;
        f0z[g] = -pa * Nz;
        // right spring
        const double dx = X[g + 1] - px, dy = Y[g + 1] - py, dz = Z[g + 1] - pz;
        const double L = sqrt(dx * dx + dy * dy + dz * dz);
        const double li = 1.0 / (L + tiny);
        lir[g] = li;
        Lr[g] = L;
      }
      // the left neighbour of column 0 is column ncol - 1: its right spring in the padding
      {
        double *a[2] = {lir, Lr};
        for (int q = 0; q < 2; q++) a[q][r * W] = a[q][r * W + ncol];
      }
      if (damp)
#pragma GCC ivdep
        for (int c = 0; c < ncol; c++) {
          const int g = b + c;
          const double vmx = 0.25 * gvx[g - 1] + 0.25 * gvx[g + 1] + 0.25 * gvx[bd + c] + 0.25 * gvx[bu + c];
          const double vmy = 0.25 * gvy[g - 1] + 0.25 * gvy[g + 1] + 0.25 * gvy[bd + c] + 0.25 * gvy[bu + c];
          const double vmz = 0.25 * gvz[g - 1] + 0.25 * gvz[g + 1] + 0.25 * gvz[bd + c] + 0.25 * gvz[bu + c];
          f0x[g] -= cd * (gvx[g] - vmx);
          f0y[g] -= cd * (gvy[g] - vmy);
          f0z[g] -= cd * (gvz[g] - vmz);
        }
    }
    if (up) {
#pragma GCC ivdep
      for (int c = 0; c < ncol; c++) {
        const int g = b + c, gu = bu + c;
        const double dx = X[gu] - X[g], dy = Y[gu] - Y[g], dz = Z[gu] - Z[g];
        const double L = sqrt(dx * dx + dy * dy + dz * dz);
        const double li = 1.0 / (L + tiny);
        liu[g] = li;
        Lu[g] = L;
      }
    }
    if (up && own) {
      // the cell p, right, upper right, up: triangles (p, pr, pd) and (p, pd, pu), as
      // membrane_cell of demsph_membrane.h
#pragma GCC ivdep
      for (int c = 0; c < ncol; c++) {
        const int g = b + c, gu = bu + c;
        const double ax = X[g], ay = Y[g], az = Z[g];
        const double bx = X[g + 1], by = Y[g + 1], bz = Z[g + 1];      // right
        const double cx = X[gu + 1], cy = Y[gu + 1], cz = Z[gu + 1];   // upper right
        const double qx = X[gu], qy = Y[gu], qz = Z[gu];               // up
        double vol = 0.0, area = 0.0;
        DEMSPH::membrane_triangle_xyz(ax, ay, az, bx, by, bz, cx, cy, cz, vol, area);
        DEMSPH::membrane_triangle_xyz(ax, ay, az, cx, cy, cz, qx, qy, qz, vol, area);
        cvol[g] = vol;
        carea[g] = area;
      }
    }
  }
}

/* ----------------------------------------------------------------------
   the sums of the owned nodes (in grid order): per row the ring spacing, the axial
   distance, the radius and z; the volume, lateral area, top cross-section and the
   projected inner areas of the radial stress
------------------------------------------------------------------------- */

void FixMembrane::local_sums(double *ls)
{
  const int nrow = st.nrow;
  const double ref_bot[3] = {st.xc, st.yc, zend[0]}, ref_top[3] = {st.xc, st.yc, zend[1]};
  double vol = 0.0, alat = 0.0, atop = 0.0, arad = 0.0, arad_mid = 0.0;
  const double *gx = G[PX], *gy = G[PY], *gz = G[PZ];
  const double *Lr = G[LR], *Lu = G[LU], *rad = G[RAD], *arp = G[ARP], *cvol = G[CV], *carea = G[CA];
  // the owned nodes in grid order (the order of the sums does not depend on how the atoms
  // are sorted), a row at a time with its sums in registers
  const int n = (int) own_sorted.size();
  const int *os = own_sorted.data();
  int q = 0;
  while (q < n) {
    const int r = os[q] / W, gend = (r + 1) * W, g0 = r * W + 1;
    const bool col0 = os[q] == g0;    // the row's column 0 is owned here (the slots are sorted)
    const bool rows = r > 0 && r < nrow - 1, mid = 4 * r >= nrow && 4 * r < 3 * nrow, up = r + 1 < nrow;
    double sring = ls[r], saxial = ls[nrow + r], srad = ls[2 * nrow + r], sz = ls[3 * nrow + r];
    double *poly = ls + 4 * nrow + 5 + 3 * r;
    double s0 = poly[0], s1 = poly[1], s2 = poly[2];
    for (; q < n && os[q] < gend; q++) {
      const int g = os[q];
      sring += Lr[g];
      srad += rad[g];
      sz += gz[g];
      {
        // shoelace term of the edge to the right neighbour, about the axis
        const double x0 = gx[g] - st.xc, y0 = gy[g] - st.yc, x1 = gx[g + 1] - st.xc, y1 = gy[g + 1] - st.yc;
        const double cr = x0 * y1 - x1 * y0;
        s0 += cr;
        s1 += (x0 + x1) * cr;
        s2 += (y0 + y1) * cr;
      }
      if (rows) arad += arp[g];
      if (mid) arad_mid += arp[g];
      if (up) {
        saxial += Lu[g];
        vol += cvol[g];
        alat += carea[g];
      }
      if (r == nrow - 1 || r == 0) {
        const double p3[3] = {gx[g], gy[g], gz[g]}, pr3[3] = {gx[g + 1], gy[g + 1], gz[g + 1]};
        if (r == nrow - 1) atop += DEMSPH::membrane_top_fan(ref_top, p3, pr3, vol);
        if (r == 0) DEMSPH::membrane_bottom_fan(ref_bot, p3, pr3, vol);
      }
    }
    ls[r] = sring;
    ls[nrow + r] = saxial;
    ls[2 * nrow + r] = srad;
    ls[3 * nrow + r] = sz;
    poly[0] = s0;
    poly[1] = s1;
    poly[2] = s2;
    // the angle of column 0 about the axis (from its owner alone)
    if (col0) ls[7 * nrow + 5 + r] = atan2(gy[g0] - st.yc, gx[g0] - st.xc);
  }
  ls[4 * nrow] = vol;
  ls[4 * nrow + 1] = alat;
  ls[4 * nrow + 2] = atop;
  ls[4 * nrow + 3] = arad;
  ls[4 * nrow + 4] = arad_mid;
}

/* ----------------------------------------------------------------------
   F = -p A_in n - dashpot + sum_nbr k (|d| - l0) d / |d|
     = f0 + k (d_l + d_r + d_d + d_u) - k l_ring (u_l + u_r) - k l_down u_d - k l_up u_u
   per slot of the owned rows (d_l = -d_r of the left neighbour, d_d = -d_u of the lower)
------------------------------------------------------------------------- */

DEMSPH_GRID_CLONES void FixMembrane::grid_forces()
{
  const int nrow = st.nrow, ncol = st.ncol;
  const double k = kspring;
  const double *__restrict f0x = G[F0X], *__restrict f0y = G[F0Y], *__restrict f0z = G[F0Z];
  // the spring vectors d from the positions (the right spring of slot g: X[g+1] - X[g],
  // the up spring: X[g+W] - X[g]), the same subtractions as in grid_pass
  const double *__restrict X = G[PX], *__restrict Y = G[PY], *__restrict Z = G[PZ];
  const double *__restrict lir = G[IR], *__restrict liu = G[IU];
  double *__restrict Fx = G[FX], *__restrict Fy = G[FY], *__restrict Fz = G[FZ];
  for (int r = rlo; r <= rhi; r++) {
    const int b = r * W + 1;
    const double kr = k * ltrow[r], kd = (r > 0) ? k * lz[r - 1] : 0.0, ku = k * lz[r];
    const double sd = (r > 0) ? 1.0 : 0.0, su = (r + 1 < nrow) ? 1.0 : 0.0;
    const int od = (r > 0) ? W : 0;    // offset of the lower neighbour (row 0: itself, masked)
    const int ou = (r + 1 < nrow) ? W : 0;    // of the upper one (top row: itself, masked)
#pragma GCC ivdep
    for (int c = 0; c < ncol; c++) {
      const int g = b + c, gl = g - 1, gd = g - od;
      const double drx = X[g + 1] - X[g], dry = Y[g + 1] - Y[g], drz = Z[g + 1] - Z[g];
      const double drxl = X[g] - X[gl], dryl = Y[g] - Y[gl], drzl = Z[g] - Z[gl];    // of the left one
      const double duxd = X[g] - X[gd], duyd = Y[g] - Y[gd], duzd = Z[g] - Z[gd];    // of the lower one
      const double duxg = X[g + ou] - X[g], duyg = Y[g + ou] - Y[g], duzg = Z[g + ou] - Z[g];
      const double dlx = -drxl, dly = -dryl, dlz = -drzl;
      // unit vectors d / |d| (the products of the right and up springs of the grid pass)
      const double urx = drx * lir[g], ury = dry * lir[g], urz = drz * lir[g];
      const double ulx = -(drxl * lir[gl]), uly = -(dryl * lir[gl]), ulz = -(drzl * lir[gl]);
      const double ddx = sd * -duxd, ddy = sd * -duyd, ddz = sd * -duzd;
      const double udx = sd * -(duxd * liu[gd]), udy = sd * -(duyd * liu[gd]), udz = sd * -(duzd * liu[gd]);
      const double dux_ = su * duxg, duy_ = su * duyg, duz_ = su * duzg;
      const double uux_ = su * (duxg * liu[g]), uuy_ = su * (duyg * liu[g]), uuz_ = su * (duzg * liu[g]);
      Fx[g] = f0x[g] + k * (dlx + drx + ddx + dux_) - kr * (ulx + urx) - kd * udx - ku * uux_;
      Fy[g] = f0y[g] + k * (dly + dry + ddy + duy_) - kr * (uly + ury) - kd * udy - ku * uuy_;
      Fz[g] = f0z[g] + k * (dlz + drz + ddz + duz_) - kr * (ulz + urz) - kd * udz - ku * uuz_;
    }
  }
}

/* ----------------------------------------------------------------------
   adds the forces of pre_force to the owned nodes; end rows: F_z = 0 (clamped: F = 0)
------------------------------------------------------------------------- */

void FixMembrane::post_force(int)
{
  const int nrow = st.nrow;
  double **f = atom->f;
  if (st.stamp != update->ntimestep || !ends_valid || lists_nlocal != atom->nlocal) update_state();
  const bool bs = !bs_group.empty();
  if (bs) backstop();
  const double *Fx = G[FX], *Fy = G[FY], *Fz = G[FZ];
  for (size_t q = 0; q < own_i.size(); q++) {
    const int i = own_i[q], g = own_g[q], row = g / W;
    const double bx = bs ? bs_f[i][0] : 0.0, by = bs ? bs_f[i][1] : 0.0, bz = bs ? bs_f[i][2] : 0.0;
    if (row == 0 || row == nrow - 1) {
      // the end rows stay in their planes; clamped: also at their radius
      if (!clamp_ends) {
        f[i][0] += Fx[g] + bx;
        f[i][1] += Fy[g] + by;
      } else
        f[i][0] = f[i][1] = 0.0;
      f[i][2] = 0.0;
      continue;
    }
    f[i][0] += Fx[g] + bx;
    f[i][1] += Fy[g] + by;
    f[i][2] += Fz[g] + bz;
  }
}

/* ----------------------------------------------------------------------
   backstop: a grain sphere whose surface reaches beyond the outer face of the membrane
   (through the gap between four nodes, while its centre is still inside) is pushed back by
   k delta along the outward normal of the triangle of the centre surface it projects into
   (DEMSPH::membrane_backstop), the reaction shared by the triangle's three nodes with the
   barycentric weights; in the ordinary contact with the nodes the sphere stays short of
   the outer face and nothing acts.  The cells searched: the 3 x 3 around the sphere's
   row (from its height) and column (from its angle); the deepest triangle acts.
------------------------------------------------------------------------- */

void FixMembrane::backstop()
{
  const int nrow = st.nrow, ncol = st.ncol, nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  if (atom->nmax > bs_nmax) {
    bs_nmax = atom->nmax;
    memory->destroy(bs_f);
    memory->create(bs_f, bs_nmax, 3, "membrane:bs_f");
  }
  for (int i = 0; i < nall; i++) bs_f[i][0] = bs_f[i][1] = bs_f[i][2] = 0.0;
  bs_loc[0] = bs_loc[1] = 0.0;
  st.backstop_radial[0] = st.backstop_radial[1] = 0.0;
  st.backstop_stamp = update->ntimestep;
  bs_stamp_all = -1;
  const double *X = G[PX], *Y = G[PY], *Z = G[PZ];
  const int *gs = gstamp.data();
  const int stamp = gather_count;
  const double xc = st.xc, yc = st.yc, rm = st.rm;
  // per row the smallest squared distance of its nodes here from the axis: a sphere whose
  // outermost point is closer to the axis than the nodes of its rows cannot reach beyond
  bs_r2min.assign(nrow, 1.0e300);
  for (size_t q = 0; q < gl_g.size(); q++) {
    const int g = gl_g[q], r = g / W;
    const double dx = X[g] - xc, dy = Y[g] - yc;
    bs_r2min[r] = MIN(bs_r2min[r], dx * dx + dy * dy);
  }
  const double zb = zend[0], H = zend[1] - zend[0];
  if (!(H > 0.0)) return;
  const double rows_per_z = (nrow - 1) / H, cols_per_rad = ncol / (2.0 * M_PI);
  const bool px = domain->xperiodic, py = domain->yperiodic;
  const double lx = domain->xprd, ly = domain->yprd;
  double **x = atom->x, **f = atom->f, **torque = atom->torque;
  const int *mask = atom->mask;
  const auto cv = bs_geom.view(atom);
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & bs_groupbit)) continue;
    const double R = cv.sphere_radius(i);
    for (int s = 0; s < cv.nspheres(i); s++) {
      double off[3];
      cv.offset(i, s, off);
      double p[3] = {x[i][0] + off[0], x[i][1] + off[1], x[i][2] + off[2]};
      if (px) p[0] -= lx * std::round((p[0] - xc) / lx);
      if (py) p[1] -= ly * std::round((p[1] - yc) / ly);
      if (p[2] < zb || p[2] > zend[1]) continue;
      const double ex = p[0] - xc, ey = p[1] - yc, rho = sqrt(ex * ex + ey * ey);
      const int r0 = MIN(nrow - 2, MAX(0, (int) ((p[2] - zb) * rows_per_z)));
      double r2 = 1.0e300;
      for (int r = MAX(0, r0 - 1); r <= MIN(nrow - 1, r0 + 2); r++) r2 = MIN(r2, bs_r2min[r]);
      if (r2 >= 1.0e300 || rho + R < sqrt(r2)) continue;
      double u = (atan2(ey, ex) - st.th0[r0]) * cols_per_rad;
      u -= ncol * floor(u / ncol);
      const int c0 = MIN(ncol - 1, (int) u);
      double best = 0.0, nb[3] = {0.0, 0.0, 0.0}, lb[3] = {0.0, 0.0, 0.0};
      int sb[3] = {-1, -1, -1};
      for (int r = MAX(0, r0 - 1); r <= MIN(nrow - 2, r0 + 1); r++)
        for (int dc = -1; dc <= 1; dc++) {
          const int c = (c0 + dc + ncol) % ncol, c1 = (c + 1) % ncol;
          const int ga = r * W + c + 1, gb = r * W + c1 + 1, gc = (r + 1) * W + c + 1, gd = (r + 1) * W + c1 + 1;
          if (gs[ga] != stamp || gs[gb] != stamp || gs[gc] != stamp || gs[gd] != stamp) continue;
          const double a[3] = {X[ga], Y[ga], Z[ga]}, b[3] = {X[gb], Y[gb], Z[gb]};
          const double cc[3] = {X[gc], Y[gc], Z[gc]}, d[3] = {X[gd], Y[gd], Z[gd]};
          double n[3], lam[3];
          // the cell's two triangles (a, b, d) and (a, d, c): normals (b - a) x (d - a) and
          // (d - a) x (c - a), along e_theta x e_z = e_r (outward)
          double del = DEMSPH::membrane_backstop(p, R, rm, a, b, d, n, lam);
          if (del > best) {
            best = del;
            for (int k = 0; k < 3; k++) { nb[k] = n[k]; lb[k] = lam[k]; }
            sb[0] = ga; sb[1] = gb; sb[2] = gd;
          }
          del = DEMSPH::membrane_backstop(p, R, rm, a, d, cc, n, lam);
          if (del > best) {
            best = del;
            for (int k = 0; k < 3; k++) { nb[k] = n[k]; lb[k] = lam[k]; }
            sb[0] = ga; sb[1] = gd; sb[2] = gc;
          }
        }
      if (!(best > 0.0)) continue;
      const double F = bs_k * best;
      const double fv[3] = {-F * nb[0], -F * nb[1], -F * nb[2]};    // on the grain: inward
      f[i][0] += fv[0];
      f[i][1] += fv[1];
      f[i][2] += fv[2];
      torque[i][0] += off[1] * fv[2] - off[2] * fv[1];
      torque[i][1] += off[2] * fv[0] - off[0] * fv[2];
      torque[i][2] += off[0] * fv[1] - off[1] * fv[0];
      for (int k = 0; k < 3; k++) {
        const int g = sb[k], j = gatom[g];
        if (j < 0) continue;    // cannot happen: every node of the triangle is here
        const double w = lb[k] * F;
        bs_f[j][0] += w * nb[0];
        bs_f[j][1] += w * nb[1];
        bs_f[j][2] += w * nb[2];
        // radial component on the node, for compute triaxial (as the contact tally)
        const int row = g / W;
        const double nx = X[g] - xc, ny = Y[g] - yc, nr = sqrt(nx * nx + ny * ny);
        const double fr = (nr > 0.0) ? w * (nb[0] * nx + nb[1] * ny) / nr : 0.0;
        if (row > 0 && row < nrow - 1) st.backstop_radial[0] += fr;
        if (4 * row >= nrow && 4 * row < 3 * nrow) st.backstop_radial[1] += fr;
      }
      bs_loc[0] += 1.0;
      bs_loc[1] = MAX(bs_loc[1], best);
    }
  }
  // the reactions on ghost nodes to their owners
  comm->reverse_comm(this);
}

int FixMembrane::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    buf[m++] = bs_f[i][0];
    buf[m++] = bs_f[i][1];
    buf[m++] = bs_f[i][2];
  }
  return m;
}

void FixMembrane::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    bs_f[j][0] += buf[m++];
    bs_f[j][1] += buf[m++];
    bs_f[j][2] += buf[m++];
  }
}

/* ----------------------------------------------------------------------
   1: grain spheres the backstop holds in this step, 2: their largest overlap delta
------------------------------------------------------------------------- */

double FixMembrane::compute_vector(int n)
{
  if (bs_stamp_all != update->ntimestep) {
    MPI_Allreduce(&bs_loc[0], &bs_all[0], 1, MPI_DOUBLE, MPI_SUM, world);
    MPI_Allreduce(&bs_loc[1], &bs_all[1], 1, MPI_DOUBLE, MPI_MAX, world);
    bs_stamp_all = update->ntimestep;
  }
  return bs_all[n];
}

/* ----------------------------------------------------------------------
   fix_modify ID rest follow|fixed
------------------------------------------------------------------------- */

int FixMembrane::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "rest") == 0) {
    if (narg < 2) utils::missing_cmd_args(FLERR, "fix_modify rest", error);
    if (strcmp(arg[1], "follow") == 0) rest_follow = 1;
    else if (strcmp(arg[1], "fixed") == 0) {
      if (rest_follow) ltrow.clear();    // frozen at the next force evaluation
      rest_follow = 0;
    } else
      error->all(FLERR, "Illegal fix_modify {} rest {}: must be follow or fixed", id, arg[1]);
    return 2;
  }
  return 0;
}

/* ----------------------------------------------------------------------
   restart: only the frozen ring rest lengths (used when the command says rest fixed);
   every setting comes from the command that reads the restart
------------------------------------------------------------------------- */

void FixMembrane::write_restart(FILE *fp)
{
  std::vector<double> list = {(double) (rest_follow ? 0 : ltrow.size())};
  if (!rest_follow)
    for (double v : ltrow) list.push_back(v);
  int n = (int) (list.size() * sizeof(double));
  if (comm->me == 0) {
    fwrite(&n, sizeof(int), 1, fp);
    fwrite(list.data(), sizeof(double), list.size(), fp);
  }
}

void FixMembrane::restart(char *buf)
{
  auto *list = (double *) buf;
  const int nl = (int) list[0];
  if (!rest_follow && nl == st.nrow) ltrow.assign(list + 1, list + 1 + nl);
  else if (nl > 0 && comm->me == 0)
    utils::logmesg(lmp, "Fix membrane {}: the frozen ring rest lengths of the restart file are not used "
                   "(the command says rest follow, or has another grid)\n", id);
}

double FixMembrane::memory_usage()
{
  return (double) gbuf.size() * sizeof(double) +
      (double) (gstamp.size() + gslot.size() + gl_i.size() + gl_g.size() + own_i.size() + own_g.size() + own_sorted.size() +
                gatom.size()) * sizeof(int) +
      (double) bs_nmax * 3 * sizeof(double);
}
