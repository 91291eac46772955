/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: fix membrane/wall (see doc/fix_membrane_wall.rst)

   Membrane: atoms of the fix group with tags first + row * ncol + col (row 0 at the
   bottom platen, row nrow-1 at the top one, col counterclockwise about the axis).  With
   t_theta = x(row, col+1) - x(row, col-1) and t_z = x(row+1 or row, col) - x(row-1 or row, col):
     n_i = t_theta x t_z / |t_theta x t_z|   (outward: e_theta x e_z = e_r)
     A_i = |t_theta x t_z| / 4                (tributary area; half a cell at the end rows)
     F_i = -p A_i (r_i - r_m) / r_i n_i + sum_nbr k (|d| - l0) d / |d|
   (r_i the node's distance from the axis, r_m the particle radius: the pressure acts on the
   specimen's boundary, the inner face of the membrane particles, whose volume is V below)
   with l0 for the ring springs the current mean spacing of the row (rest follow: no hoop
   stress from a change of radius, the membrane only keeps its nodes evenly spaced) or the
   spacing frozen by fix_modify ID rest fixed (hoop tension when the specimen bulges), and
   for the axial ones (1 - tension) times the current mean distance of the two rows (over
   the columns): the membrane carries a fixed axial pretension k * tension * spacing per
   spring, which keeps it from wrapping around the grains and from opening gaps, whatever
   the axial strain and the bulging, and adds only k * tension * (meridian curvature) to
   the confinement.  The end rows are clamped to the platens (their O-rings): they keep their radius
   and move with the platens.

   Platens: frictionless planes; each sphere of a grain (clump: x +/- a e) that overlaps a
   platen gets the normal force of the grain contact law (demsph_contact.h, kt = mu = 0,
   coefficients from a material file) and its torque about the clump centre.

   Volume: the membrane centre surface (two triangles per grid cell) closed by the platen
   discs, by the divergence theorem V_c = 1/6 sum a.(b x c) over outward triangles; the
   specimen volume is V = V_c - r_m A_lateral (inner face of the membrane particles).
------------------------------------------------------------------------- */

#include "fix_membrane_wall.h"

#include "atom.h"
#include "comm.h"
#include "demsph_clump.h"
#include "demsph_material.h"
#include "demsph_servo.h"
#include "domain.h"
#include "error.h"
#include "group.h"
#include "input.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "pair_sph_porous.h"
#include "update.h"
#include "variable.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

// the grid's normal at a node from its left, right, lower and upper neighbours:
// t_theta = x_right - x_left, t_z = x_up - x_down, n = t_theta x t_z (unnormalised, 4 A_i
// long); returns |n| (post_force: pressure and areas; node_frame: boundary particles)
static double grid_normal(const double *xl, const double *xr, const double *xd, const double *xu,
                          double tt[3], double n[3])
{
  const double tz[3] = {xu[0] - xd[0], xu[1] - xd[1], xu[2] - xd[2]};
  for (int d = 0; d < 3; d++) tt[d] = xr[d] - xl[d];
  n[0] = tt[1] * tz[2] - tt[2] * tz[1];
  n[1] = tt[2] * tz[0] - tt[0] * tz[2];
  n[2] = tt[0] * tz[1] - tt[1] * tz[0];
  return sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

/* ---------------------------------------------------------------------- */

FixMembraneWall::FixMembraneWall(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), pvar(nullptr)
{
  nrow = ncol = 0;
  first = 0;
  xc = yc = 0.0;
  pressure = -1.0;
  pvar_index = -1;
  kspring = -1.0;
  lt0 = 0.0;
  rest_follow = 1;
  clamp_ends = 0;
  axial_pre = 0.1;
  cdamp = 0.0;
  rm = 0.0;
  zbot = ztop = 0.0;
  vtop = 0.0;
  top_mode = TOP_FIXED;
  servo_p = servo_gain = servo_vmax = 0.0;
  platen = {0.0, 0.0, 0.0, 0.0, 0.0};
  grain_group = -1;
  grain_bit = 0;
  check_every = 100;
  vref = href = 0.0;
  ref_set = 0;
  ftop = fbot = sigma_r = sigma_r_mid = 0.0;
  ntop_contacts = 0;
  nescape = warned_escape = 0;
  dt_limit = 0.0;
  mx_stamp = geo_stamp = sums_stamp = -1;
  grain_volume = 0.0;
  bgroup = -1;
  bbit = 0;
  anchor = nullptr;

  int have_grid = 0, have_axis = 0, have_platens = 0, have_mat = 0;
  int iarg = 3;
  auto need = [&](int n) {
    if (iarg + n >= narg) error->all(FLERR, "Fix membrane/wall keyword {} needs {} value(s)", arg[iarg], n);
  };
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "grid") == 0) {
      need(3);
      nrow = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      ncol = utils::inumeric(FLERR, arg[iarg + 2], false, lmp);
      first = utils::tnumeric(FLERR, arg[iarg + 3], false, lmp);
      if (nrow < 2) error->all(FLERR, "Illegal fix membrane/wall grid rows {}: must be >= 2", arg[iarg + 1]);
      if (ncol < 4) error->all(FLERR, "Illegal fix membrane/wall grid columns {}: must be >= 4", arg[iarg + 2]);
      if (first < 1) error->all(FLERR, "Illegal fix membrane/wall grid first ID {}: must be >= 1", arg[iarg + 3]);
      have_grid = 1;
      iarg += 4;
    } else if (strcmp(kw, "axis") == 0) {
      need(2);
      xc = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      yc = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      have_axis = 1;
      iarg += 3;
    } else if (strcmp(kw, "pressure") == 0) {
      need(1);
      if (utils::strmatch(arg[iarg + 1], "^v_")) {
        delete[] pvar;
        pvar = utils::strdup(arg[iarg + 1] + 2);
        pressure = 0.0;
      } else {
        pressure = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        if (pressure < 0.0) error->all(FLERR, "Illegal fix membrane/wall pressure {}: must be >= 0", arg[iarg + 1]);
      }
      iarg += 2;
    } else if (strcmp(kw, "kspring") == 0) {
      need(1);
      kspring = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (kspring <= 0.0) error->all(FLERR, "Illegal fix membrane/wall kspring {}: must be > 0", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "platens") == 0) {
      need(2);
      zbot = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      ztop = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (ztop <= zbot) error->all(FLERR, "Illegal fix membrane/wall platens {} {}: top must be above bottom",
                                   arg[iarg + 1], arg[iarg + 2]);
      have_platens = 1;
      iarg += 3;
    } else if (strcmp(kw, "grains") == 0) {
      need(1);
      grain_group = group->find(arg[iarg + 1]);
      if (grain_group < 0) error->all(FLERR, "Fix membrane/wall grains: group {} does not exist", arg[iarg + 1]);
      grain_bit = group->bitmask[grain_group];
      iarg += 2;
    } else if (strcmp(kw, "material") == 0) {
      need(2);
      const auto m = DEMSPH::read_material(lmp, arg[iarg + 1], arg[iarg + 2], "fix membrane/wall");
      platen = m.c;
      platen.kt = platen.mu = platen.zt = 0.0;    // frictionless platens
      have_mat = 1;
      iarg += 3;
    } else if (strcmp(kw, "top") == 0) {
      parse_top(narg, arg, iarg);
    } else if (strcmp(kw, "damping") == 0) {
      need(1);
      cdamp = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (cdamp < 0.0) error->all(FLERR, "Illegal fix membrane/wall damping {}: must be >= 0", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "tension") == 0) {
      need(1);
      axial_pre = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (axial_pre < 0.0 || axial_pre >= 0.5)
        error->all(FLERR, "Illegal fix membrane/wall tension {}: must be in [0, 0.5)", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "ends") == 0) {
      need(1);
      if (strcmp(arg[iarg + 1], "free") == 0) clamp_ends = 0;
      else if (strcmp(arg[iarg + 1], "clamped") == 0) clamp_ends = 1;
      else error->all(FLERR, "Illegal fix membrane/wall ends {}: must be free or clamped", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "rest") == 0) {
      need(1);
      if (strcmp(arg[iarg + 1], "follow") == 0) rest_follow = 1;
      else if (strcmp(arg[iarg + 1], "fixed") == 0) rest_follow = 0;
      else error->all(FLERR, "Illegal fix membrane/wall rest {}: must be follow or fixed", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "boundary") == 0) {
      need(1);
      bgroup = group->find(arg[iarg + 1]);
      if (bgroup < 0) error->all(FLERR, "Fix membrane/wall boundary: group {} does not exist", arg[iarg + 1]);
      bbit = group->bitmask[bgroup];
      iarg += 2;
    } else if (strcmp(kw, "property") == 0) {
      need(1);
      geom.parse(arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "dtcheck") == 0) {
      need(1);
      dtlimits.mode = DEMSPH::parse_dtcheck(lmp, "fix membrane/wall", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "check") == 0) {
      need(1);
      check_every = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      if (check_every < 1) error->all(FLERR, "Illegal fix membrane/wall check {}: must be >= 1", arg[iarg + 1]);
      iarg += 2;
    } else
      error->all(FLERR, "Unknown fix membrane/wall keyword {}", kw);
  }
  if (!have_grid) error->all(FLERR, "Fix membrane/wall: missing keyword grid NROW NCOL FIRST");
  if (!have_axis) error->all(FLERR, "Fix membrane/wall: missing keyword axis XC YC");
  if (pressure < 0.0) error->all(FLERR, "Fix membrane/wall: missing keyword pressure");
  if (kspring < 0.0) error->all(FLERR, "Fix membrane/wall: missing keyword kspring");
  if (!have_platens) error->all(FLERR, "Fix membrane/wall: missing keyword platens ZBOT ZTOP");
  if (grain_group < 0) error->all(FLERR, "Fix membrane/wall: missing keyword grains GROUP");
  if (!have_mat) error->all(FLERR, "Fix membrane/wall: missing keyword material FILE NAME (platen contact)");
  if (!atom->rmass_flag || !atom->radius_flag || !atom->torque_flag)
    error->all(FLERR, "Fix membrane/wall requires atom_style sphere");
  if (atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "Fix membrane/wall requires an atom map (atom_modify map array or hash)");

  vector_flag = 1;
  size_vector = 16;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  dynamic_group_allow = 0;
  mx.assign(3 * (size_t) nrow * ncol, 0.0);

  if (bgroup >= 0) {
    if (bgroup == igroup || bgroup == grain_group)
      error->all(FLERR, "Fix membrane/wall boundary: group {} must differ from the membrane and grains groups",
                 group->names[bgroup]);
    comm_forward = 6;
    restart_peratom = 1;
    create_attribute = 1;
    peratom_flag = 1;    // f_ID[1..4]: the anchors (dump, tests)
    size_peratom_cols = 4;
    peratom_freq = 1;
    FixMembraneWall::grow_arrays(atom->nmax);
    atom->add_callback(Atom::GROW);
    atom->add_callback(Atom::RESTART);
    for (int i = 0; i < atom->nlocal; i++) FixMembraneWall::set_arrays(i);
  }
}

