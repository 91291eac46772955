/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: compute triaxial (see doc/compute_triaxial.rst)

   Reads, never writes: the membrane state of fix membrane (volume V, height H, projected
   inner areas, row radii), the walls of fix wall/clump (normal force on the top and
   bottom walls), and the radial sums that pair granular/clump tallies while it computes
   the contacts (demsph_tally.h: the radial components of the full grain-membrane contact
   forces on the nodes of rows 1 .. nrow-2 and of the middle half), over the projected
   inner-face area of the same rows: from the pair and wall forces alone, independent of
   what other fixes add to f[].  One MPI_Allreduce (3 doubles) per step the vector is
   invoked, none for the scalar.
------------------------------------------------------------------------- */

#include "compute_triaxial.h"

#include "atom.h"
#include "comm.h"
#include "demsph_styles.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "fix.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

/* ----------------------------------------------------------------------
   compute ID grains triaxial membrane FIX_ID walls BOTTOM_ID TOP_ID [reference V0 H0]
       [property NAME|none]
------------------------------------------------------------------------- */

ComputeTriaxial::ComputeTriaxial(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), mem(nullptr)
{
  walls[0] = walls[1] = nullptr;
  wall_index[0] = wall_index[1] = -1;
  vref = href = 0.0;
  ref_set = 0;
  grain_volume = 0.0;
  contact[0] = contact[1] = contact[2] = 0.0;
  contact_stamp = -1;
  int iarg = 3;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    auto need = [&](int n) {
      if (iarg + n >= narg) utils::missing_cmd_args(FLERR, fmt::format("compute triaxial {}", kw), error);
    };
    if (strcmp(kw, "membrane") == 0) {
      need(1);
      mem_id = arg[iarg + 1];
      iarg += 2;
    } else if (strcmp(kw, "walls") == 0) {
      need(2);
      wall_id[0] = arg[iarg + 1];
      wall_id[1] = arg[iarg + 2];
      iarg += 3;
    } else if (strcmp(kw, "reference") == 0) {
      need(2);
      vref = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      href = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (vref <= 0.0) error->all(FLERR, "Illegal compute triaxial reference V0 {}: must be > 0", arg[iarg + 1]);
      if (href <= 0.0) error->all(FLERR, "Illegal compute triaxial reference H0 {}: must be > 0", arg[iarg + 2]);
      ref_set = 1;
      iarg += 3;
    } else if (strcmp(kw, "property") == 0) {
      need(1);
      geom.parse(arg[iarg + 1]);
      iarg += 2;
    } else
      error->all(FLERR, "Unknown compute triaxial keyword {}", kw);
  }
  if (mem_id.empty()) error->all(FLERR, "Compute triaxial: missing keyword membrane FIX_ID");
  if (wall_id[0].empty()) error->all(FLERR, "Compute triaxial: missing keyword walls BOTTOM_ID TOP_ID");

  scalar_flag = 1;    // the cross-section V / H alone (cheap: no contact evaluation)
  extscalar = 0;
  vector_flag = 1;
  size_vector = NOUT;
  extvector = 0;
  memory->create(vector, NOUT, "triaxial:vector");
  for (int k = 0; k < NOUT; k++) vector[k] = 0.0;
}

ComputeTriaxial::~ComputeTriaxial()
{
  memory->destroy(vector);
}

/* ---------------------------------------------------------------------- */

