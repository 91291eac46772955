/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: fix membrane/boundary (see doc/fix_membrane_boundary.rst)

   fix ID group membrane/boundary membrane MEMBRANE_ID [walls BOTTOM_ID TOP_ID]

   Each atom of the group (SPH boundary particles of pair sph/porous) follows one membrane
   node of fix MEMBRANE_ID or one end plane.  At the first set-up it is attached: below the
   bottom / above the top plane to that plane (offset o1 = z - z_plane; x, y are kept),
   else to the nearest membrane node k, with the offset d = x - x_k in the node's frame
   (e_n, e_t, e_b): e_n the outward normal of the grid (demsph_membrane.h, as fix membrane
   uses it), e_t along the ring, e_b = e_n x e_t.  Before every force computation:
     x = x_k + o1 e_n + o2 e_t + o3 e_b,  v = v_k      (membrane)
     z = z_plane + o1,  v = (0, 0, v_plane)          (end planes)
   and a forward communication sends x, v of the boundary atoms to their ghost copies.
   The planes are the LO zplane wall of fix BOTTOM_ID and the HI zplane wall of fix TOP_ID
   (fix wall/clump, their position and rate), or without "walls" the membrane's end planes
   at rest.  The anchors migrate with the atoms and are kept in restart files.  This fix
   only reads the membrane's and the walls' shared state (extract); neither calls it back.

   contain FLUID (optional): a no-penetration backstop for the pore fluid.  Boundary
   particles repel fluid only through the SPH pressure sums, which do not forbid
   penetration: a fluid particle that gets in between them feels them on all sides and can
   drift through (measured: the saturated example lost fluid particles at 4 % strain).
   After every integration step, an atom of group FLUID beyond the membrane's node surface
   (radius R(z) = sqrt(A_row / pi) about the row centroid, interpolated between the rows of
   the step's shared state) or beyond an end plane is reflected back (mirror position,
   normal velocity reversed relative to the plane), and counted: the fix's scalar.
   open bottom|top|both (optional, with contain): no reflection beyond that end plane, a
   drained platen where fix sph/open lets the fluid leave; beyond it the radial backstop
   uses the end row's circle.
------------------------------------------------------------------------- */

#include "fix_membrane_boundary.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "pair_sph_porous.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

FixMembraneBoundary::FixMembraneBoundary(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), mem(nullptr), anchor(nullptr)
{
  wall_state[0] = wall_state[1] = nullptr;
  wall_index[0] = wall_index[1] = -1;
  periodic = 0;
  contain_group = -1;
  contain_bit = 0;
  ncontained = 0.0;
  warned_contain = 0;
  open_end[0] = open_end[1] = 0;
  every = nullptr;
  int iarg = 3;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "membrane") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "fix membrane/boundary membrane", error);
      membrane_id = arg[iarg + 1];
      iarg += 2;
    } else if (strcmp(arg[iarg], "walls") == 0) {
      if (iarg + 3 > narg) utils::missing_cmd_args(FLERR, "fix membrane/boundary walls", error);
      wall_id[0] = arg[iarg + 1];
      wall_id[1] = arg[iarg + 2];
      iarg += 3;
    } else if (strcmp(arg[iarg], "contain") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "fix membrane/boundary contain", error);
      contain_group = group->find(arg[iarg + 1]);
      if (contain_group < 0)
        error->all(FLERR, "Fix membrane/boundary contain: group {} does not exist", arg[iarg + 1]);
      contain_bit = group->bitmask[contain_group];
      iarg += 2;
    } else if (strcmp(arg[iarg], "open") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "fix membrane/boundary open", error);
      const std::string w = arg[iarg + 1];
      if (w == "bottom") open_end[0] = 1;
      else if (w == "top") open_end[1] = 1;
      else if (w == "both") open_end[0] = open_end[1] = 1;
      else if (w == "none") open_end[0] = open_end[1] = 0;
      else
        error->all(FLERR, "Fix membrane/boundary open {}: must be bottom, top, both or none", w);
      iarg += 2;
    } else
      error->all(FLERR, "Unknown fix membrane/boundary keyword {}", arg[iarg]);
  }
  if (membrane_id.empty()) error->all(FLERR, "Fix membrane/boundary: missing keyword membrane ID");
  if ((open_end[0] || open_end[1]) && contain_group < 0)
    error->all(FLERR, "Fix membrane/boundary open: needs contain FLUID (open names the end planes "
               "the contained fluid may cross)");
  if (atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "Fix membrane/boundary requires an atom map (atom_modify map array or hash)");

  comm_forward = 6;
  restart_peratom = 1;
  create_attribute = 1;
  peratom_flag = 1;    // f_ID[1..4]: the anchors
  size_peratom_cols = 4;
  peratom_freq = 1;
  maxexchange = 4;
  if (contain_group >= 0) {
    scalar_flag = 1;    // f_ID: fluid atoms reflected so far
    global_freq = 1;
    extscalar = 0;
  }
  FixMembraneBoundary::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) FixMembraneBoundary::set_arrays(i);
}