FixMembraneWall::~FixMembraneWall()
{
  delete[] pvar;
  if (bgroup >= 0) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(anchor);
}

void FixMembraneWall::post_constructor()
{
  DEMSPH::ensure_dtguard(lmp);
}

void *FixMembraneWall::extract(const char *str, int &dim)
{
  dim = 0;
  if (strcmp(str, DEMSPH::ClumpGeometry::EXTRACT_KEY) == 0) return (void *) &geom;
  if (strcmp(str, DEMSPH::DtLimits::EXTRACT_KEY) == 0) return (void *) &dtlimits;
  return nullptr;
}

int FixMembraneWall::setmask()
{
  int mask = POST_INTEGRATE | POST_FORCE;
  if (bgroup >= 0) mask |= PRE_FORCE;
  return mask;
}

/* ----------------------------------------------------------------------
   top fixed | top velocity V | top servo P GAIN VMAX
------------------------------------------------------------------------- */

void FixMembraneWall::parse_top(int narg, char **arg, int &iarg)
{
  if (iarg + 2 > narg) error->all(FLERR, "Fix membrane/wall top needs fixed, velocity V or servo P ALPHA VMAX");
  const char *mode = arg[iarg + 1];
  if (strcmp(mode, "fixed") == 0) {
    top_mode = TOP_FIXED;
    vtop = 0.0;
    iarg += 2;
  } else if (strcmp(mode, "velocity") == 0) {
    if (iarg + 3 > narg) error->all(FLERR, "Fix membrane/wall top velocity needs a value");
    top_mode = TOP_VELOCITY;
    vtop = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
    iarg += 3;
  } else if (strcmp(mode, "servo") == 0) {
    if (iarg + 5 > narg) error->all(FLERR, "Fix membrane/wall top servo needs P ALPHA VMAX");
    top_mode = TOP_SERVO;
    servo_p = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
    servo_gain = utils::numeric(FLERR, arg[iarg + 3], false, lmp);
    servo_vmax = utils::numeric(FLERR, arg[iarg + 4], false, lmp);
    if (servo_p < 0.0) error->all(FLERR, "Illegal fix membrane/wall top servo pressure {}: must be >= 0", arg[iarg + 2]);
    if (servo_gain <= 0.0 || servo_gain > 1.0)
      error->all(FLERR, "Illegal fix membrane/wall top servo alpha {}: must be in (0,1]", arg[iarg + 3]);
    if (servo_vmax <= 0.0) error->all(FLERR, "Illegal fix membrane/wall top servo vmax {}: must be > 0", arg[iarg + 4]);
    iarg += 5;
  } else
    error->all(FLERR, "Illegal fix membrane/wall top {}: must be fixed, velocity or servo", mode);
}