void ComputeTriaxial::init()
{
  // the membrane
  Fix *fm = modify->get_fix_by_id(mem_id);
  if (!fm) error->all(FLERR, "Compute triaxial membrane: fix {} does not exist", mem_id);
  int dim = 0;
  mem = (const DEMSPH::MembraneState *) fm->extract(DEMSPH::MembraneState::EXTRACT_KEY, dim);
  if (!mem) error->all(FLERR, "Compute triaxial membrane: fix {} is not a fix membrane (it is {})", mem_id, fm->style);
  // the walls: the lo wall of the bottom fix, the hi wall of the top fix
  for (int e = 0; e < 2; e++) {
    Fix *fw = modify->get_fix_by_id(wall_id[e]);
    if (!fw) error->all(FLERR, "Compute triaxial walls: fix {} does not exist", wall_id[e]);
    walls[e] = (const DEMSPH::WallState *) fw->extract(DEMSPH::WallState::EXTRACT_KEY, dim);
    if (!walls[e]) error->all(FLERR, "Compute triaxial walls: fix {} is not a fix wall/clump (it is {})", wall_id[e], fw->style);
    wall_index[e] = -1;
    for (int w = 0; w < walls[e]->nwall; w++)
      if (walls[e]->wall[w].style == DEMSPH::WALL_ZPLANE && walls[e]->wall[w].side == e) wall_index[e] = w;
    if (wall_index[e] < 0)
      error->all(FLERR, "Compute triaxial walls: fix {} has no zplane {} wall", wall_id[e], e ? "HI" : "LO");
  }
  geom.init(lmp, true);
  const DEMSPH::ClumpView cv = geom.view(atom);

  // the grains and the membrane must not share an atom type
  const int nt = atom->ntypes;
  std::vector<int> loc(2 * (nt + 1), 0), all(2 * (nt + 1), 0);
  double vg = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (atom->mask[i] & groupbit) {
      loc[atom->type[i]] = 1;
      vg += cv.volume(i);
    }
    if (atom->mask[i] & mem->groupbit) loc[nt + 1 + atom->type[i]] = 1;
  }
  MPI_Allreduce(loc.data(), all.data(), 2 * (nt + 1), MPI_INT, MPI_MAX, world);
  MPI_Allreduce(&vg, &grain_volume, 1, MPI_DOUBLE, MPI_SUM, world);
  for (int a = 1; a <= nt; a++)
    if (all[a] && all[nt + 1 + a])
      error->all(FLERR, "Compute triaxial: atom type {} is both in group {} and in the membrane of fix {}",
                 a, group->names[igroup], mem_id);
  // the radial sums, tallied by pair granular/clump (every sub-style of that name) while it
  // computes the contacts
  tallies.clear();
  DEMSPH::RadialTally t;
  t.owner = id;
  t.grainbit = groupbit;
  t.nodebit = mem->groupbit;
  t.xc = mem->xc;
  t.yc = mem->yc;
  t.first = mem->first;
  t.nrow = mem->nrow;
  t.ncol = mem->ncol;
  for (auto &e : DEMSPH::extract_all(lmp, DEMSPH::RadialTallies::EXTRACT_KEY)) {
    auto *reg = (DEMSPH::RadialTallies *) e.ptr;
    tallies.emplace_back(reg, reg->add(t));
  }
  if (tallies.empty())
    error->all(FLERR, "Compute triaxial needs pair_style granular/clump (it tallies the grain-membrane "
               "contact forces)");
}

/* ----------------------------------------------------------------------
   grain-membrane contact sums and escapes of this step (once per step)
------------------------------------------------------------------------- */