FixMembraneBoundary::~FixMembraneBoundary()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(anchor);
}

int FixMembraneBoundary::setmask()
{
  int mask = PRE_FORCE;
  if (contain_group >= 0) mask |= POST_INTEGRATE;
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixMembraneBoundary::init()
{
  periodic = domain->xperiodic || domain->yperiodic || domain->zperiodic;

  // the membrane's shared state
  Fix *fm = modify->get_fix_by_id(membrane_id);
  if (!fm) error->all(FLERR, "Fix membrane/boundary: fix {} does not exist", membrane_id);
  int dim = 0;
  mem = (const DEMSPH::MembraneState *) fm->extract(DEMSPH::MembraneState::EXTRACT_KEY, dim);
  if (!mem)
    error->all(FLERR, "Fix membrane/boundary: fix {} is not a fix membrane (it is {})", membrane_id,
               fm->style);

  // the end planes: the LO zplane wall of the bottom fix, the HI one of the top fix
  for (int e = 0; e < 2; e++) {
    wall_state[e] = nullptr;
    if (wall_id[e].empty()) continue;
    Fix *f = modify->get_fix_by_id(wall_id[e]);
    if (!f) error->all(FLERR, "Fix membrane/boundary walls: fix {} does not exist", wall_id[e]);
    auto *ws = (const DEMSPH::WallState *) f->extract(DEMSPH::WallState::EXTRACT_KEY, dim);
    if (!ws)
      error->all(FLERR, "Fix membrane/boundary walls: fix {} is not a fix wall/clump (it is {})",
                 wall_id[e], f->style);
    wall_index[e] = -1;
    for (int w = 0; w < ws->nwall; w++)
      if (ws->wall[w].style == DEMSPH::WALL_ZPLANE && ws->wall[w].side == e) wall_index[e] = w;
    if (wall_index[e] < 0)
      error->all(FLERR, "Fix membrane/boundary walls: fix {} has no zplane {} wall", wall_id[e],
                 e ? "HI" : "LO");
    wall_state[e] = ws;
  }

  // the atoms are boundary particles of pair sph/porous, not membrane nodes
  auto *sph = dynamic_cast<PairSPHPorous *>(force->pair_match("sph/porous", 1));
  if (!sph)
    error->all(FLERR, "Fix membrane/boundary needs pair_style sph/porous (alone or in hybrid/overlay)");
  const int *role = (const int *) sph->extract("role", dim);
  every = (const int *) sph->extract("every", dim);
  int loc[3] = {0, 0, 0}, all[3];
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    loc[0]++;
    if (role[atom->type[i]] != PairSPHPorous::BOUNDARY) loc[1] = MAX(loc[1], atom->type[i]);
    if (atom->mask[i] & mem->groupbit) loc[2]++;
  }
  MPI_Allreduce(loc, all, 1, MPI_INT, MPI_SUM, world);
  MPI_Allreduce(loc + 1, all + 1, 1, MPI_INT, MPI_MAX, world);
  MPI_Allreduce(loc + 2, all + 2, 1, MPI_INT, MPI_SUM, world);
  if (all[1])
    error->all(FLERR, "Fix membrane/boundary {}: atom type {} is not a boundary type of pair sph/porous",
               id, all[1]);
  if (all[2])
    error->all(FLERR, "Fix membrane/boundary {}: {} atoms of group {} are membrane nodes", id, all[2],
               group->names[igroup]);
  if (contain_group >= 0) {
    // the contained group: fluid particles of the pair, none of them boundary or membrane
    int bad[2] = {0, 0}, badall[2];
    for (int i = 0; i < atom->nlocal; i++) {
      if (!(atom->mask[i] & contain_bit)) continue;
      if (role[atom->type[i]] != PairSPHPorous::FLUID) bad[0] = MAX(bad[0], atom->type[i]);
      if ((atom->mask[i] & groupbit) || (atom->mask[i] & mem->groupbit)) bad[1]++;
    }
    MPI_Allreduce(bad, badall, 1, MPI_INT, MPI_MAX, world);
    MPI_Allreduce(bad + 1, badall + 1, 1, MPI_INT, MPI_SUM, world);
    if (badall[0])
      error->all(FLERR, "Fix membrane/boundary {} contain {}: atom type {} is not a fluid type of "
                 "pair sph/porous", id, group->names[contain_group], badall[0]);
    if (badall[1])
      error->all(FLERR, "Fix membrane/boundary {} contain {}: {} atoms of the group are boundary "
                 "particles or membrane nodes", id, group->names[contain_group], badall[1]);
  }
  if (all[0] == 0 && comm->me == 0)
    error->warning(FLERR, "Fix membrane/boundary group {} is empty", group->names[igroup]);
  // the fix moves them: no integrator may move them too
  for (auto &f : modify->get_fix_list()) {
    if (f == this || !f->time_integrate) continue;
    int n = 0, nall = 0;
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & groupbit) && (atom->mask[i] & f->groupbit)) n++;
    MPI_Allreduce(&n, &nall, 1, MPI_INT, MPI_SUM, world);
    if (nall)
      error->all(FLERR, "Fix membrane/boundary {}: fix {} integrates {} of its atoms; fix "
                 "membrane/boundary moves them (leave them out of the integrator's group)", id,
                 f->id, nall);
  }
}