/* ----------------------------------------------------------------------
   fix_modify ID top ... | pressure P | reference
------------------------------------------------------------------------- */

int FixMembraneWall::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "top") == 0) {
    int iarg = 0;
    parse_top(narg, arg, iarg);
    return iarg;
  }
  if (strcmp(arg[0], "pressure") == 0) {
    if (narg < 2) error->all(FLERR, "fix_modify membrane/wall pressure needs a value");
    delete[] pvar;
    pvar = nullptr;
    if (utils::strmatch(arg[1], "^v_")) {
      pvar = utils::strdup(arg[1] + 2);
    } else {
      pressure = utils::numeric(FLERR, arg[1], false, lmp);
      if (pressure < 0.0) error->all(FLERR, "Illegal fix_modify membrane/wall pressure {}: must be >= 0", arg[1]);
    }
    return 2;
  }
  if (strcmp(arg[0], "rest") == 0) {
    if (narg < 2) error->all(FLERR, "fix_modify membrane/wall rest needs follow or fixed");
    if (strcmp(arg[1], "follow") == 0) rest_follow = 1;
    else if (strcmp(arg[1], "fixed") == 0) {
      rest_follow = 0;
      ltrow.clear();    // frozen at the current spacing at the next setup
    } else
      error->all(FLERR, "Illegal fix_modify membrane/wall rest {}: must be follow or fixed", arg[1]);
    return 2;
  }
  if (strcmp(arg[0], "reference") == 0) {
    ref_set = 0;    // taken at the next setup or output
    vref = href = 0.0;
    return 1;
  }
  return 0;
}

/* ---------------------------------------------------------------------- */

int FixMembraneWall::grid_index(tagint t) const
{
  const bigint k = (bigint) t - (bigint) first;
  if (k < 0 || k >= (bigint) nrow * ncol) return -1;
  return (int) k;
}

double FixMembraneWall::current_pressure()
{
  if (!pvar) return pressure;
  if (pvar_index < 0) pvar_index = input->variable->find(pvar);
  if (pvar_index < 0) error->all(FLERR, "Fix membrane/wall: variable {} does not exist", pvar);
  const double p = input->variable->compute_equal(pvar_index);
  if (p < 0.0) error->all(FLERR, "Fix membrane/wall: variable {} gives a negative pressure {}", pvar, p);
  return p;
}

void FixMembraneWall::init()
{
  if (pvar) {
    pvar_index = input->variable->find(pvar);
    if (pvar_index < 0) error->all(FLERR, "Fix membrane/wall: variable {} does not exist", pvar);
    if (!input->variable->equalstyle(pvar_index))
      error->all(FLERR, "Fix membrane/wall: variable {} is not equal-style", pvar);
  }
  geom.init(lmp, true);
  const DEMSPH::ClumpView cv = geom.view(atom);

  // the group must be exactly the grid's atoms; the grains must not be membrane atoms
  int nbad = 0, nmem = 0, noverlap = 0;
  double rmin = 1.0e300, rmax = 0.0, mmin = 1.0e300, vg = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    const int k = grid_index(atom->tag[i]);
    const bool inmem = atom->mask[i] & groupbit;
    if (inmem) {
      if (k < 0) nbad++;
      nmem++;
      rmin = MIN(rmin, atom->radius[i]);
      rmax = MAX(rmax, atom->radius[i]);
      mmin = MIN(mmin, atom->rmass[i]);
    } else if (k >= 0)
      nbad++;
    if ((atom->mask[i] & grain_bit)) {
      if (inmem) noverlap++;
      vg += cv.volume(i);
    }
  }
  int loc[3] = {nbad, nmem, noverlap}, all[3];
  MPI_Allreduce(loc, all, 3, MPI_INT, MPI_SUM, world);
  if (all[0])
    error->all(FLERR, "Fix membrane/wall: {} atoms break the grid: the group must be exactly the atoms with "
               "IDs {} to {}", all[0], first, first + (bigint) nrow * ncol - 1);
  if (all[1] != nrow * ncol)
    error->all(FLERR, "Fix membrane/wall: group {} has {} atoms, the grid {} x {} needs {}",
               group->names[igroup], all[1], nrow, ncol, nrow * ncol);
  if (all[2]) error->all(FLERR, "Fix membrane/wall: the grains group overlaps the membrane group");
  MPI_Allreduce(&vg, &grain_volume, 1, MPI_DOUBLE, MPI_SUM, world);
  double r2[2] = {-rmin, rmax}, r2all[2];
  MPI_Allreduce(r2, r2all, 2, MPI_DOUBLE, MPI_MAX, world);
  rm = r2all[1];
  double mall;
  MPI_Allreduce(&mmin, &mall, 1, MPI_DOUBLE, MPI_MIN, world);

  if (bgroup >= 0) init_boundary();

  // time step of the spring net: omega_max = 2 sqrt(2 k / m) (square grid, 4 neighbours);
  // explicit integration needs dt < 2 / omega_max, the guard keeps a factor 2
  dt_limit = 0.5 / sqrt(2.0 * kspring / mall);
  // the explicit dashpot needs cdamp dt / m < 2 (relative velocity, factor 2 for the mean)
  if (cdamp > 0.0) dt_limit = MIN(dt_limit, 0.5 * mall / cdamp);
  dtlimits.clear();
  dtlimits.add(dt_limit, fmt::format("membrane springs, min(0.5 / sqrt(2 k / m_min), 0.5 m_min / "
                                     "damping) with k = {:.6g}, m_min = {:.6g} kg, damping = {:.6g}",
                                     kspring, mall, cdamp));
}