void ComputeTriaxial::contacts()
{
  double **x = atom->x;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int nrow = mem->nrow;
  double loc[3] = {0.0, 0.0, 0.0};
  for (auto &e : tallies) {
    const DEMSPH::RadialTally &t = e.first->list[e.second];
    if (t.stamp != update->ntimestep)
      error->all(FLERR, "Compute triaxial {}: the grain-membrane contact forces are of step {}, not of the "
                 "current step {} (pair granular/clump has not computed this step)", id, t.stamp,
                 update->ntimestep);
    loc[0] += t.sum[0];
    loc[1] += t.sum[1];
  }
  // the forces of fix membrane's backstop on the nodes (grains pushed back through the
  // gaps between nodes) are grain-membrane forces too
  if (mem->backstop_stamp == update->ntimestep) {
    loc[0] += mem->backstop_radial[0];
    loc[1] += mem->backstop_radial[1];
  }

  // escapes: grain centres beyond an end plane or outside the membrane's closed surface
  // (outside_surface: rays against the node triangles), when the four nodes of its cell
  // (from its height and angle) are here; a grain whose cell is not here is far from the
  // membrane: inside or outside the circle with the row polygons' area about their
  // centroid (linear between rows)
  const double H = mem->height, zbot = mem->zbot, ztop = mem->ztop, xa = mem->xc, ya = mem->yc;
  const double rows_per_z = (H > 0.0) ? (nrow - 1) / H : 0.0;
  const double *arow = mem->arow.data(), *xrow = mem->xrow.data(), *yrow = mem->yrow.data();
  const double *th0 = mem->th0.data();
  const int ncol = mem->ncol;
  const double cols_per_rad = ncol / (2.0 * M_PI);
  const tagint first = (tagint) mem->first;
  // per row the smallest squared distance from the axis of its nodes on this rank (local
  // and ghost): a grain closer to the axis than all of them is inside its cell (whose mean
  // radius is not smaller), without the cell lookup; 0 for a row with no node here
  r2min.assign(nrow, -1.0);
  const int nall = nlocal + atom->nghost;
  const tagint *tag = atom->tag;
  const long long nnode = (long long) nrow * ncol;
  if ((long long) rowtab.size() != nnode) {
    rowtab.resize(nnode);    // row of grid node k (a table: no division per atom)
    for (long long k = 0; k < nnode; k++) rowtab[k] = (int) (k / ncol);
  }
  for (int j = 0; j < nall; j++) {
    if (!(mask[j] & mem->groupbit)) continue;
    const long long k = (long long) tag[j] - mem->first;
    if (k < 0 || k >= nnode) continue;
    const int r = rowtab[k];
    const double dx = x[j][0] - xa, dy = x[j][1] - ya, r2 = dx * dx + dy * dy;
    if (r2min[r] < 0.0 || r2 < r2min[r]) r2min[r] = r2;
  }
  for (double &v : r2min) v = MAX(v, 0.0);
  // the nodes here (for the ray test of the escapes): index, angle, z ranges of the rows
  nodeidx.assign(nnode, -1);
  for (int j = 0; j < nall; j++) {
    if (!(mask[j] & mem->groupbit)) continue;
    const long long k = (long long) tag[j] - mem->first;
    if (k >= 0 && k < nnode && nodeidx[k] < 0) nodeidx[k] = j;
  }
  const long long ncell = (long long) (nrow - 1) * ncol;
  cellok.assign(ncell, 0);
  cellgeo.assign(5 * ncell, 0.0);
  rowzlo.assign(nrow, 1.0e300);
  rowzhi.assign(nrow, -1.0e300);
  for (int r = 0; r + 1 < nrow; r++)
    for (int c = 0; c < ncol; c++) {
      const int c1 = (c + 1 == ncol) ? 0 : c + 1;
      const int js[4] = {nodeidx[r * ncol + c], nodeidx[r * ncol + c1], nodeidx[(r + 1) * ncol + c],
                         nodeidx[(r + 1) * ncol + c1]};
      if (js[0] < 0 || js[1] < 0 || js[2] < 0 || js[3] < 0) continue;
      const long long q = (long long) r * ncol + c;
      double *cg = &cellgeo[5 * q];
      cg[0] = 1.0e300;
      cg[1] = -1.0e300;
      cg[2] = atan2(x[js[0]][1] - ya, x[js[0]][0] - xa);
      cg[3] = 0.0;
      cg[4] = 0.0;
      for (const int j : js) {
        cg[0] = MIN(cg[0], x[j][2]);
        cg[1] = MAX(cg[1], x[j][2]);
        const double t = remainder(atan2(x[j][1] - ya, x[j][0] - xa) - cg[2], 2.0 * M_PI);
        cg[3] = MIN(cg[3], t);
        cg[4] = MAX(cg[4], t);
      }
      if (cg[4] - cg[3] > M_PI) continue;    // a cell around the axis: no angular range
      cellok[q] = 1;
      rowzlo[r] = MIN(rowzlo[r], cg[0]);
      rowzhi[r] = MAX(rowzhi[r], cg[1]);
    }
  double nesc = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double z = x[i][2];
    bool out = (z < zbot || z > ztop);
    if (!out && H > 0.0) {
      const double rf = (z - zbot) * rows_per_z;
      const int r0 = MIN(nrow - 2, MAX(0, (int) rf));    // rf >= 0 here: (int) is floor
      const double px = x[i][0] - xa, py = x[i][1] - ya;
      if (px * px + py * py < MIN(r2min[r0], r2min[r0 + 1])) continue;    // inside
      double u = (atan2(py, px) - th0[r0]) * cols_per_rad;
      u -= ncol * floor(u / ncol);
      const int c0 = MIN(ncol - 1, (int) u), c1 = (c0 + 1) % ncol;
      const tagint t[4] = {first + (tagint) r0 * ncol + c0, first + (tagint) r0 * ncol + c1,
                           first + (tagint) (r0 + 1) * ncol + c0, first + (tagint) (r0 + 1) * ncol + c1};
      double rl = 0.0;
      bool here = true;
      for (int q = 0; q < 4 && here; q++) {
        const int j = atom->map(t[q]);
        if (j < 0) here = false;
        else rl += 0.25 * sqrt((x[j][0] - xa) * (x[j][0] - xa) + (x[j][1] - ya) * (x[j][1] - ya));
      }
      if (here) {
        // outside when a ray from the centre crosses the membrane surface an even number
        // of times (a grain in a fold of a wrinkled membrane can be farther from the axis
        // than the mean radius of its cell's nodes and still inside, and one next to a dent
        // nearer and outside); the mean radius when no cell at its height is here
        out = px * px + py * py > rl * rl;
        bool decided = false;
        const bool o = outside_surface(x[i], decided);
        if (decided) out = o;
      } else {
        const double w = MIN(1.0, MAX(0.0, rf - r0));
        const double a = (1.0 - w) * arow[r0] + w * arow[r0 + 1];
        const double cx = (1.0 - w) * xrow[r0] + w * xrow[r0 + 1];
        const double cy = (1.0 - w) * yrow[r0] + w * yrow[r0 + 1];
        const double dx = x[i][0] - cx, dy = x[i][1] - cy;
        out = M_PI * (dx * dx + dy * dy) > a;    // outside the circle of area a
      }
    }
    if (out) nesc += 1.0;
  }
  loc[2] = nesc;
  MPI_Allreduce(loc, contact, 3, MPI_DOUBLE, MPI_SUM, world);
  contact_stamp = update->ntimestep;
}