/* ----------------------------------------------------------------------
   end plane e (0 bottom, 1 top): position and velocity
------------------------------------------------------------------------- */

void FixMembraneBoundary::plane(int e, double &z, double &vz) const
{
  if (wall_state[e]) {
    z = wall_state[e]->wall[wall_index[e]].pos;
    vz = wall_state[e]->rate[wall_index[e]];    // d(pos)/dt of the plane
  } else {
    z = e ? mem->ztop : mem->zbot;
    vz = 0.0;
  }
}

/* ----------------------------------------------------------------------
   attach the atoms that are not attached yet (first set-up, atoms created later)
------------------------------------------------------------------------- */

void FixMembraneBoundary::attach()
{
  int n = 0, nall = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && anchor[i][0] == 0.0) n++;
  MPI_Allreduce(&n, &nall, 1, MPI_INT, MPI_SUM, world);
  if (nall == 0) return;

  // all node positions on every rank (once: at attachment)
  const int nrow = mem->nrow, ncol = mem->ncol;
  const tagint first = (tagint) mem->first;
  const size_t nnode = (size_t) nrow * ncol;
  std::vector<double> mx(3 * nnode, 0.0), loc(3 * nnode, 0.0);
  std::vector<int> have(nnode, 0), allhave(nnode, 0);
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & mem->groupbit)) continue;
    const bigint k = (bigint) atom->tag[i] - first;
    if (k < 0 || k >= (bigint) nnode) continue;
    double xi[3];
    domain->unmap(atom->x[i], atom->image[i], xi);
    for (int d = 0; d < 3; d++) loc[3 * k + d] = xi[d];
    have[k] = 1;
  }
  MPI_Allreduce(loc.data(), mx.data(), 3 * nnode, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(have.data(), allhave.data(), nnode, MPI_INT, MPI_SUM, world);
  for (size_t k = 0; k < nnode; k++)
    if (allhave[k] != 1)
      error->all(FLERR, "Fix membrane/boundary: membrane node {} found {} times", first + (tagint) k,
                 allhave[k]);

  std::vector<double> rz(nrow, 0.0);
  for (int r = 0; r < nrow; r++)
    for (int c = 0; c < ncol; c++) rz[r] += mx[3 * ((size_t) r * ncol + c) + 2] / ncol;
  auto node = [&](int r, int c) { return &mx[3 * ((size_t) r * ncol + ((c % ncol + ncol) % ncol))]; };
  double zp[2], vp[2];
  plane(0, zp[0], vp[0]);
  plane(1, zp[1], vp[1]);
  double dmax = 0.0;
  // per box direction: the largest |offset component|, plus half the offset for the frame
  // turning by up to 30 degrees as the membrane bulges
  double dcomp[3] = {0.0, 0.0, 0.0};
  int nfail = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || anchor[i][0] != 0.0) continue;
    double xi[3];
    domain->unmap(atom->x[i], atom->image[i], xi);
    if (xi[2] < zp[0] || xi[2] > zp[1]) {
      const bool top = xi[2] > zp[1];
      anchor[i][0] = top ? -2.0 : -1.0;
      anchor[i][1] = xi[2] - (top ? zp[1] : zp[0]);
      anchor[i][2] = anchor[i][3] = 0.0;
      continue;
    }
    int r0 = 0;
    for (int r = 1; r < nrow; r++)
      if (fabs(rz[r] - xi[2]) < fabs(rz[r0] - xi[2])) r0 = r;
    int best = -1;
    double d2best = 1.0e300;
    for (int r = MAX(0, r0 - 3); r <= MIN(nrow - 1, r0 + 3); r++)
      for (int c = 0; c < ncol; c++) {
        const double *m = node(r, c);
        const double d2 = (xi[0] - m[0]) * (xi[0] - m[0]) + (xi[1] - m[1]) * (xi[1] - m[1]) +
            (xi[2] - m[2]) * (xi[2] - m[2]);
        if (d2 < d2best) {
          d2best = d2;
          best = r * ncol + c;
        }
      }
    const int r = best / ncol, c = best % ncol;
    double e[3][3];
    if (!DEMSPH::membrane_frame(node(r, c - 1), node(r, c + 1), node(r > 0 ? r - 1 : r, c),
                    node(r < nrow - 1 ? r + 1 : r, c), e)) {
      nfail++;
      continue;
    }
    const double *m = node(r, c);
    const double d[3] = {xi[0] - m[0], xi[1] - m[1], xi[2] - m[2]};
    anchor[i][0] = (double) (first + best);
    for (int k = 0; k < 3; k++) anchor[i][1 + k] = d[0] * e[k][0] + d[1] * e[k][1] + d[2] * e[k][2];
    dmax = MAX(dmax, sqrt(d2best));
    for (int k = 0; k < 3; k++) dcomp[k] = MAX(dcomp[k], fabs(d[k]) + 0.5 * sqrt(d2best));
  }
  int fall = 0;
  MPI_Allreduce(&nfail, &fall, 1, MPI_INT, MPI_SUM, world);
  if (fall) error->all(FLERR, "Fix membrane/boundary: {} atoms found a degenerate membrane node", fall);
  double bmax = 0.0, cmax[3];
  MPI_Allreduce(&dmax, &bmax, 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(dcomp, cmax, 3, MPI_DOUBLE, MPI_MAX, world);
  // a boundary atom needs its node and the node's grid neighbours among its rank's atoms.
  // With brick communication only the directions the processor grid splits (or that are
  // periodic) make ghosts, and there the offset's component counts (with a triaxial
  // specimen on processors 1 1 N, its z component: a few mm, where the full offset is the
  // boundary layers' thickness); with tiled communication the full offset
  double spacing = 0.0;
  for (double s : mem->ring) spacing = MAX(spacing, s);
  for (double s : mem->axial) spacing = MAX(spacing, s);
  double reach = 0.0;
  if (comm->style == Comm::BRICK) {
    for (int k = 0; k < 3; k++)
      if (comm->procgrid[k] > 1 || domain->periodicity[k]) reach = MAX(reach, MIN(cmax[k], bmax));
  } else
    reach = bmax;
  const double need = reach + 1.5 * spacing;
  const double cut = MAX(comm->cutghostuser, neighbor->cutneighmax);
  if (comm->nprocs > 1 && need > cut)
    error->all(FLERR, "Fix membrane/boundary: atoms up to {:.6g} from their membrane node (up to {:.6g} "
               "along the directions the processors split) need a ghost cutoff of at least {:.6g} "
               "(now {:.6g}): use comm_modify cutoff", bmax, reach, need, cut);
}