/* ----------------------------------------------------------------------
   gather the positions of all membrane nodes on all ranks
------------------------------------------------------------------------- */

void FixMembraneWall::gather()
{
  if (mx_stamp == update->ntimestep) return;
  std::vector<double> loc(mx.size(), 0.0);
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const int k = grid_index(atom->tag[i]);
    double xi[3] = {atom->x[i][0], atom->x[i][1], atom->x[i][2]};
    domain->unmap(atom->x[i], atom->image[i], xi);
    loc[3 * k] = xi[0];
    loc[3 * k + 1] = xi[1];
    loc[3 * k + 2] = xi[2];
  }
  MPI_Allreduce(loc.data(), mx.data(), (int) mx.size(), MPI_DOUBLE, MPI_SUM, world);
  mx_stamp = update->ntimestep;
}

/* ----------------------------------------------------------------------
   mean distance of ring neighbours in each row (from the gathered positions)
------------------------------------------------------------------------- */

void FixMembraneWall::axial_spacing(std::vector<double> &out)
{
  local_sums();
  out.assign(nrow, 0.0);
  for (int r = 0; r + 1 < nrow; r++) out[r] = (1.0 - axial_pre) * sums[nrow + r] / ncol;
}

void FixMembraneWall::ring_spacing(std::vector<double> &out)
{
  local_sums();
  out.assign(nrow, 0.0);
  for (int r = 0; r < nrow; r++) out[r] = sums[r] / ncol;
}

/* ----------------------------------------------------------------------
   per-row spacings and the geometry from the owned nodes and their ghost grid neighbours,
   one MPI_Allreduce of 2 nrow + 3 doubles:
     sums[r]          ring distances of row r (node to its right neighbour)
     sums[nrow + r]   axial distances between rows r and r + 1
     volume enclosed by the membrane centre surface (two triangles per cell, node (r,c) owns
     the cell (r,c)-(r,c+1)-(r+1,c+1)-(r+1,c)) closed by the platen discs (fans about the
     axis point in each platen plane), V_c = 1/6 sum a.(b x c); the lateral area; the top
     cross-section (signed fan area).  The specimen volume is V = V_c - r_m A_lateral.
------------------------------------------------------------------------- */

void FixMembraneWall::local_sums()
{
  if (sums_stamp == update->ntimestep) return;
  const int n = 2 * nrow + 3;
  std::vector<double> loc(n, 0.0);
  sums.assign(n, 0.0);
  double **x = atom->x;
  auto node = [&](int i, int r, int c) {
    const tagint t = first + (tagint) r * ncol + ((c % ncol + ncol) % ncol);
    int j = atom->map(t);
    if (j < 0)
      error->one(FLERR, "Fix membrane/wall: grid neighbour {} of membrane atom {} is not on this rank "
                 "or its ghosts: increase comm_modify cutoff", t, atom->tag[i]);
    return domain->closest_image(i, j);
  };
  auto tri = [](const double *a, const double *b, const double *c, double &vol, double &area) {
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double nx = u[1] * w[2] - u[2] * w[1], ny = u[2] * w[0] - u[0] * w[2], nz = u[0] * w[1] - u[1] * w[0];
    area += 0.5 * sqrt(nx * nx + ny * ny + nz * nz);
    const double bc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
    vol += (a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2]) / 6.0;
    return 0.5 * nz;    // signed area of the projection on the xy plane
  };
  double vol = 0.0, alat = 0.0, atop = 0.0, dummy = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const int k = grid_index(atom->tag[i]);
    const int r = k / ncol, c = k % ncol;
    const int jr = node(i, r, c + 1);
    loc[r] += sqrt((x[jr][0] - x[i][0]) * (x[jr][0] - x[i][0]) + (x[jr][1] - x[i][1]) * (x[jr][1] - x[i][1]) +
                   (x[jr][2] - x[i][2]) * (x[jr][2] - x[i][2]));
    if (r + 1 < nrow) {
      const int ju = node(i, r + 1, c), jd = node(i, r + 1, c + 1);
      loc[nrow + r] += sqrt((x[ju][0] - x[i][0]) * (x[ju][0] - x[i][0]) + (x[ju][1] - x[i][1]) * (x[ju][1] - x[i][1]) +
                            (x[ju][2] - x[i][2]) * (x[ju][2] - x[i][2]));
      tri(x[i], x[jr], x[jd], vol, alat);
      tri(x[i], x[jd], x[ju], vol, alat);
    }
    if (r == nrow - 1) {
      const double ref[3] = {xc, yc, ztop};
      atop += tri(ref, x[i], x[jr], vol, dummy);
    }
    if (r == 0) {
      const double ref[3] = {xc, yc, zbot};
      tri(ref, x[jr], x[i], vol, dummy);
    }
  }
  loc[2 * nrow] = vol;
  loc[2 * nrow + 1] = alat;
  loc[2 * nrow + 2] = atop;
  MPI_Allreduce(loc.data(), sums.data(), n, MPI_DOUBLE, MPI_SUM, world);
  sums_stamp = update->ntimestep;
}

void FixMembraneWall::geometry()
{
  if (geo_stamp == update->ntimestep) return;
  local_sums();
  const double alat = sums[2 * nrow + 1];
  geo[0] = sums[2 * nrow] - rm * alat;
  geo[1] = alat;
  geo[2] = sums[2 * nrow + 2];
  geo[3] = ztop - zbot;
  geo_stamp = update->ntimestep;
}

/* ----------------------------------------------------------------------
   platen motion and the end rows of the membrane (after the positions are updated)
------------------------------------------------------------------------- */

void FixMembraneWall::post_integrate()
{
  ztop += vtop * update->dt;
  pin_end_rows();
}

