/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: fix membrane (see doc/fix_membrane.rst)

   The laws are those of demsph_membrane.h (the same formulas as fix membrane/wall).  Per
   step:
     post_integrate  the end planes are read from the wall fixes (or stay at fixed z) and the
                     end rows are pinned to them (z, v_z; clamped: also v_x = v_y = 0)
     pre_force       the shared state from the positions of the step (after the ghost
                     communication): per local node its neighbours, normal, tributary and
                     inner-face areas; per row the ring spacing, the axial distance, the mean
                     radius and height; the volume, lateral area, top cross-section: one
                     MPI_Allreduce of 4 nrow + 5 doubles (the only one per step)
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
#include "modify.h"
#include "update.h"
#include "variable.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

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
  periodic = 0;
  nmax_state = -1;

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
}

FixMembrane::~FixMembrane()
{
  delete[] pvar;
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
  periodic = domain->xperiodic || domain->yperiodic || domain->zperiodic;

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
  double rmax = 0.0, mmin = 1.0e300;
  for (int i = 0; i < atom->nlocal; i++) {
    const int k = grid_index(atom->tag[i]);
    const bool inmem = atom->mask[i] & groupbit;
    if (inmem) {
      if (k < 0) nbad++;
      nmem++;
      rmax = MAX(rmax, atom->radius[i]);
      mmin = MIN(mmin, atom->rmass[i]);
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
  double mall;
  MPI_Allreduce(&mmin, &mall, 1, MPI_DOUBLE, MPI_MIN, world);

  // the spring net (as fix membrane/wall): omega_max = 2 sqrt(2 k / m), factor 2 of safety;
  // the explicit relative dashpot: c dt / m < 2, factor 2 for the mean
  dt_limit = 0.5 / sqrt(2.0 * kspring / mall);
  if (cdamp > 0.0) dt_limit = MIN(dt_limit, 0.5 * mall / cdamp);
  dtlimits.clear();
  dtlimits.add(dt_limit, fmt::format("membrane springs, min(0.5 / sqrt(2 k / m_min), 0.5 m_min / "
                                     "damping) with k = {:.6g}, m_min = {:.6g} kg, damping = {:.6g}",
                                     kspring, mall, cdamp));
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
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const int row = grid_index(atom->tag[i]) / st.ncol;
    if (row == 0 || row == st.nrow - 1) {
      const int e = row ? 1 : 0;
      x[i][2] = zend[e];
      v[i][2] = vend[e];
      if (clamp_ends) v[i][0] = v[i][1] = 0.0;
    }
  }
}

void FixMembrane::post_integrate()
{
  read_walls();
  pin_end_rows();
}

void FixMembrane::setup_pre_force(int)
{
  read_walls();
  pin_end_rows();
  comm->forward_comm();    // the pinned end rows on the ghosts too (setup only)
  update_state();
  if (st.top_area <= 0.0)
    error->all(FLERR, "Fix membrane {}: grid columns must run counterclockwise about the axis ({} {}): "
               "the top row encloses a signed area {}", id, st.xc, st.yc, st.top_area);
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

void FixMembrane::grow_state()
{
  // per-atom arrays of the state: only the entries of the local nodes are meaningful
  if (atom->nmax <= nmax_state) return;
  nmax_state = atom->nmax;
  st.normal.resize(3 * (size_t) nmax_state);
  st.area.resize(nmax_state);
  st.area_in.resize(nmax_state);
  st.row.resize(nmax_state);
  nbr.resize(4 * (size_t) nmax_state);
  fpart.resize(12 * (size_t) nmax_state);
  spr.resize(12 * (size_t) nmax_state);
}

void FixMembrane::update_state()
{
  const int nrow = st.nrow, ncol = st.ncol, nlocal = atom->nlocal;
  double **x = atom->x;
  double **v = atom->v;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  grow_state();
  const int n = 4 * nrow + 5;
  if ((int) sums.size() != n) sums.resize(n);
  std::vector<double> &lsum = locsums;
  lsum.assign(n, 0.0);
  const double p = current_pressure();
  st.pressure = p;

  // c in [-1, ncol]: wrapped without a division (divisions dominated the cost of this loop)
  auto node = [&](int i, int r, int c) {
    const int cw = (c < 0) ? c + ncol : ((c >= ncol) ? c - ncol : c);
    const tagint t = (tagint) (st.first + (long long) r * ncol + cw);
    int j = atom->map(t);
    if (j < 0)
      error->one(FLERR, "Fix membrane {}: grid neighbour {} of membrane atom {} is not on this rank or its "
                 "ghosts: increase comm_modify cutoff", id, t, tag[i]);
    return periodic ? domain->closest_image(i, j) : j;
  };
  // spring i -> j: d = x_j - x_i and d / |d| into s[0..5]; returns |d| (0: no spring)
  auto spring = [&](const double *xi, const double *xj, double *sp) {
    const double d[3] = {xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]};
    const double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (L <= 0.0) {
      for (int q = 0; q < 6; q++) sp[q] = 0.0;
      return 0.0;
    }
    const double inv = 1.0 / L;
    for (int q = 0; q < 3; q++) {
      sp[q] = d[q];
      sp[3 + q] = d[q] * inv;
    }
    return L;
  };

  double *ls = lsum.data();
  if (!periodic) {
    update_state_grid(ls, p);
  } else {
  const double ref_bot[3] = {st.xc, st.yc, zend[0]}, ref_top[3] = {st.xc, st.yc, zend[1]};
  double vol = 0.0, alat = 0.0, atop = 0.0, arad = 0.0, arad_mid = 0.0;
  // pass 1: neighbours, normal, areas, pressure and dashpot, the right and up springs
  // (each spring once: pass 2 takes a node's left and down springs from its neighbours)
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const int kk = grid_index(tag[i]);
    const int r = kk / ncol, c = kk - r * ncol;
    st.row[i] = r;
    int *nb = &nbr[4 * (size_t) i];
    nb[0] = node(i, r, c - 1);
    nb[1] = node(i, r, c + 1);
    nb[2] = (r > 0) ? node(i, r - 1, c) : i;
    nb[3] = (r < nrow - 1) ? node(i, r + 1, c) : i;
    double *fp = &fpart[12 * (size_t) i];
    double *sp = &spr[12 * (size_t) i];
    fp[0] = fp[1] = fp[2] = 0.0;
    double *e = &st.normal[3 * (size_t) i];
    double tt[3], N[3];
    const double nn = DEMSPH::membrane_normal(x[nb[0]], x[nb[1]], x[nb[2]], x[nb[3]], tt, N);
    const double rx = x[i][0] - st.xc, ry = x[i][1] - st.yc, rn = sqrt(rx * rx + ry * ry);
    st.area[i] = st.area_in[i] = 0.0;
    e[0] = e[1] = e[2] = 0.0;
    if (nn > 0.0) {
      const double area = DEMSPH::membrane_area(nn);
      const double inner = DEMSPH::membrane_inner_fraction(rn, st.rm);
      const double inv = 1.0 / nn;
      e[0] = N[0] * inv;
      e[1] = N[1] * inv;
      e[2] = N[2] * inv;
      st.area[i] = area;
      st.area_in[i] = area * inner;
      // the follower pressure on the inner-face area: p A_in n = p (inner / 4) N
      const double pa = p * 0.25 * inner;
      fp[0] -= pa * N[0];
      fp[1] -= pa * N[1];
      fp[2] -= pa * N[2];
      if (rn > 0.0) {
        const double ar = 0.25 * inner * (N[0] * rx + N[1] * ry) * (1.0 / rn);
        if (r > 0 && r < nrow - 1) arad += ar;
        if (4 * r >= nrow && 4 * r < 3 * nrow) arad_mid += ar;
      }
    }
    // relative dashpot on the velocity relative to the mean of the grid neighbours
    if (cdamp > 0.0)
      for (int d = 0; d < 3; d++) {
        double vm = 0.0;
        for (int q = 0; q < 4; q++) vm += 0.25 * v[nb[q]][d];
        fp[d] -= cdamp * (v[i][d] - vm);
      }
    ls[r] += spring(x[i], x[nb[1]], sp);
    ls[2 * nrow + r] += rn;
    ls[3 * nrow + r] += x[i][2];
    if (r + 1 < nrow) {
      const int ju = nb[3], jd = node(i, r + 1, c + 1);
      ls[nrow + r] += spring(x[i], x[ju], sp + 6);
      DEMSPH::membrane_cell(x[i], x[nb[1]], x[jd], x[ju], vol, alat);
    } else
      for (int q = 6; q < 12; q++) sp[q] = 0.0;
    if (r == nrow - 1) atop += DEMSPH::membrane_top_fan(ref_top, x[i], x[nb[1]], vol);
    if (r == 0) DEMSPH::membrane_bottom_fan(ref_bot, x[i], x[nb[1]], vol);
  }
  // pass 2: f0 = k sum d, uring = u_right + u_left, udown, uup (a local neighbour's right /
  // up spring is this node's left / down one, negated; a ghost's is computed here)
  const double k = kspring;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const int r = st.row[i];
    const int *nb = &nbr[4 * (size_t) i];
    double *fp = &fpart[12 * (size_t) i];
    const double *sr = &spr[12 * (size_t) i];
    double sl[6], sd[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    if (nb[0] < nlocal) {
      for (int q = 0; q < 6; q++) sl[q] = -spr[12 * (size_t) nb[0] + q];
    } else
      spring(x[i], x[nb[0]], sl);
    if (r > 0) {
      if (nb[2] < nlocal) {
        for (int q = 0; q < 6; q++) sd[q] = -spr[12 * (size_t) nb[2] + 6 + q];
      } else
        spring(x[i], x[nb[2]], sd);
    }
    for (int q = 0; q < 3; q++) {
      fp[q] += k * (sl[q] + sr[q] + sd[q] + sr[6 + q]);
      fp[3 + q] = sl[3 + q] + sr[3 + q];
      fp[6 + q] = sd[3 + q];
      fp[9 + q] = sr[9 + q];
    }
  }
  ls[4 * nrow] = vol;
  ls[4 * nrow + 1] = alat;
  ls[4 * nrow + 2] = atop;
  ls[4 * nrow + 3] = arad;
  ls[4 * nrow + 4] = arad_mid;
  }
  MPI_Allreduce(ls, sums.data(), n, MPI_DOUBLE, MPI_SUM, world);

  st.ring.resize(nrow);
  st.axial.resize(nrow);
  st.rrow.resize(nrow);
  st.zrow.resize(nrow);
  for (int r = 0; r < nrow; r++) {
    st.ring[r] = DEMSPH::membrane_ring_spacing(sums[r], ncol);
    st.axial[r] = (r + 1 < nrow) ? sums[nrow + r] / ncol : 0.0;
    st.rrow[r] = sums[2 * nrow + r] / ncol;
    st.zrow[r] = sums[3 * nrow + r] / ncol;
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
}

/* ----------------------------------------------------------------------
   the same as the per-atom passes of update_state, in grid order (non-periodic box): the
   positions of the local and ghost nodes gathered into arrays of the grid with padded
   columns, per-node values computed by branch-free loops over the columns (the compiler
   vectorises them; the per-atom loop was bound by the latency of its square roots and
   divisions), then sums and per-atom outputs of the owned nodes
------------------------------------------------------------------------- */

void FixMembrane::update_state_grid(double *ls, double p)
{
  const int nrow = st.nrow, ncol = st.ncol, nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const int W = ncol + 2;    // padded row: column c at c + 1, columns -1 and ncol wrap
  const int NG = nrow * W;
  double **x = atom->x;
  double **v = atom->v;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  const bool damp = cdamp > 0.0;
  const int nvec = damp ? 6 : 3;
  if ((int) gpos.size() != nvec * NG) gpos.assign((size_t) nvec * NG, 0.0);
  if ((int) gout.size() != 24 * NG) gout.assign((size_t) 24 * NG, 0.0);
  gown.assign((size_t) nrow * ncol, -1);
  double *gx = gpos.data(), *gy = gx + NG, *gz = gy + NG;
  double *gvx = damp ? gz + NG : nullptr, *gvy = damp ? gvx + NG : nullptr, *gvz = damp ? gvy + NG : nullptr;
  // slot of grid node k in the padded arrays (a table: no division per atom)
  if ((int) gslot.size() != nrow * ncol) {
    gslot.resize((size_t) nrow * ncol);
    for (int k = 0; k < nrow * ncol; k++) gslot[k] = (k / ncol) * W + (k % ncol) + 1;
  }
  for (int i = 0; i < nall; i++) {
    if (!(mask[i] & groupbit)) continue;
    const int k = grid_index(tag[i]);
    if (k < 0) continue;
    const int g = gslot[k];
    gx[g] = x[i][0];
    gy[g] = x[i][1];
    gz[g] = x[i][2];
    if (damp) {
      gvx[g] = v[i][0];
      gvy[g] = v[i][1];
      gvz[g] = v[i][2];
    }
    if (i < nlocal) gown[k] = i;
  }
  for (int r = 0; r < nrow; r++) {
    double *arr[6] = {gx, gy, gz, gvx, gvy, gvz};
    for (int q = 0; q < nvec; q++) {
      arr[q][r * W] = arr[q][r * W + ncol];
      arr[q][r * W + ncol + 1] = arr[q][r * W + 1];
    }
  }
  // per-node outputs (24 arrays of NG): 0-2 pressure + dashpot force, 3-5 right spring d,
  // 6-8 right d/L, 9 right L, 10-12 up d, 13-15 up d/L, 16 up L, 17-19 unit normal,
  // 20 area, 21 inner area, 22 radial projected inner area, 23 distance from the axis
  double *o[24];
  for (int q = 0; q < 24; q++) o[q] = gout.data() + (size_t) q * NG;
  std::vector<double> &cellv = gcell;
  if ((int) cellv.size() != 2 * NG) cellv.assign(2 * (size_t) NG, 0.0);
  double *cvol = cellv.data(), *carea = cvol + NG;
  const double xc = st.xc, yc = st.yc, rm = st.rm, cd = cdamp;
  const double tiny = 1.0e-300;    // guards of the divisions (selects, no branches)
  const double *__restrict X = gx, *__restrict Y = gy, *__restrict Z = gz;
  double *__restrict f0x = o[0], *__restrict f0y = o[1], *__restrict f0z = o[2];
  double *__restrict drx = o[3], *__restrict dry = o[4], *__restrict drz = o[5];
  double *__restrict urx = o[6], *__restrict ury = o[7], *__restrict urz = o[8], *__restrict Lr = o[9];
  double *__restrict ex = o[17], *__restrict ey = o[18], *__restrict ez = o[19];
  double *__restrict ar = o[20], *__restrict ai = o[21], *__restrict arp = o[22], *__restrict rad = o[23];
  for (int r = 0; r < nrow; r++) {
    const int rd = (r > 0) ? r - 1 : r, ru = (r < nrow - 1) ? r + 1 : r;
    const bool up = r + 1 < nrow;
    const int b = r * W + 1, bd = rd * W + 1, bu = ru * W + 1;
    // the arrays do not overlap: no run-time alias checks (too many for the vectoriser)
#pragma GCC ivdep
    for (int c = 0; c < ncol; c++) {
      const int g = b + c;
      const double px = X[g], py = Y[g], pz = Z[g];
      const double tx = X[g + 1] - X[g - 1], ty = Y[g + 1] - Y[g - 1], tzz = Z[g + 1] - Z[g - 1];
      const double zx = X[bu + c] - X[bd + c], zy = Y[bu + c] - Y[bd + c], zz = Z[bu + c] - Z[bd + c];
      const double Nx = ty * zz - tzz * zy, Ny = tzz * zx - tx * zz, Nz = tx * zy - ty * zx;
      const double nn = sqrt(Nx * Nx + Ny * Ny + Nz * Nz);
      const double rx = px - xc, ry = py - yc, rn = sqrt(rx * rx + ry * ry);
      // rn + tiny == rn for any rn > 1e-284: a guard without a comparison (vectorisable)
      const double irn = 1.0 / (rn + tiny);
      const double dr = rn - rm;
      const double inner = 0.5 * (dr + fabs(dr)) * irn;    // (r - r_m) / r, 0 inside r_m
      const double inv = 1.0 / (nn + tiny);
      const double pa = p * 0.25 * inner;
      ex[g] = Nx * inv;
      ey[g] = Ny * inv;
      ez[g] = Nz * inv;
      ar[g] = 0.25 * nn;
      ai[g] = 0.25 * nn * inner;
      arp[g] = 0.25 * inner * (Nx * rx + Ny * ry) * irn;
      rad[g] = rn;
      f0x[g] = -pa * Nx;
      f0y[g] = -pa * Ny;
      f0z[g] = -pa * Nz;
      // right spring
      const double dx = X[g + 1] - px, dy = Y[g + 1] - py, dz = Z[g + 1] - pz;
      const double L = sqrt(dx * dx + dy * dy + dz * dz);
      const double li = 1.0 / (L + tiny);
      drx[g] = dx;
      dry[g] = dy;
      drz[g] = dz;
      urx[g] = dx * li;
      ury[g] = dy * li;
      urz[g] = dz * li;
      Lr[g] = L;
    }
    if (damp)
#pragma GCC ivdep
      for (int c = 0; c < ncol; c++) {
        const int g = b + c;
        const double vmx = 0.25 * gvx[g - 1] + 0.25 * gvx[g + 1] + 0.25 * gvx[bd + c] + 0.25 * gvx[bu + c];
        const double vmy = 0.25 * gvy[g - 1] + 0.25 * gvy[g + 1] + 0.25 * gvy[bd + c] + 0.25 * gvy[bu + c];
        const double vmz = 0.25 * gvz[g - 1] + 0.25 * gvz[g + 1] + 0.25 * gvz[bd + c] + 0.25 * gvz[bu + c];
        o[0][g] -= cd * (gvx[g] - vmx);
        o[1][g] -= cd * (gvy[g] - vmy);
        o[2][g] -= cd * (gvz[g] - vmz);
      }
    if (up) {
      double *__restrict dux = o[10], *__restrict duy = o[11], *__restrict duz = o[12];
      double *__restrict uux = o[13], *__restrict uuy = o[14], *__restrict uuz = o[15], *__restrict Lu = o[16];
#pragma GCC ivdep
      for (int c = 0; c < ncol; c++) {
        const int g = b + c, gu = bu + c;
        const double dx = X[gu] - X[g], dy = Y[gu] - Y[g], dz = Z[gu] - Z[g];
        const double L = sqrt(dx * dx + dy * dy + dz * dz);
        const double li = 1.0 / (L + tiny);
        dux[g] = dx;
        duy[g] = dy;
        duz[g] = dz;
        uux[g] = dx * li;
        uuy[g] = dy * li;
        uuz[g] = dz * li;
        Lu[g] = L;
      }
      // the cell p, right, upper right, up: triangles (p, pr, pd) and (p, pd, pu), the
      // arithmetic of demsph_membrane.h (membrane_cell) written out for the vectoriser
      double *__restrict CV = cvol, *__restrict CA = carea;
#pragma GCC ivdep
      for (int c = 0; c < ncol; c++) {
        const int g = b + c, gu = bu + c;
        const double ax = X[g], ay = Y[g], az = Z[g];
        const double bx = X[g + 1], by = Y[g + 1], bz = Z[g + 1];      // right
        const double cx = X[gu + 1], cy = Y[gu + 1], cz = Z[gu + 1];   // upper right
        const double qx = X[gu], qy = Y[gu], qz = Z[gu];               // up
        double vol = 0.0, area = 0.0;
        {
          const double ux = bx - ax, uy = by - ay, uz = bz - az, wx = cx - ax, wy = cy - ay, wz = cz - az;
          const double nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx;
          area += 0.5 * sqrt(nx * nx + ny * ny + nz * nz);
          vol += (ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)) / 6.0;
        }
        {
          const double ux = cx - ax, uy = cy - ay, uz = cz - az, wx = qx - ax, wy = qy - ay, wz = qz - az;
          const double nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx;
          area += 0.5 * sqrt(nx * nx + ny * ny + nz * nz);
          vol += (ax * (cy * qz - cz * qy) + ay * (cz * qx - cx * qz) + az * (cx * qy - cy * qx)) / 6.0;
        }
        CV[g] = vol;
        CA[g] = area;
      }
    }
  }
  // sums and per-atom outputs of the owned nodes
  const double ref_bot[3] = {st.xc, st.yc, zend[0]}, ref_top[3] = {st.xc, st.yc, zend[1]};
  double vol = 0.0, alat = 0.0, atop = 0.0, arad = 0.0, arad_mid = 0.0;
  const double k = kspring;
  for (int r = 0; r < nrow; r++) {
    const bool rows = r > 0 && r < nrow - 1, mid = 4 * r >= nrow && 4 * r < 3 * nrow;
    for (int c = 0; c < ncol; c++) {
      const int i = gown[r * ncol + c];
      if (i < 0) continue;
      const int g = r * W + c + 1, gl = g - 1, gd = g - W;
      ls[r] += o[9][g];
      ls[2 * nrow + r] += o[23][g];
      ls[3 * nrow + r] += gz[g];
      if (rows) arad += o[22][g];
      if (mid) arad_mid += o[22][g];
      if (r + 1 < nrow) {
        ls[nrow + r] += o[16][g];
        vol += cvol[g];
        alat += carea[g];
      }
      const double p3[3] = {gx[g], gy[g], gz[g]}, pr3[3] = {gx[g + 1], gy[g + 1], gz[g + 1]};
      if (r == nrow - 1) atop += DEMSPH::membrane_top_fan(ref_top, p3, pr3, vol);
      if (r == 0) DEMSPH::membrane_bottom_fan(ref_bot, p3, pr3, vol);
      // the per-atom state
      st.row[i] = r;
      st.normal[3 * (size_t) i] = o[17][g];
      st.normal[3 * (size_t) i + 1] = o[18][g];
      st.normal[3 * (size_t) i + 2] = o[19][g];
      st.area[i] = o[20][g];
      st.area_in[i] = o[21][g];
      // f0 = pressure + dashpot + k sum d; uring, udown, uup (left = -right of the left
      // neighbour, down = -up of the lower one)
      double *fp = &fpart[12 * (size_t) i];
      const int gl2 = (c == 0) ? r * W + ncol : gl;    // the left neighbour's own slot
      for (int q = 0; q < 3; q++) {
        const double dl = -o[3 + q][gl2], ul = -o[6 + q][gl2];
        const double dd = (r > 0) ? -o[10 + q][gd] : 0.0, ud = (r > 0) ? -o[13 + q][gd] : 0.0;
        const double du = (r + 1 < nrow) ? o[10 + q][g] : 0.0, uu = (r + 1 < nrow) ? o[13 + q][g] : 0.0;
        fp[q] = o[q][g] + k * (dl + o[3 + q][g] + dd + du);
        fp[3 + q] = ul + o[6 + q][g];
        fp[6 + q] = ud;
        fp[9 + q] = uu;
      }
    }
  }
  ls[4 * nrow] = vol;
  ls[4 * nrow + 1] = alat;
  ls[4 * nrow + 2] = atop;
  ls[4 * nrow + 3] = arad;
  ls[4 * nrow + 4] = arad_mid;
}