/* ----------------------------------------------------------------------
   place every boundary atom from its anchor; forward x, v to the ghosts
------------------------------------------------------------------------- */

void FixMembraneBoundary::place()
{
  double **x = atom->x;
  double **v = atom->v;
  int *mask = atom->mask;
  const int nrow = mem->nrow, ncol = mem->ncol;
  const tagint first = (tagint) mem->first;
  double zp[2], vp[2];
  plane(0, zp[0], vp[0]);
  plane(1, zp[1], vp[1]);
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double code = anchor[i][0];
    if (code < 0.0) {
      const int top = (code < -1.5) ? 1 : 0;
      x[i][2] = zp[top] + anchor[i][1];
      v[i][0] = v[i][1] = 0.0;
      v[i][2] = vp[top];
      continue;
    }
    const tagint t = (tagint) code;
    const bigint k = (bigint) t - first;
    if (code == 0.0 || k < 0 || k >= (bigint) nrow * ncol)
      error->one(FLERR, "Fix membrane/boundary atom {} is not attached", atom->tag[i]);
    const int row = (int) (k / ncol), col = (int) (k % ncol);
    const tagint base = first + (tagint) row * ncol;
    const tagint tn[5] = {t, base + (col + ncol - 1) % ncol, base + (col + 1) % ncol,
                          (row > 0) ? t - ncol : t, (row < nrow - 1) ? t + ncol : t};
    int j[5];
    for (int q = 0; q < 5; q++) {
      j[q] = atom->map(tn[q]);
      if (j[q] < 0)
        error->one(FLERR, "Fix membrane/boundary: membrane atom {} (followed by boundary atom {}) is "
                   "not on this rank or its ghosts: increase comm_modify cutoff", tn[q], atom->tag[i]);
      // the image nearest to the boundary atom only matters in a periodic box
      if (periodic) j[q] = domain->closest_image(i, j[q]);
    }
    double e[3][3];
    if (!DEMSPH::membrane_frame(x[j[1]], x[j[2]], x[j[3]], x[j[4]], e))
      error->one(FLERR, "Fix membrane/boundary: degenerate membrane node {}", t);
    for (int d = 0; d < 3; d++) {
      x[i][d] = x[j[0]][d] + anchor[i][1] * e[0][d] + anchor[i][2] * e[1][d] + anchor[i][3] * e[2][d];
      v[i][d] = v[j[0]][d];
    }
  }
  comm->forward_comm(this);
}