// the end rows of the membrane sit in the platen planes and move with them
void FixMembraneWall::pin_end_rows()
{
  double **x = atom->x;
  double **v = atom->v;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const int row = grid_index(atom->tag[i]) / ncol;
    if (row == 0 || row == nrow - 1) {
      x[i][2] = row ? ztop : zbot;
      v[i][2] = row ? vtop : 0.0;
      if (clamp_ends) v[i][0] = v[i][1] = 0.0;
    }
  }
}

void FixMembraneWall::setup(int vflag)
{
  // pin the end rows at setup too, and take the rest length of the ring springs from the
  // initial grid (kept in restart files)
  pin_end_rows();
  mx_stamp = geo_stamp = sums_stamp = -1;
  gather();
  const bool first_setup = (lt0 == 0.0);
  if (lt0 == 0.0) {
    std::vector<double> sp;
    ring_spacing(sp);
    for (double v : sp) lt0 += v / nrow;
  }
  if (rest_follow || (int) ltrow.size() != nrow) ring_spacing(ltrow);
  // the grid must turn counterclockwise about the axis (outward normals): checked on the
  // input grid (first setup), not on a deformed one
  for (int c = 0; c < ncol && first_setup; c++) {
    const double *a = &mx[3 * (size_t) c];
    const double *b = &mx[3 * (size_t) ((c + 1) % ncol)];
    const double cr = (a[0] - xc) * (b[1] - yc) - (a[1] - yc) * (b[0] - xc);
    if (cr <= 0.0)
      error->all(FLERR, "Fix membrane/wall: grid columns must run counterclockwise about the axis "
                 "({} {}); column {} of row 0 does not", xc, yc, c);
  }
  geometry();
  if (!ref_set) {
    vref = geo[0];
    href = geo[3];
    ref_set = 1;
  }
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

void FixMembraneWall::post_force(int)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **torque = atom->torque;
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  int *mask = atom->mask;
  tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const double p = current_pressure();
  // rest follow: the rows' current spacing; rest fixed: frozen at the first step after the
  // switch (also when the setup did not run, e.g. fix_modify ... rest fixed; run N pre no)
  if (rest_follow || (int) ltrow.size() != nrow) ring_spacing(ltrow);
  axial_spacing(lzrow);
  const DEMSPH::ClumpView cv = geom.view(atom);

  // membrane: contact force along the normal (before the fix adds its own), pressure, springs
  double radial = 0.0, area_in = 0.0, radial_mid = 0.0, area_mid = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const int k = grid_index(tag[i]);
    const int row = k / ncol, col = k % ncol;
    int nb[4];    // left, right, down, up (-1: none)
    const tagint base = first + (tagint) row * ncol;
    nb[0] = atom->map(base + (col + ncol - 1) % ncol);
    nb[1] = atom->map(base + (col + 1) % ncol);
    nb[2] = (row > 0) ? atom->map(base - ncol + col) : i;
    nb[3] = (row < nrow - 1) ? atom->map(base + ncol + col) : i;
    for (int q = 0; q < 4; q++) {
      if (nb[q] < 0)
        error->one(FLERR, "Fix membrane/wall: grid neighbour of membrane atom {} is not on this rank "
                   "or its ghosts: increase comm_modify cutoff", tag[i]);
      nb[q] = domain->closest_image(i, nb[q]);
    }
    double tt[3], n[3];
    const double nn = grid_normal(x[nb[0]], x[nb[1]], x[nb[2]], x[nb[3]], tt, n);
    if (nn > 0.0) {
      const double area = 0.25 * nn;
      const double e[3] = {n[0] / nn, n[1] / nn, n[2] / nn};
      // the specimen's boundary is the inner face of the membrane particles (V = V_c - r_m
      // A_lat): the pressure acts on the inner-face area A (r - r_m) / r, and the radial
      // stress the grains receive is the radial component of their contact forces over the
      // same area projected on the cylinder (the normal from the neighbours is not the
      // contact direction: along it the contact forces also pick up the ring springs)
      const double rx = x[i][0] - xc, ry = x[i][1] - yc, rn = sqrt(rx * rx + ry * ry);
      const double inner = (rn > rm) ? (rn - rm) / rn : 0.0;
      if (rn > 0.0) {
        const double fr = (f[i][0] * rx + f[i][1] * ry) / rn;
        const double ar = area * inner * (e[0] * rx + e[1] * ry) / rn;
        if (row > 0 && row < nrow - 1) {
          radial += fr;
          area_in += ar;
        }
        if (4 * row >= nrow && 4 * row < 3 * nrow) {
          radial_mid += fr;
          area_mid += ar;
        }
      }
      f[i][0] -= p * area * inner * e[0];
      f[i][1] -= p * area * inner * e[1];
      f[i][2] -= p * area * inner * e[2];
    }
    // relative damping: a dashpot on the velocity of the node relative to the mean of its
    // grid neighbours; it damps the membrane's own modes (ringing, wrinkles), not a uniform
    // expansion or bulging of the membrane
    if (cdamp > 0.0) {
      double vm[3] = {0.0, 0.0, 0.0};
      for (int q = 0; q < 4; q++)
        for (int dd = 0; dd < 3; dd++) vm[dd] += 0.25 * v[nb[q]][dd];
      for (int dd = 0; dd < 3; dd++) f[i][dd] -= cdamp * (v[i][dd] - vm[dd]);
    }
    for (int q = 0; q < 4; q++) {
      const int j = nb[q];
      if (j == i) continue;
      const double d[3] = {x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]};
      const double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (L <= 0.0) continue;
      const double l0 = (q < 2) ? ltrow[row] : ((q == 2) ? lzrow[row - 1] : lzrow[row]);
      const double s = kspring * (L - l0) / L;
      f[i][0] += s * d[0];
      f[i][1] += s * d[1];
      f[i][2] += s * d[2];
    }
    // the end rows stay at the platens' height; with ends clamped also at their radius
    if (row == 0 || row == nrow - 1) {
      f[i][2] = 0.0;
      if (clamp_ends) f[i][0] = f[i][1] = 0.0;
    }
  }

  // platens: frictionless normal contact of every grain sphere
  double fb = 0.0, ft = 0.0;
  int ntop = 0;
  double vztop = 0.0;
  const double dt = update->dt;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & grain_bit)) continue;
    const double R = cv.sphere_radius(i);
    if (x[i][2] - radius[i] > zbot && x[i][2] + radius[i] < ztop) continue;
    const int ns = cv.nspheres(i);
    for (int s = 0; s < ns; s++) {
      double r[3], vs[3];
      cv.offset(i, s, r);
      cv.point_velocity(i, r, vs);
      const double zs = x[i][2] + r[2];
      for (int w = 0; w < 2; w++) {
        const double delta = w ? R - (ztop - zs) : R - (zs - zbot);
        if (delta <= 0.0) continue;
        const double nrm[3] = {0.0, 0.0, w ? -1.0 : 1.0};    // from the platen to the grain
        const double vrel[3] = {vs[0], vs[1], vs[2] - (w ? vtop : 0.0)};
        double hist[3] = {0.0, 0.0, 0.0};
        DEMSPH::ContactResult res;
        DEMSPH::linear_contact(nrm, delta, vrel, rmass[i], dt, platen, hist, 0, 0, res);
        const double fz = MAX(res.f[2] * nrm[2], 0.0) * nrm[2];    // no tension
        f[i][2] += fz;
        // torque about the clump centre of a force along z at the sphere centre offset r
        torque[i][0] += r[1] * fz;
        torque[i][1] -= r[0] * fz;
        if (w) {
          ft -= fz;
          ntop++;
          vztop += vs[2];
        } else
          fb += fz;
      }
    }
  }
  double loc[6] = {fb, ft, radial, radial_mid, area_mid, area_in}, all[6];
  MPI_Allreduce(loc, all, 6, MPI_DOUBLE, MPI_SUM, world);
  fbot = all[0];
  ftop = all[1];
  sigma_r = (all[5] > 0.0) ? all[2] / all[5] : 0.0;
  sigma_r_mid = (all[4] > 0.0) ? all[3] / all[4] : 0.0;
  MPI_Allreduce(&ntop, &ntop_contacts, 1, MPI_INT, MPI_SUM, world);
  double vzsum = 0.0;
  MPI_Allreduce(&vztop, &vzsum, 1, MPI_DOUBLE, MPI_SUM, world);

  // servo of the top platen for the next step: v = gain (sigma_top - P), |v| <= vmax
  if (top_mode == TOP_SERVO) {
    geometry();
    const double area = (geo[3] > 0.0 && geo[0] > 0.0) ? geo[0] / geo[3] : 1.0;    // V / H
    const double vfollow = ntop_contacts ? vzsum / ntop_contacts : 0.0;
    vtop = DEMSPH::platen_servo_velocity(ftop / area, servo_p, area, platen.kn, ntop_contacts, dt,
                                         servo_gain, servo_vmax, vfollow);
  }

  if (update->ntimestep % check_every == 0) check_escapes();
}