/* ----------------------------------------------------------------------
   is the point p outside the membrane's closed surface (the node-centre triangles, two
   per cell, as its volume)?  Three nearly radial rays from p (0 and +-1e-3 rad about the
   axis; the majority of their parities decides, so that a ray through an edge shared by
   two triangles does not): a radial ray keeps its height and angle, so it can cross only
   the cells whose height range and angular range hold those of p, however folded the
   membrane is (the cells are found from their nodes, not from the grid's undeformed
   layout).  Cells with a node not on this rank are skipped (the ghost cutoff of the
   grain-node contacts covers the membrane next to a grain); decided = false when no cell
   at p's height is here.
------------------------------------------------------------------------- */

bool ComputeTriaxial::outside_surface(const double *p, bool &decided)
{
  const int nrow = mem->nrow, ncol = mem->ncol;
  double **x = atom->x;
  const double zmargin = 1.0e-4, thmargin = 3.0e-3;
  const double px = p[0] - mem->xc, py = p[1] - mem->yc, rho = sqrt(px * px + py * py);
  decided = false;
  if (!(rho > 0.0)) return false;
  const double thp = atan2(py, px);
  cand.clear();
  for (int r = 0; r + 1 < nrow; r++) {
    if (p[2] < rowzlo[r] - zmargin || p[2] > rowzhi[r] + zmargin) continue;
    for (int c = 0; c < ncol; c++) {
      const long long q = (long long) r * ncol + c;
      if (!cellok[q]) continue;
      const double *cg = &cellgeo[5 * q];
      if (p[2] < cg[0] - zmargin || p[2] > cg[1] + zmargin) continue;
      const double t = remainder(thp - cg[2], 2.0 * M_PI);
      if (t < cg[3] - thmargin || t > cg[4] + thmargin) continue;
      cand.push_back((int) q);
    }
  }
  if (cand.empty()) return false;
  decided = true;
  const double ux = px / rho, uy = py / rho;
  int odd = 0;
  for (int k = -1; k <= 1; k++) {
    const double cs = cos(1.0e-3 * k), sn = sin(1.0e-3 * k);
    const double d[3] = {cs * ux - sn * uy, sn * ux + cs * uy, 1.0e-3 * k * k};
    int n = 0;
    for (const int q : cand) {
      const int r = q / ncol, c = q % ncol, c1 = (c + 1 == ncol) ? 0 : c + 1;
      const int ja = nodeidx[r * ncol + c], jb = nodeidx[r * ncol + c1];
      const int jc = nodeidx[(r + 1) * ncol + c], jd = nodeidx[(r + 1) * ncol + c1];
      if (DEMSPH::membrane_ray_crosses(p, d, x[ja], x[jb], x[jd])) n++;
      if (DEMSPH::membrane_ray_crosses(p, d, x[ja], x[jd], x[jc])) n++;
    }
    odd += n % 2;
  }
  return odd < 2;
}