/* ----------------------------------------------------------------------
   contain: reflect fluid atoms that crossed the membrane's node surface or an end plane
   (positions of this step, membrane state of the last force computation)
------------------------------------------------------------------------- */

void FixMembraneBoundary::post_integrate()
{
  const int nrow = mem->nrow;
  if (mem->stamp < 0 || nrow < 2 || (int) mem->arow.size() != nrow) return;
  double **x = atom->x;
  double **v = atom->v;
  int *mask = atom->mask;
  double zp[2], vp[2];
  plane(0, zp[0], vp[0]);
  plane(1, zp[1], vp[1]);
  const double *zr = mem->zrow.data();
  const double pi = 3.14159265358979323846;
  int n = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & contain_bit)) continue;
    // end planes: mirror about the plane, normal velocity reversed relative to it (not at an
    // open end: fluid beyond it is fix sph/open's buffer)
    if (x[i][2] < zp[0]) {
      if (!open_end[0]) {
        x[i][2] = 2.0 * zp[0] - x[i][2];
        v[i][2] = 2.0 * vp[0] - v[i][2];
        n++;
      }
    } else if (x[i][2] > zp[1]) {
      if (!open_end[1]) {
        x[i][2] = 2.0 * zp[1] - x[i][2];
        v[i][2] = 2.0 * vp[1] - v[i][2];
        n++;
      }
    }
    // the rows about this height (rows are ordered in z, row 0 at the bottom)
    const double z = x[i][2];
    // r: the last row below z among rows 0..nrow-2 (the first of zr[1..nrow-2] that is not
    // below z, one back; a bisection: this runs for every fluid atom every step)
    const int r = (int) (std::lower_bound(zr + 1, zr + nrow - 1, z) - (zr + 1));
    double s = (zr[r + 1] != zr[r]) ? (z - zr[r]) / (zr[r + 1] - zr[r]) : 0.0;
    s = MAX(0.0, MIN(1.0, s));
    const double R = (1.0 - s) * sqrt(MAX(mem->arow[r], 0.0) / pi) +
        s * sqrt(MAX(mem->arow[r + 1], 0.0) / pi);
    const double xc = (1.0 - s) * mem->xrow[r] + s * mem->xrow[r + 1];
    const double yc = (1.0 - s) * mem->yrow[r] + s * mem->yrow[r + 1];
    const double dx = x[i][0] - xc, dy = x[i][1] - yc;
    const double rad = sqrt(dx * dx + dy * dy);
    if (!(R > 0.0) || rad <= R) continue;
    const double ex = dx / rad, ey = dy / rad;
    const double rn = MAX(2.0 * R - rad, 0.0);
    x[i][0] = xc + rn * ex;
    x[i][1] = yc + rn * ey;
    const double vr = v[i][0] * ex + v[i][1] * ey;
    if (vr > 0.0) {
      v[i][0] -= 2.0 * vr * ex;
      v[i][1] -= 2.0 * vr * ey;
    }
    n++;
  }
  // counted per rank (no collective call per step); the scalar sums the ranks
  ncontained += n;
  if (n > 0 && !warned_contain) {
    error->warning(FLERR, "Fix membrane/boundary {}: fluid atoms crossed the membrane or an end "
                   "plane at step {} and were reflected back (contain; f_{} counts them)", id,
                   update->ntimestep, id);
    warned_contain = 1;
  }
}