/* ----------------------------------------------------------------------
   grains whose centre is outside the membrane centre surface or beyond a platen
------------------------------------------------------------------------- */

void FixMembraneWall::check_escapes()
{
  gather();
  const double H = ztop - zbot;
  const double dth = 2.0 * DEMSPH::PI / ncol;
  const double th0 = atan2(mx[1] - yc, mx[0] - xc);
  int n = 0;
  tagint firstbad = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & grain_bit)) continue;
    double xi[3];
    domain->unmap(atom->x[i], atom->image[i], xi);
    bool out = (xi[2] < zbot || xi[2] > ztop);
    if (!out) {
      double rf = (xi[2] - zbot) / H * (nrow - 1);
      int r0 = MIN(nrow - 2, MAX(0, (int) floor(rf)));
      double th = atan2(xi[1] - yc, xi[0] - xc) - th0;
      while (th < 0.0) th += 2.0 * DEMSPH::PI;
      int c0 = ((int) floor(th / dth)) % ncol;
      double rc = 0.0;
      for (int dr = 0; dr < 2; dr++)
        for (int dc = 0; dc < 2; dc++) {
          const double *m = &mx[3 * ((size_t) (r0 + dr) * ncol + (c0 + dc) % ncol)];
          rc += 0.25 * sqrt((m[0] - xc) * (m[0] - xc) + (m[1] - yc) * (m[1] - yc));
        }
      out = sqrt((xi[0] - xc) * (xi[0] - xc) + (xi[1] - yc) * (xi[1] - yc)) > rc;
    }
    if (out) {
      if (!n) firstbad = atom->tag[i];
      n++;
    }
  }
  int all;
  MPI_Allreduce(&n, &all, 1, MPI_INT, MPI_SUM, world);
  nescape = all;
  if (all && !warned_escape) {
    tagint bad;
    MPI_Allreduce(&firstbad, &bad, 1, MPI_LMP_TAGINT, MPI_MAX, world);
    if (comm->me == 0)
      error->warning(FLERR, "Fix membrane/wall: {} grain(s) outside the membrane or platens at step {} "
                     "(e.g. atom {})", all, update->ntimestep, bad);
    warned_escape = 1;
  }
}

/* ---------------------------------------------------------------------- */

double FixMembraneWall::compute_vector(int k)
{
  geometry();
  const double V = geo[0], H = geo[3];
  if (!ref_set) {
    vref = V;
    href = H;
    ref_set = 1;
  }
  // sigma1 as the load cell of a triaxial cell measures it: the top platen force over the
  // mean cross-section V / H (the bottom platen force differs by what the membrane carries)
  const double area = (H > 0.0) ? V / H : 0.0;
  const double s1 = (area > 0.0) ? ftop / area : 0.0;
  const double s3 = current_pressure();
  switch (k) {
    case 0: return V;
    case 1: return H;
    case 2: return 1.0 - H / href;
    case 3: return 1.0 - V / vref;
    case 4: return s1;
    case 5: return s3;
    case 6: return s1 - s3;
    case 7: return (s1 + 2.0 * s3) / 3.0;
    case 8: return ztop;
    case 9: return ftop;
    case 10: return fbot;
    case 11: return sigma_r;
    case 12: return (V > 0.0) ? 1.0 - grain_volume / V : 0.0;
    case 13: return nescape;
    case 14: return dt_limit;
    default: return sigma_r_mid;
  }
}

/* ---------------------------------------------------------------------- */