/* ---------------------------------------------------------------------- */

double ComputeTriaxial::compute_scalar()
{
  invoked_scalar = update->ntimestep;
  if (mem->stamp != update->ntimestep)
    error->all(FLERR, "Compute triaxial {}: the state of fix membrane {} is of step {}, not of the current "
               "step {} (is the fix active?)", id, mem_id, mem->stamp, update->ntimestep);
  scalar = (mem->height > 0.0) ? mem->volume / mem->height : 0.0;
  return scalar;
}

double ComputeTriaxial::specimen_volume()
{
  if (mem->stamp != update->ntimestep)
    error->all(FLERR, "Compute triaxial {}: the state of fix membrane {} is of step {}, not of the current "
               "step {} (is the fix active?)", id, mem_id, mem->stamp, update->ntimestep);
  return mem->volume;
}

double ComputeTriaxial::specimen_height()
{
  specimen_volume();    // the same check
  return mem->height;
}

void ComputeTriaxial::compute_vector()
{
  if (mem->stamp != update->ntimestep)
    error->all(FLERR, "Compute triaxial {}: the state of fix membrane {} is of step {}, not of the current "
               "step {} (is the fix active?)", id, mem_id, mem->stamp, update->ntimestep);
  contacts();
  const double V = mem->volume, H = mem->height;
  if (!ref_set) {
    vref = V;
    href = H;
    ref_set = 1;
  }
  const double area = (H > 0.0) ? V / H : 0.0;
  const double ftop = walls[1]->fn[wall_index[1]], fbot = walls[0]->fn[wall_index[0]];
  const double s1 = (area > 0.0) ? ftop / area : 0.0;
  const double sr = (mem->area_radial > 0.0) ? contact[0] / mem->area_radial : 0.0;
  const double srm = (mem->area_radial_mid > 0.0) ? contact[1] / mem->area_radial_mid : 0.0;
  vector[0] = V;
  vector[1] = H;
  vector[2] = 1.0 - H / href;
  vector[3] = 1.0 - V / vref;
  vector[4] = s1;
  vector[5] = sr;
  vector[6] = s1 - sr;
  vector[7] = (s1 + 2.0 * sr) / 3.0;
  vector[8] = (V > 0.0) ? 1.0 - grain_volume / V : 0.0;
  vector[9] = contact[2];
  vector[10] = area;
  vector[11] = srm;
  vector[12] = mem->pressure;
  vector[13] = ftop;
  vector[14] = fbot;
  // the wall forces are those of this step only after both walls' force evaluation: cache
  // the vector then only (a servo that reads the area earlier in the step gets it fresh)
  if (walls[0]->stamp == update->ntimestep && walls[1]->stamp == update->ntimestep)
    invoked_vector = update->ntimestep;
}