double FixMembraneBoundary::compute_scalar()
{
  double all = 0.0;
  MPI_Allreduce(&ncontained, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

void FixMembraneBoundary::setup_pre_force(int)
{
  attach();
  place();
}

void FixMembraneBoundary::pre_force(int)
{
  // the boundary atoms take part in the pair's full evaluations only: with every N > 1 they
  // are placed before those (steps that are multiples of N) and on the steps that rebuilt
  // the neighbor lists (so that their stored positions never lag more than N steps)
  if (every && *every > 1 && neighbor->ago != 0 && update->ntimestep % *every != 0) return;
  place();
}

/* ---------------------------------------------------------------------- */

int FixMembraneBoundary::pack_forward_comm(int n, int *list, double *buf, int pbc_flag, int *pbc)
{
  double **x = atom->x;
  double **v = atom->v;
  int *mask = atom->mask;
  double dx = 0.0, dy = 0.0, dz = 0.0;
  if (pbc_flag) {
    if (domain->triclinic == 0) {
      dx = pbc[0] * domain->xprd;
      dy = pbc[1] * domain->yprd;
      dz = pbc[2] * domain->zprd;
    } else {
      dx = pbc[0] * domain->xprd + pbc[5] * domain->xy + pbc[4] * domain->xz;
      dy = pbc[1] * domain->yprd + pbc[3] * domain->yz;
      dz = pbc[2] * domain->zprd;
    }
  }
  // only the boundary atoms (the receiver knows them by their mask, a border quantity)
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    if (!(mask[j] & groupbit)) continue;
    buf[m++] = x[j][0] + dx;
    buf[m++] = x[j][1] + dy;
    buf[m++] = x[j][2] + dz;
    buf[m++] = v[j][0];
    buf[m++] = v[j][1];
    buf[m++] = v[j][2];
  }
  return m;
}

void FixMembraneBoundary::unpack_forward_comm(int n, int first_atom, double *buf)
{
  double **x = atom->x;
  double **v = atom->v;
  int *mask = atom->mask;
  int m = 0;
  for (int i = first_atom; i < first_atom + n; i++) {
    if (!(mask[i] & groupbit)) continue;
    x[i][0] = buf[m++];
    x[i][1] = buf[m++];
    x[i][2] = buf[m++];
    v[i][0] = buf[m++];
    v[i][1] = buf[m++];
    v[i][2] = buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

void FixMembraneBoundary::grow_arrays(int nmax)
{
  memory->grow(anchor, nmax, 4, "membrane/boundary:anchor");
  array_atom = anchor;
}

void FixMembraneBoundary::copy_arrays(int i, int j, int)
{
  for (int k = 0; k < 4; k++) anchor[j][k] = anchor[i][k];
}

void FixMembraneBoundary::set_arrays(int i)
{
  for (int k = 0; k < 4; k++) anchor[i][k] = 0.0;
}

int FixMembraneBoundary::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < 4; k++) buf[k] = anchor[i][k];
  return 4;
}

int FixMembraneBoundary::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < 4; k++) anchor[nlocal][k] = buf[k];
  return 4;
}

int FixMembraneBoundary::pack_restart(int i, double *buf)
{
  // the first value is the count of values of this fix, itself included
  buf[0] = 5;
  for (int k = 0; k < 4; k++) buf[1 + k] = anchor[i][k];
  return 5;
}

void FixMembraneBoundary::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  for (int k = 0; k < 4; k++) anchor[nlocal][k] = extra[nlocal][m++];
}

int FixMembraneBoundary::size_restart(int)
{
  return 5;
}

int FixMembraneBoundary::maxsize_restart()
{
  return 5;
}

double FixMembraneBoundary::memory_usage()
{
  return (double) atom->nmax * 4 * sizeof(double);
}