void FixMembraneWall::write_restart(FILE *fp)
{
  std::vector<double> list = {zbot, ztop, vtop, (double) top_mode, servo_p, servo_gain, servo_vmax,
                              vref, href, (double) ref_set, lt0, pressure, (double) rest_follow,
                              (double) ltrow.size()};
  for (double v : ltrow) list.push_back(v);
  int n = (int) (list.size() * sizeof(double));
  if (comm->me == 0) {
    fwrite(&n, sizeof(int), 1, fp);
    fwrite(list.data(), sizeof(double), list.size(), fp);
  }
}

void FixMembraneWall::restart(char *buf)
{
  auto *list = (double *) buf;
  zbot = list[0];
  ztop = list[1];
  vtop = list[2];
  top_mode = (int) list[3];
  servo_p = list[4];
  servo_gain = list[5];
  servo_vmax = list[6];
  vref = list[7];
  href = list[8];
  ref_set = (int) list[9];
  lt0 = list[10];
  if (!pvar) pressure = list[11];
  rest_follow = (int) list[12];
  const int nl = (int) list[13];
  ltrow.assign(list + 14, list + 14 + nl);
}

/* ======================================================================
   ghost SPH boundary particles (keyword boundary GROUP)

   Each atom of the group follows one membrane node or one platen.  At the first setup it
   is attached: below the bottom / above the top platen to that platen (offset o1 = z -
   z_platen; x, y are kept), else to the nearest membrane node k, with the offset d = x - x_k
   in the node's frame (e_n, e_t, e_b): e_n the outward normal of the grid (as in post_force),
   e_t along the ring, e_b = e_n x e_t.  Before every force computation (pre_force, after the
   positions of the step are known and communicated):
     x = x_k + o1 e_n + o2 e_t + o3 e_b,  v = v_k         (membrane)
     z = z_platen + o1,  v = (0, 0, v_platen)           (platens)
   and a forward communication sends x, v of the boundary atoms to their ghost copies.  The
   anchors migrate with the atoms and are kept in restart files.
   ====================================================================== */

// the frame of a grid node from its left, right, lower and upper neighbours
static bool node_frame(const double *xl, const double *xr, const double *xd, const double *xu, double e[3][3])
{
  double tt[3], n[3];
  const double nn = grid_normal(xl, xr, xd, xu, tt, n);
  const double lt = sqrt(tt[0] * tt[0] + tt[1] * tt[1] + tt[2] * tt[2]);
  if (nn <= 0.0 || lt <= 0.0) return false;
  for (int d = 0; d < 3; d++) {
    e[0][d] = n[d] / nn;
    e[1][d] = tt[d] / lt;    // n is normal to tt: e_t is a unit vector normal to e_n
  }
  e[2][0] = e[0][1] * e[1][2] - e[0][2] * e[1][1];
  e[2][1] = e[0][2] * e[1][0] - e[0][0] * e[1][2];
  e[2][2] = e[0][0] * e[1][1] - e[0][1] * e[1][0];
  return true;
}

void FixMembraneWall::init_boundary()
{
  // the boundary particles are SPH boundary particles of pair sph/porous
  auto *sph = dynamic_cast<PairSPHPorous *>(force->pair_match("sph/porous", 1));
  if (!sph)
    error->all(FLERR, "Fix membrane/wall boundary {} needs pair_style sph/porous (alone or in hybrid/overlay)",
               group->names[bgroup]);
  int dim;
  const int *role = (const int *) sph->extract("role", dim);
  int nb = 0, badrole = 0, overlap = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & bbit)) continue;
    nb++;
    if (role[atom->type[i]] != PairSPHPorous::BOUNDARY) badrole = MAX(badrole, atom->type[i]);
    if (atom->mask[i] & (groupbit | grain_bit)) overlap++;
  }
  int loc[3] = {nb, badrole, overlap}, all[3];
  MPI_Allreduce(loc, all, 1, MPI_INT, MPI_SUM, world);
  MPI_Allreduce(loc + 1, all + 1, 1, MPI_INT, MPI_MAX, world);
  MPI_Allreduce(loc + 2, all + 2, 1, MPI_INT, MPI_SUM, world);
  if (all[1])
    error->all(FLERR, "Fix membrane/wall boundary {}: atom type {} is not a boundary type of pair sph/porous",
               group->names[bgroup], all[1]);
  if (all[2])
    error->all(FLERR, "Fix membrane/wall boundary {}: {} atoms are also membrane or grain atoms",
               group->names[bgroup], all[2]);
  if (all[0] == 0 && comm->me == 0)
    error->warning(FLERR, "Fix membrane/wall boundary group {} is empty", group->names[bgroup]);
  // the fix moves them: no integrator may move them too
  for (auto &f : modify->get_fix_list()) {
    if (f == this || !f->time_integrate) continue;
    int n = 0, nall = 0;
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & bbit) && (atom->mask[i] & f->groupbit)) n++;
    MPI_Allreduce(&n, &nall, 1, MPI_INT, MPI_SUM, world);
    if (nall)
      error->all(FLERR, "Fix membrane/wall boundary {}: fix {} integrates {} of its atoms; fix membrane/wall "
                 "moves them (leave them out of the integrator's group)", group->names[bgroup], f->id, nall);
  }
}