/* ----------------------------------------------------------------------
   F_i = sum_nbr k (|d| - l0) d / |d| - p A_in n - dashpot
       = f0 - k l_ring uring - k l_down udown - k l_up uup     (f0, u from pre_force)
------------------------------------------------------------------------- */

void FixMembrane::post_force(int)
{
  const int nrow = st.nrow, ncol = st.ncol, nlocal = atom->nlocal;
  double **f = atom->f;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  if (st.stamp != update->ntimestep || nmax_state < nlocal) update_state();
  // rest follow: the rows' current spacing; rest fixed: frozen at the first step after the
  // switch (or restored from a restart file)
  if (rest_follow || (int) ltrow.size() != nrow) ltrow = st.ring;
  if ((int) lz.size() != nrow + 1) lz.assign(nrow + 1, 0.0);
  for (int r = 0; r + 1 < nrow; r++) lz[r] = DEMSPH::membrane_axial_rest(sums[nrow + r], ncol, axial_pre);
  const double k = kspring;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const int row = st.row[i];
    const double *fp = &fpart[12 * (size_t) i];
    const double kr = k * ltrow[row], kd = (row > 0) ? k * lz[row - 1] : 0.0, ku = k * lz[row];
    if (row == 0 || row == nrow - 1) {
      // the end rows stay in their planes; clamped: also at their radius
      if (!clamp_ends) {
        f[i][0] += fp[0] - kr * fp[3] - kd * fp[6] - ku * fp[9];
        f[i][1] += fp[1] - kr * fp[4] - kd * fp[7] - ku * fp[10];
      } else
        f[i][0] = f[i][1] = 0.0;
      f[i][2] = 0.0;
      continue;
    }
    for (int d = 0; d < 3; d++) f[i][d] += fp[d] - kr * fp[3 + d] - kd * fp[6 + d] - ku * fp[9 + d];
  }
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
}

double FixMembrane::memory_usage()
{
  return (double) (st.normal.size() + st.area.size() + st.area_in.size() + fpart.size() + spr.size()) * sizeof(double) +
      (double) nbr.size() * sizeof(int);
}
