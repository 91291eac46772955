/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: compute triaxial (see doc/compute_triaxial.rst)

   Reads, never writes: the membrane state of fix membrane (volume V, height H, projected
   inner areas, row radii), the walls of fix wall/clump (normal force on the top and
   bottom walls), and the coefficients of pair granular/clump.  The radial stress is the
   radial component of the grain-membrane contact forces on the nodes of rows 1 .. nrow-2,
   re-evaluated here with the contact law (demsph_contact.h: normal spring and dashpot,
   the tangential force is zero for the frictionless membrane contact), over the projected
   inner-face area of the same rows; independent of what other fixes add to f[].  Only the
   normal part of the law is evaluated (as linear_contact: kn delta - c_n v_n); the
   tangential force of a frictionless contact is zero.  The
   contacts come from a skip list of the pair's neighbour list (grain-membrane pairs only),
   one MPI_Allreduce per step it is invoked.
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
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

/* ----------------------------------------------------------------------
   compute ID grains triaxial membrane FIX_ID walls BOTTOM_ID TOP_ID [reference V0 H0]
       [property NAME|none]
------------------------------------------------------------------------- */

ComputeTriaxial::ComputeTriaxial(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), mem(nullptr), coeffs(nullptr), list(nullptr)
{
  walls[0] = walls[1] = nullptr;
  wall_index[0] = wall_index[1] = -1;
  vref = href = 0.0;
  ref_set = 0;
  grain_volume = 0.0;
  contact[0] = contact[1] = contact[2] = 0.0;
  contact_stamp = -1;
  memtype_mask_ok = 0;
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

int ComputeTriaxial::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "reference") == 0) {
    (void) narg;
    ref_set = 0;    // taken again at the next invocation
    return 1;
  }
  return 0;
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
  // the contact coefficients of pair granular/clump
  auto found = DEMSPH::extract_all(lmp, "demsph:contact_coeffs");
  if (found.empty())
    error->all(FLERR, "Compute triaxial needs pair_style granular/clump (its contact coefficients give the "
               "grain-membrane forces)");
  coeffs = (DEMSPH::ContactCoeffs **) found[0].ptr;

  geom.init(lmp, true);
  const DEMSPH::ClumpView cv = geom.view(atom);

  // types of the grains and the membrane (the skip list keeps grain-membrane pairs only)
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
  int *iskip = new int[nt + 1];
  int **ijskip;
  memory->create(ijskip, nt + 1, nt + 1, "triaxial:ijskip");
  for (int a = 1; a <= nt; a++) {
    const int ga = all[a], ma = all[nt + 1 + a];
    if (ga && ma)
      error->all(FLERR, "Compute triaxial: atom type {} is both in group {} and in the membrane of fix {}",
                 a, group->names[igroup], mem_id);
    iskip[a] = (ga || ma) ? 0 : 1;
    for (int b = 1; b <= nt; b++) {
      const int gb = all[b], mb = all[nt + 1 + b];
      ijskip[a][b] = ((ga && mb) || (ma && gb)) ? 0 : 1;
    }
  }
  for (int a = 1; a <= nt; a++) {
    if (!all[nt + 1 + a]) continue;
    for (int b = 1; b <= nt; b++)
      if (all[b] && coeffs[a][b].mu > 0.0 && coeffs[a][b].kt > 0.0)
        error->all(FLERR, "Compute triaxial: grain-membrane friction {} (types {} {}): the radial stress "
                   "is measured from the normal contact forces, exact only for a frictionless "
                   "membrane: set mu 0 (or kt 0) for these type pairs", coeffs[a][b].mu, b, a);
  }
  auto *req = neighbor->add_request(this, NeighConst::REQ_SIZE | NeighConst::REQ_HISTORY);
  req->set_skip(iskip, ijskip);
}

void ComputeTriaxial::init_list(int, NeighList *ptr)
{
  list = ptr;
}

/* ----------------------------------------------------------------------
   grain-membrane contact sums and escapes of this step (once per step)
------------------------------------------------------------------------- */