void FixMembraneWall::attach_boundary()
{
  int n = 0, nall = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & bbit) && anchor[i][0] == 0.0) n++;
  MPI_Allreduce(&n, &nall, 1, MPI_INT, MPI_SUM, world);
  if (nall == 0) return;
  gather();
  std::vector<double> rz(nrow, 0.0);
  for (int r = 0; r < nrow; r++)
    for (int c = 0; c < ncol; c++) rz[r] += mx[3 * ((size_t) r * ncol + c) + 2] / ncol;
  auto node = [&](int r, int c) { return &mx[3 * ((size_t) r * ncol + ((c % ncol + ncol) % ncol))]; };
  double dmax = 0.0;
  int nfail = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & bbit) || anchor[i][0] != 0.0) continue;
    double xi[3];
    domain->unmap(atom->x[i], atom->image[i], xi);
    if (xi[2] < zbot || xi[2] > ztop) {
      const bool top = xi[2] > ztop;
      anchor[i][0] = top ? -2.0 : -1.0;
      anchor[i][1] = xi[2] - (top ? ztop : zbot);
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
    if (!node_frame(node(r, c - 1), node(r, c + 1), node(r > 0 ? r - 1 : r, c), node(r < nrow - 1 ? r + 1 : r, c), e)) {
      nfail++;
      continue;
    }
    const double *m = node(r, c);
    const double d[3] = {xi[0] - m[0], xi[1] - m[1], xi[2] - m[2]};
    anchor[i][0] = (double) (first + best);
    for (int k = 0; k < 3; k++) anchor[i][1 + k] = d[0] * e[k][0] + d[1] * e[k][1] + d[2] * e[k][2];
    dmax = MAX(dmax, sqrt(d2best));
  }
  int fall = 0;
  MPI_Allreduce(&nfail, &fall, 1, MPI_INT, MPI_SUM, world);
  if (fall) error->all(FLERR, "Fix membrane/wall boundary: {} atoms found a degenerate membrane node", fall);
  double bmax_offset = 0.0;    // largest |offset| of a membrane-anchored atom
  MPI_Allreduce(&dmax, &bmax_offset, 1, MPI_DOUBLE, MPI_MAX, world);
  // a boundary atom needs its node and the node's grid neighbours among its rank's atoms
  local_sums();
  double spacing = 0.0;
  for (int r = 0; r < nrow; r++) spacing = MAX(spacing, sums[r] / ncol);
  for (int r = 0; r + 1 < nrow; r++) spacing = MAX(spacing, sums[nrow + r] / ncol);
  const double need = bmax_offset + 1.5 * spacing;
  const double cut = MAX(comm->cutghostuser, neighbor->cutneighmax);
  if (comm->nprocs > 1 && need > cut)
    error->all(FLERR, "Fix membrane/wall boundary: atoms up to {:.6g} from their membrane node need a ghost "
               "cutoff of at least {:.6g} (now {:.6g}): use comm_modify cutoff", bmax_offset, need, cut);
}

void FixMembraneWall::place_boundary()
{
  double **x = atom->x;
  double **v = atom->v;
  int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & bbit)) continue;
    const double code = anchor[i][0];
    if (code < 0.0) {
      const bool top = code < -1.5;
      x[i][2] = (top ? ztop : zbot) + anchor[i][1];
      v[i][0] = v[i][1] = 0.0;
      v[i][2] = top ? vtop : 0.0;
      continue;
    }
    const tagint t = (tagint) code;
    const int k = grid_index(t);
    if (k < 0) error->one(FLERR, "Fix membrane/wall boundary atom {} is not attached", atom->tag[i]);
    const int row = k / ncol, col = k % ncol;
    const tagint base = first + (tagint) row * ncol;
    const tagint tn[5] = {t, base + (col + ncol - 1) % ncol, base + (col + 1) % ncol,
                          (row > 0) ? t - ncol : t, (row < nrow - 1) ? t + ncol : t};
    int j[5];
    for (int q = 0; q < 5; q++) {
      j[q] = atom->map(tn[q]);
      if (j[q] < 0)
        error->one(FLERR, "Fix membrane/wall: membrane atom {} (followed by boundary atom {}) is not on this "
                   "rank or its ghosts: increase comm_modify cutoff", tn[q], atom->tag[i]);
      j[q] = domain->closest_image(i, j[q]);
    }
    double e[3][3];
    if (!node_frame(x[j[1]], x[j[2]], x[j[3]], x[j[4]], e))
      error->one(FLERR, "Fix membrane/wall: degenerate membrane node {}", t);
    for (int d = 0; d < 3; d++) {
      x[i][d] = x[j[0]][d] + anchor[i][1] * e[0][d] + anchor[i][2] * e[1][d] + anchor[i][3] * e[2][d];
      v[i][d] = v[j[0]][d];
    }
  }
  comm->forward_comm(this);
}

void FixMembraneWall::setup_pre_force(int)
{
  attach_boundary();
  place_boundary();
}

void FixMembraneWall::pre_force(int)
{
  place_boundary();
}

/* ---------------------------------------------------------------------- */

int FixMembraneWall::pack_forward_comm(int n, int *list, double *buf, int pbc_flag, int *pbc)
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
    if (!(mask[j] & bbit)) continue;
    buf[m++] = x[j][0] + dx;
    buf[m++] = x[j][1] + dy;
    buf[m++] = x[j][2] + dz;
    buf[m++] = v[j][0];
    buf[m++] = v[j][1];
    buf[m++] = v[j][2];
  }
  return m;
}

void FixMembraneWall::unpack_forward_comm(int n, int first_atom, double *buf)
{
  double **x = atom->x;
  double **v = atom->v;
  int *mask = atom->mask;
  int m = 0;
  for (int i = first_atom; i < first_atom + n; i++) {
    if (!(mask[i] & bbit)) continue;
    x[i][0] = buf[m++];
    x[i][1] = buf[m++];
    x[i][2] = buf[m++];
    v[i][0] = buf[m++];
    v[i][1] = buf[m++];
    v[i][2] = buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

void FixMembraneWall::grow_arrays(int nmax)
{
  memory->grow(anchor, nmax, 4, "membrane/wall:anchor");
  array_atom = anchor;
}

void FixMembraneWall::copy_arrays(int i, int j, int)
{
  for (int k = 0; k < 4; k++) anchor[j][k] = anchor[i][k];
}

void FixMembraneWall::set_arrays(int i)
{
  for (int k = 0; k < 4; k++) anchor[i][k] = 0.0;
}

int FixMembraneWall::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < 4; k++) buf[k] = anchor[i][k];
  return 4;
}

int FixMembraneWall::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < 4; k++) anchor[nlocal][k] = buf[k];
  return 4;
}

int FixMembraneWall::pack_restart(int i, double *buf)
{
  // the first value is the count of values of this fix, itself included
  buf[0] = 5;
  for (int k = 0; k < 4; k++) buf[1 + k] = anchor[i][k];
  return 5;
}

void FixMembraneWall::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  for (int k = 0; k < 4; k++) anchor[nlocal][k] = extra[nlocal][m++];
}

int FixMembraneWall::size_restart(int)
{
  return 5;
}

int FixMembraneWall::maxsize_restart()
{
  return 5;
}

double FixMembraneWall::memory_usage()
{
  double bytes = (double) mx.size() * sizeof(double);
  if (anchor) bytes += (double) atom->nmax * 4 * sizeof(double);
  return bytes;
}