void ComputeTriaxial::contacts()
{
  if (contact_stamp == update->ntimestep) return;
  double **x = atom->x;
  double **v = atom->v;
  double **omega = atom->omega;
  const double *rmass = atom->rmass;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const int newton = force->newton_pair;
  const double dt = update->dt;
  const int nrow = mem->nrow, ncol = mem->ncol;
  const DEMSPH::ClumpView cv = geom.view(atom);
  double loc[3] = {0.0, 0.0, 0.0};

  for (int ii = 0; ii < list->inum; ii++) {
    const int i0 = list->ilist[ii];
    const int *jlist = list->firstneigh[i0];
    for (int jj = 0; jj < list->numneigh[i0]; jj++) {
      const int j0 = jlist[jj] & NEIGHMASK;
      int g = i0, m = j0;
      if (mask[i0] & mem->groupbit) {
        g = j0;
        m = i0;
      }
      if (!(mask[g] & groupbit) || !(mask[m] & mem->groupbit)) continue;
      if (!newton && m >= nlocal) continue;    // counted by the owner of the node
      const double Rg = cv.sphere_radius(g), Rm = cv.sphere_radius(m);
      const double radsum = Rg + Rm;
      double cm[3];
      cv.centre(m, 0, cm);
      // quick rejection: the grain's bounding sphere clear of the node
      {
        const double dx = x[g][0] - cm[0], dy = x[g][1] - cm[1], dz = x[g][2] - cm[2];
        const double rb = atom->radius[g] + Rm;
        if (dx * dx + dy * dy + dz * dz >= rb * rb) continue;
      }
      // the node's row (ghost nodes have no entry in the state: from the tag)
      const int row = mem->row_of(tag[m]);
      const bool rows = row > 0 && row < nrow - 1, mid = 4 * row >= nrow && 4 * row < 3 * nrow;
      if (!rows && !mid) continue;
      const double rx = x[m][0] - mem->xc, ry = x[m][1] - mem->yc, rn = sqrt(rx * rx + ry * ry);
      if (rn <= 0.0) continue;
      const double erx = rx / rn, ery = ry / rn;    // the node's radial direction
      for (int s = 0; s < cv.nspheres(g); s++) {
        double cg[3];
        cv.centre(g, s, cg);
        const double d[3] = {cg[0] - cm[0], cg[1] - cm[1], cg[2] - cm[2]};
        const double rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (rsq >= radsum * radsum || rsq == 0.0) continue;
        const DEMSPH::ContactCoeffs &c = coeffs[type[g]][type[m]];
        const double r = sqrt(rsq);
        const double rinv = 1.0 / r;
        const double n[3] = {d[0] * rinv, d[1] * rinv, d[2] * rinv};    // from the node to the grain
        const double delta = radsum - r;
        // the normal force of demsph_contact.h (linear_contact): F_n = kn delta - c_n v_n,
        // c_n = 2 zeta_n sqrt(m_eff kn); v_n of the material points at the contact point
        double fn = c.kn * delta;
        if (c.zn > 0.0) {
          const double meff = rmass[g] * rmass[m] / (rmass[g] + rmass[m]);
          const double li = Rg - 0.5 * delta;
          const double cpt[3] = {cg[0] - li * n[0], cg[1] - li * n[1], cg[2] - li * n[2]};
          const double rg[3] = {cpt[0] - x[g][0], cpt[1] - x[g][1], cpt[2] - x[g][2]};
          const double rm[3] = {cpt[0] - x[m][0], cpt[1] - x[m][1], cpt[2] - x[m][2]};
          const double *wg = omega[g], *wm = omega[m];
          const double vrel[3] = {
              v[g][0] + wg[1] * rg[2] - wg[2] * rg[1] - v[m][0] - (wm[1] * rm[2] - wm[2] * rm[1]),
              v[g][1] + wg[2] * rg[0] - wg[0] * rg[2] - v[m][1] - (wm[2] * rm[0] - wm[0] * rm[2]),
              v[g][2] + wg[0] * rg[1] - wg[1] * rg[0] - v[m][2] - (wm[0] * rm[1] - wm[1] * rm[0])};
          const double vn = vrel[0] * n[0] + vrel[1] * n[1] + vrel[2] * n[2];
          fn -= 2.0 * c.zn * sqrt(meff * c.kn) * vn;
        }
        // force on the node: -fn n; its radial component
        const double fr = -fn * (n[0] * erx + n[1] * ery);
        if (rows) loc[0] += fr;
        if (mid) loc[1] += fr;
      }
    }
  }

  // escapes: grain centres beyond an end plane or outside the row radii (interpolated in z)
  const double H = mem->height;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    bool out = (x[i][2] < mem->zbot || x[i][2] > mem->ztop);
    if (!out && H > 0.0) {
      const double rf = (x[i][2] - mem->zbot) / H * (nrow - 1);
      const int r0 = MIN(nrow - 2, MAX(0, (int) floor(rf)));
      const double w = MIN(1.0, MAX(0.0, rf - r0));
      const double rc = (1.0 - w) * mem->rrow[r0] + w * mem->rrow[r0 + 1];
      const double dx = x[i][0] - mem->xc, dy = x[i][1] - mem->yc;
      out = sqrt(dx * dx + dy * dy) > rc;
    }
    if (out) loc[2] += 1.0;
  }
  MPI_Allreduce(loc, contact, 3, MPI_DOUBLE, MPI_SUM, world);
  contact_stamp = update->ntimestep;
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
