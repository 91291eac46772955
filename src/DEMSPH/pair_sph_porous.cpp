/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: pair_style sph/porous (see doc/pair_sph_porous.rst)

   Discrete equations (i, j fluid or boundary particles, k grains; doc/pair_sph_porous.rst):
     sigma_i  = sum_j W_ij,  rhobar_i = m_i sigma_i     (number-density summation, Hu & Adams
                                                       2006: the volume V_i = m_i / rhobar_i
                                                       = 1 / sigma_i does not depend on masses)
     eps_i    = 1 - sum_k V_k W_ik / A_k,  clamped to [epsmin, 1];  A_k = sum_f W_kf / sigma_f
                                   over the fluid particles f (porosity normalized: each
                                   grain's volume is spread over the fluid in its reach,
                                   walls hold none); A_k = 1 with porosity plain (default)
     p_i      = B [ (rhobar_i / (eps_i rho0))^7 - 1 ] + pback,  B = c0^2 rho0 / 7
     G_i      = L_i^-1 sum_j V_j (p_j - p_i) grad_i W_ij  (corrected gradient, demsph_interp.h)
     F_i      = - sum_j V_i V_j (p_i + p_j) grad_i W_ij  - sum_j m_i m_j Pi_ij grad_i W_ij
                + sum_k V_k W_ik V_i G_i                   (the grains' share, below)
     F_k      = - V_k sum_j V_j W_kj G_j / A_k     (normalized: fluid j only, sum_j V_j W_kj / A_k = 1)
   -V_i grad p is the pressure force on the mixture volume V_i of particle i; the grains in its
   kernel take the share sum_k V_k W_ik = 1 - eps_i of it, each grain k its V_k W_ik, so the
   fluid keeps -eps_i V_i grad p = -(m_i / rho_f,i) grad p (eq. 12: at rest grad p = rho_f g
   whatever the grain arrangement), a grain feels -V_k grad p (Archimedes), every grain-
   particle exchange is antisymmetric (total momentum exact) and, with the corrected G, a
   uniform pressure (pback, a mean pore pressure) gives no force on a grain.

   Forces: every pair force is antisymmetric; the SPH pairs are evaluated once on a half
   list (derived from the full list the sums use), the grain-particle pairs once on the
   grains' full lists; with newton_pair the reaction on a ghost is reverse-communicated.
   Virial (ev_tally / ev_tally_xyz of each pair once): pressure, viscous and grain-particle
   pair forces, global and per atom.  Energy: the internal energy of the Tait fluid per fluid particle,
     E_i = m_i int_rho0^rho_i p / rho^2 drho,  rho_i = rhobar_i / eps_i,
         = (m_i / rho0) (r - 1) / r [ B (r - 1) (6 + 5r + 4r^2 + 3r^3 + 2r^4 + r^5) / 6 + pback ],
   r = rho_i / rho0 (closed form of the integral, written without cancellation near r = 1).
------------------------------------------------------------------------- */

#include "pair_sph_porous.h"

#include "atom.h"
#include "comm.h"
#include "demsph_clump.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "update.h"
#include "demsph_interp.h"

#include <cmath>
#include <cstring>
#include <vector>

using namespace LAMMPS_NS;

static const char *FIELDS_FIX = "DEMSPH_SPH_FIELDS";
static const char *HOLD_FIX = "DEMSPH_SPH_HOLD";
// wall image: sweeps of the boundary particles' image fixed point per evaluation
static constexpr int IMAGE_SWEEPS = 4;

/* ---------------------------------------------------------------------- */

PairSPHPorous::PairSPHPorous(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 0;
  restartinfo = 1;
  no_virial_fdotr_compute = 1;
  comm_forward = 3;
  comm_reverse = 3;    // every N: the held forces of ghosts to their owners
  nextra = 4;
  pvector = new double[nextra];
  set_defaults();
  role = nullptr;
  idx_rho = idx_eps = idx_p = -1;
  idx_bvol = -1;
  bvol_checked = 0;
  vmax_seen = 0.0;
  warned_tensile = 0;
  amax = 0.0;
  gforce = nullptr;
  sbuf = nullptr;
  imgbuf = nullptr;
  nmax_img = 0;
  fbuf = nullptr;
  nmax_fbuf = 0;
  every = 1;
  hold_ready = 0;
  neval = 0.0;
  idx_hold = -1;
  hold_eng = 0.0;
  for (double &vv : hold_virial) vv = 0.0;
  vbuf = nullptr;
  nsolid = nullptr;
  nmax_part = 0;
  part_stale = 1;
  listhalf = nullptr;
  nmax_grain = 0;
  comm_stage = COMM_FIELDS;
  DEMSPH::ensure_dtguard(lmp);

  // per-atom fields for dumps, variables, computes and the Python module
  int flag, cols;
  if (atom->find_custom("demsph_rhobar", flag, cols) < 0)
    modify->add_fix(fmt::format("{} all property/atom d_demsph_rhobar d_demsph_eps d_demsph_pf ghost yes", FIELDS_FIX));
}

PairSPHPorous::~PairSPHPorous()
{
  delete[] pvector;
  memory->destroy(gforce);
  memory->destroy(sbuf);
  memory->destroy(imgbuf);
  memory->destroy(vbuf);
  memory->destroy(fbuf);
  memory->destroy(nsolid);
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    delete[] role;
  }
}

/* ---------------------------------------------------------------------- */

void PairSPHPorous::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  role = new int[n + 1];
  for (int i = 0; i <= n; i++) {
    role[i] = NONE;
    for (int j = 0; j <= n; j++) setflag[i][j] = 0;
  }
}

// per-atom (local + ghost) pressure gradient G of the SPH particles near grains
void PairSPHPorous::grow_grain()
{
  if (atom->nmax <= nmax_grain) return;
  nmax_grain = atom->nmax;
  memory->destroy(gforce);
  memory->create(gforce, nmax_grain, 3, "pair:gradp");
  memory->destroy(sbuf);
  memory->create(sbuf, nmax_grain, "pair:sbuf");
  memory->destroy(vbuf);
  memory->create(vbuf, nmax_grain, "pair:vbuf");
}

// wall image only (a scene without it allocates nothing)
void PairSPHPorous::grow_image()
{
  if (atom->nmax <= nmax_img) return;
  nmax_img = atom->nmax;
  memory->destroy(imgbuf);
  memory->create(imgbuf, nmax_img, 4, "pair:imgbuf");
}

/* ----------------------------------------------------------------------
   wall image: boundary particles without d_demsph_bvol take v_b = m_b / rho0, their lattice
   volume only when their masses are rho0 v_b; unequal masses among them (hydrostatic ones,
   say, from a data file that lost d_demsph_bvol) make that fallback wrong: an error,
   checked at the first step of each run (two reductions)
------------------------------------------------------------------------- */

void PairSPHPorous::check_bvol_fallback(const double *bvol)
{
  const int nlocal = atom->nlocal;
  const int *type = atom->type;
  const double *rmass = atom->rmass;
  double lo[2] = {1.0e300, 1.0e300}, hi[2];    // lo: min mass, -max mass; hi: their global values
  double n = 0.0, nall;
  for (int i = 0; i < nlocal; i++) {
    if (role[type[i]] != BOUNDARY || bvol[i] > 0.0 || !(rmass[i] > 0.0)) continue;
    n += 1.0;
    lo[0] = MIN(lo[0], rmass[i]);
    lo[1] = MIN(lo[1], -rmass[i]);
  }
  MPI_Allreduce(lo, hi, 2, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&n, &nall, 1, MPI_DOUBLE, MPI_SUM, world);
  const double mmin = hi[0], mmax = -hi[1];
  if (nall > 0.0 && mmax - mmin > 1.0e-6 * mmax)
    error->all(FLERR, "Pair sph/porous wall image: {} boundary particles have no lattice volume "
               "d_demsph_bvol and masses from {:.6g} to {:.6g}: their image weights would take "
               "m_b / rho0, right only for masses rho0 x lattice volume (set_sph ... boundary "
               "VOL sets d_demsph_bvol; or set it with set ... d_demsph_bvol)", (bigint) nall,
               mmin, mmax);
}

/* ----------------------------------------------------------------------
   every setting of pair_style at its default (a re-issued pair_style starts from here)
------------------------------------------------------------------------- */

void PairSPHPorous::set_defaults()
{
  h = rho0 = c0 = mu = lambda = 0.0;
  alpha = 1.0;    // default artificial viscosity (Monaghan 1992), see demsph_interp.h
  epsmin = 0.2;
  pback = 0.0;
  pback_auto = 1;    // default: pback auto (B = rho0 c0^2 / 7); pback 0 for the bare Tait law
  wall_extrapolate = 0;
  eps_normalized = 0;
  wallsolid = 0.0;
  gvec[0] = gvec[1] = gvec[2] = 0.0;
  lambda_set = 0;
  visc_all = 1;
  dtcheck = DEMSPH::DTCHECK_ERROR;
  every = 1;
  B = 0.0;
  geom.reset();
}

/* ----------------------------------------------------------------------
   pair_style sph/porous h H rho0 R c0 C mu MU [lambda L] [alpha A] [viscosity all|approaching]
                         [wall summation|extrapolate|image] [gravity gx gy gz] [pback P]
                         [epsmin E] [porosity normalized|plain] [wallsolid PHI]
                         [property NAME|none]
                         [dtcheck error|warn|no] [every N]
------------------------------------------------------------------------- */

void PairSPHPorous::settings(int narg, char **arg)
{
  set_defaults();
  double hv = -1.0, rv = -1.0, cv = -1.0, mv = -1.0;
  int iarg = 0;
  while (iarg < narg) {
    if (iarg + 2 > narg) error->all(FLERR, "pair_style sph/porous keyword {} needs a value", arg[iarg]);
    const char *kw = arg[iarg];
    const char *val = arg[iarg + 1];
    if (strcmp(kw, "h") == 0) {
      hv = utils::numeric(FLERR, val, false, lmp);
      if (hv <= 0.0) error->all(FLERR, "Illegal pair_style sph/porous h {}: must be > 0", val);
    } else if (strcmp(kw, "rho0") == 0) {
      rv = utils::numeric(FLERR, val, false, lmp);
      if (rv <= 0.0) error->all(FLERR, "Illegal pair_style sph/porous rho0 {}: must be > 0", val);
    } else if (strcmp(kw, "c0") == 0) {
      cv = utils::numeric(FLERR, val, false, lmp);
      if (cv <= 0.0) error->all(FLERR, "Illegal pair_style sph/porous c0 {}: must be > 0", val);
    } else if (strcmp(kw, "mu") == 0) {
      mv = utils::numeric(FLERR, val, false, lmp);
      if (mv < 0.0) error->all(FLERR, "Illegal pair_style sph/porous mu {}: must be >= 0", val);
    } else if (strcmp(kw, "lambda") == 0) {
      lambda = utils::numeric(FLERR, val, false, lmp);
      if (lambda < 0.0) error->all(FLERR, "Illegal pair_style sph/porous lambda {}: must be >= 0", val);
      lambda_set = 1;
    } else if (strcmp(kw, "alpha") == 0) {
      alpha = utils::numeric(FLERR, val, false, lmp);
      if (alpha < 0.0) error->all(FLERR, "Illegal pair_style sph/porous alpha {}: must be >= 0", val);
    } else if (strcmp(kw, "viscosity") == 0) {
      if (strcmp(val, "all") == 0) visc_all = 1;
      else if (strcmp(val, "approaching") == 0) visc_all = 0;
      else error->all(FLERR, "Illegal pair_style sph/porous viscosity {}: must be all or approaching", val);
    } else if (strcmp(kw, "wall") == 0) {
      if (strcmp(val, "summation") == 0) wall_extrapolate = 0;
      else if (strcmp(val, "extrapolate") == 0) wall_extrapolate = 1;
      else if (strcmp(val, "image") == 0) wall_extrapolate = 2;
      else error->all(FLERR, "Illegal pair_style sph/porous wall {}: must be summation, extrapolate or image", val);
    } else if (strcmp(kw, "gravity") == 0) {
      if (iarg + 4 > narg) error->all(FLERR, "pair_style sph/porous gravity needs gx gy gz");
      for (int d = 0; d < 3; d++) gvec[d] = utils::numeric(FLERR, arg[iarg + 1 + d], false, lmp);
      iarg += 2;    // + 2 below
    } else if (strcmp(kw, "pback") == 0) {
      if (strcmp(val, "auto") == 0) pback_auto = 1;
      else {
        pback = utils::numeric(FLERR, val, false, lmp);
        if (pback < 0.0)
          error->all(FLERR, "Illegal pair_style sph/porous pback {}: must be >= 0 or auto", val);
        pback_auto = 0;
      }
    } else if (strcmp(kw, "epsmin") == 0) {
      epsmin = utils::numeric(FLERR, val, false, lmp);
      if (epsmin <= 0.0 || epsmin > 1.0)
        error->all(FLERR, "Illegal pair_style sph/porous epsmin {}: must be in (0,1]", val);
    } else if (strcmp(kw, "porosity") == 0) {
      if (strcmp(val, "normalized") == 0) eps_normalized = 1;
      else if (strcmp(val, "plain") == 0) eps_normalized = 0;
      else error->all(FLERR, "Illegal pair_style sph/porous porosity {}: must be normalized or plain", val);
    } else if (strcmp(kw, "wallsolid") == 0) {
      wallsolid = utils::numeric(FLERR, val, false, lmp);
      if (wallsolid < 0.0 || wallsolid >= 1.0)
        error->all(FLERR, "Illegal pair_style sph/porous wallsolid {}: must be in [0,1)", val);
    } else if (strcmp(kw, "dtcheck") == 0) {
      dtcheck = DEMSPH::parse_dtcheck(lmp, "pair_style sph/porous", val);
    } else if (strcmp(kw, "every") == 0) {
      every = utils::inumeric(FLERR, val, false, lmp);
      if (every < 1) error->all(FLERR, "Illegal pair_style sph/porous every {}: must be >= 1", val);
    } else if (strcmp(kw, "property") == 0) {
      geom.parse(val);
    } else
      error->all(FLERR, "Unknown pair_style sph/porous keyword {}", kw);
    iarg += 2;
  }
  if (hv < 0.0) error->all(FLERR, "pair_style sph/porous: missing h");
  if (rv < 0.0) error->all(FLERR, "pair_style sph/porous: missing rho0");
  if (cv < 0.0) error->all(FLERR, "pair_style sph/porous: missing c0");
  if (mv < 0.0 && !lambda_set) error->all(FLERR, "pair_style sph/porous: missing mu (or lambda)");
  if (wallsolid > 0.0 && !wall_extrapolate)
    error->all(FLERR, "pair_style sph/porous wallsolid {} requires wall extrapolate (with wall "
               "summation the boundary particles' Tait pressure would see the wall's solid)", wallsolid);
  if (wall_extrapolate == 2 && wallsolid > 0.0)
    error->all(FLERR, "pair_style sph/porous wallsolid {} cannot be combined with wall image (which "
               "gives each boundary particle the solid fraction of the fluid next to it)", wallsolid);
  if (wall_extrapolate == 2 && eps_normalized)
    error->all(FLERR, "pair_style sph/porous wall image cannot be combined with porosity normalized "
               "(which gives the walls no solid volume)");
  if (wallsolid > 0.0 && eps_normalized)
    error->all(FLERR, "pair_style sph/porous wallsolid {} cannot be combined with porosity "
               "normalized (which gives the walls no solid volume)", wallsolid);
  h = hv;
  rho0 = rv;
  c0 = cv;
  mu = (mv < 0.0) ? 0.0 : mv;
  // Monaghan viscosity applied to all pairs acts as a kinematic viscosity
  // nu = lambda h c0 / 10 in 3d (Monaghan 2005): lambda from the physical viscosity
  if (!lambda_set) lambda = 10.0 * mu / (rho0 * h * c0);
  B = c0 * c0 * rho0 / 7.0;
  // pback auto (default): B = rho0 c0^2 / 7, p >= 0 for every density
  if (pback_auto) pback = DEMSPH::tensile_safe_pback(rho0, c0);
  ensure_hold();
}

/* ----------------------------------------------------------------------
   every N > 1: per-atom arrays of the held forces (they migrate with the atoms):
   d2_demsph_fhold (this style's force on the atom), d2_demsph_dhold (fix sph/drag's force
   and torque)
------------------------------------------------------------------------- */

void PairSPHPorous::ensure_hold()
{
  hold_ready = 0;
  if (every <= 1) return;
  int flag, cols;
  if (atom->find_custom("demsph_fhold", flag, cols) < 0)
    modify->add_fix(fmt::format("{} all property/atom d2_demsph_fhold 3 d2_demsph_dhold 6", HOLD_FIX));
}

/* ----------------------------------------------------------------------
   pair_coeff * * role_1 ... role_ntypes   (fluid, boundary, solid, none)
------------------------------------------------------------------------- */

void PairSPHPorous::coeff(int narg, char **arg)
{
  if (!allocated) allocate();
  const int ntypes = atom->ntypes;
  if (narg < 2 || strcmp(arg[0], "*") != 0 || strcmp(arg[1], "*") != 0)
    error->all(FLERR, "pair_coeff sph/porous must be pair_coeff * * role_1 ... role_ntypes");
  if (narg != 2 + ntypes)
    error->all(FLERR, "pair_coeff sph/porous needs one role per atom type ({}), got {}", ntypes,
               narg - 2);
  for (int t = 1; t <= ntypes; t++) {
    const char *r = arg[1 + t];
    if (strcmp(r, "fluid") == 0) role[t] = FLUID;
    else if (strcmp(r, "boundary") == 0) role[t] = BOUNDARY;
    else if (strcmp(r, "solid") == 0) role[t] = SOLID;
    else if (strcmp(r, "none") == 0 || strcmp(r, "NULL") == 0) role[t] = NONE;
    else
      error->all(FLERR, "Illegal pair_coeff sph/porous role {} for type {}: must be fluid, boundary, "
                 "solid or none", r, t);
  }
  for (int i = 1; i <= ntypes; i++)
    for (int j = i; j <= ntypes; j++) setflag[i][j] = 1;
}

/* ---------------------------------------------------------------------- */

void PairSPHPorous::find_fields()
{
  int flag, cols;
  idx_rho = atom->find_custom("demsph_rhobar", flag, cols);
  if (idx_rho < 0 || flag != 1 || cols != 0)
    error->all(FLERR, "Pair sph/porous requires the per-atom property d_demsph_rhobar");
  idx_eps = atom->find_custom("demsph_eps", flag, cols);
  if (idx_eps < 0 || flag != 1 || cols != 0)
    error->all(FLERR, "Pair sph/porous requires the per-atom property d_demsph_eps");
  idx_p = atom->find_custom("demsph_pf", flag, cols);
  if (idx_p < 0 || flag != 1 || cols != 0)
    error->all(FLERR, "Pair sph/porous requires the per-atom property d_demsph_pf");
}

void PairSPHPorous::init_style()
{
  if (!atom->rmass_flag || !atom->radius_flag)
    error->all(FLERR, "Pair sph/porous requires atom attributes rmass and radius (atom_style sphere)");
  if (!kernel.set(h, domain->dimension))
    error->all(FLERR, "Pair sph/porous: cannot set up the kernel for h = {} in {}d", h, domain->dimension);
  find_fields();
  int nfluid = 0, nsolid = 0;
  for (int t = 1; t <= atom->ntypes; t++) {
    if (role[t] == FLUID) nfluid++;
    if (role[t] == SOLID) nsolid++;
  }
  if (!nfluid) error->all(FLERR, "Pair sph/porous: no atom type has the role fluid");
  // the viscous force reads the velocities of ghost particles
  if (!comm->ghost_velocity)
    error->all(FLERR, "Pair sph/porous requires comm_modify vel yes (the viscosity reads the "
               "velocities of ghost particles)");
  check_particle_radii();
  // full list (id 0): the density, porosity and gradient sums, the grains, fix sph/drag;
  // half list (id 1, built from the full one): the antisymmetric SPH pair forces
  neighbor->add_request(this, NeighConst::REQ_FULL)->set_id(0);
  neighbor->add_request(this)->set_id(1);

  // the grains' geometry (solid volume); needed as soon as a type is a solid
  geom.init(lmp, nsolid > 0);

  // largest clump half-length a of the grains: solid-fluid pairs get the cutoff 2h + a so
  // that fix sph/drag (apply spheres) finds every fluid particle within 2h of a sphere centre
  const auto cv = geom.view(atom);
  double amax_local = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (role[atom->type[i]] == SOLID) amax_local = MAX(amax_local, cv.half_length(i));
  MPI_Allreduce(&amax_local, &amax, 1, MPI_DOUBLE, MPI_MAX, world);

  // stable time step (checked by fix DEMSPH/DTGUARD at the setup of every run): acoustic CFL
  // 0.25 h / c0 and viscous limit 0.125 h^2 / nu with nu = lambda h c0 / 10
  dtlimits.mode = dtcheck;
  dtlimits.clear();
  // with every N the forces are held for N steps: the limits apply to N dt
  const std::string per = (every > 1) ? fmt::format(" / every {}", every) : std::string();
  dtlimits.add(0.25 * h / c0 / every, "acoustic limit 0.25 h/c0" + per);
  const double nu = (lambda + alpha) * h * c0 / 10.0;
  if (nu > 0.0)
    dtlimits.add(0.125 * h * h / nu / every,
                 fmt::format("viscous limit 0.125 h^2/nu{}, nu = (lambda + alpha) h c0/10 = {:.6g} "
                             "(lambda = 10 mu / (rho0 h c0) when mu is given)", per, nu));
  hold_ready = 0;
  idx_bvol = -1;
  bvol_checked = 0;
  int has_boundary = 0;
  for (int t = 1; t <= atom->ntypes; t++)
    if (role[t] == BOUNDARY) has_boundary = 1;
  if (wall_extrapolate == 2 || has_boundary) {
    // the boundary particles' lattice volumes d_demsph_bvol (set by set_sph ... boundary VOL;
    // 0: m_b / rho0; read by wall image only), a per-atom property that migrates with the
    // atoms and is restarted: its fix is created here, at the first init (after a
    // read_restart the stored values are then restored into it, as for the history fixes of
    // pair granular), in every wall mode of a scene with boundary particles, so that a
    // restart chain keeps it for a later wall image
    int flag, cols;
    if (atom->find_custom("demsph_bvol", flag, cols) < 0)
      modify->add_fix(fmt::format("{} all property/atom d_demsph_bvol", BVOL_FIX));
    idx_bvol = atom->find_custom("demsph_bvol", flag, cols);
    if (wall_extrapolate == 2 && (idx_bvol < 0 || flag != 1 || cols != 0))
      error->all(FLERR, "Pair sph/porous wall image requires the per-atom property d_demsph_bvol "
                 "to be a double vector (d_demsph_bvol, not i_ or d2_)");
  }
  idx_hold = -1;
  if (every > 1) {
    int flag, cols;
    idx_hold = atom->find_custom("demsph_fhold", flag, cols);
    if (idx_hold < 0 || flag != 1 || cols != 3)
      error->all(FLERR, "Pair sph/porous every {} requires the per-atom array d2_demsph_fhold", every);
  }
}

/* ----------------------------------------------------------------------
   fluid and boundary particles are points of the SPH discretisation: a radius larger than
   h (e.g. the default diameter 1 of create_atoms) would inflate every size-based neighbor
   list and the contact cutoffs of granular styles, and is always a set-up error
------------------------------------------------------------------------- */

void PairSPHPorous::check_particle_radii()
{
  const int ntypes = atom->ntypes;
  std::vector<double> rloc(ntypes + 1, 0.0), rall(ntypes + 1, 0.0);
  for (int i = 0; i < atom->nlocal; i++) {
    const int t = atom->type[i];
    if (role[t] == FLUID || role[t] == BOUNDARY) rloc[t] = MAX(rloc[t], atom->radius[i]);
  }
  MPI_Allreduce(rloc.data(), rall.data(), ntypes + 1, MPI_DOUBLE, MPI_MAX, world);
  for (int t = 1; t <= ntypes; t++)
    if (rall[t] > h)
      error->all(FLERR, "Pair sph/porous: type {} ({}) has particles of radius {} > h = {}: SPH "
                 "particles are points for the neighbor lists; give them a small diameter, e.g. "
                 "'set type {} diameter 0' (set diameter keeps the mass)",
                 t, role[t] == FLUID ? "fluid" : "boundary", rall[t], h, t);
}

void PairSPHPorous::init_list(int id, NeighList *ptr)
{
  if (id == 0)
    list = ptr;
  else if (id == 1)
    listhalf = ptr;
}

double PairSPHPorous::init_one(int i, int j)
{
  const int ri = role[i], rj = role[j];
  // grain-grain pairs never interact through this style: cutoff 0 keeps them out of the
  // neighbor list (with h = 2.6 D each grain would carry hundreds of grain neighbours)
  if (ri == NONE || rj == NONE) return 0.0;
  if (ri == SOLID && rj == SOLID) return 0.0;
  if (ri == SOLID || rj == SOLID) return kernel.cut + amax;
  return kernel.cut;
}

/* ---------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   after each neighbor list build: every row of the full list reordered so that the
   neighbours of role SOLID come first (nsolid[i] of them); the passes over SPH neighbours
   then start at nsolid[i], those over grains stop there (the order within a row is free:
   only this style and fix sph/drag read the list, and neither cares)
------------------------------------------------------------------------- */

void PairSPHPorous::partition_rows()
{
  if (atom->nmax > nmax_part) {
    nmax_part = atom->nmax;
    memory->destroy(nsolid);
    memory->create(nsolid, nmax_part, "pair:nsolid");
  }
  const int *type = atom->type;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    int a = 0;
    for (int jj = 0; jj < jnum; jj++)
      if (role[type[jlist[jj] & NEIGHMASK]] == SOLID) {
        const int t = jlist[a];
        jlist[a++] = jlist[jj];
        jlist[jj] = t;
      }
    nsolid[i] = a;
  }
  part_stale = 0;
}

/* ---------------------------------------------------------------------- */

void PairSPHPorous::compute(int eflag, int vflag)
{
  // every N > 1: between full evaluations (steps that are multiples of N, and the set-up of
  // every run) the forces of the last full evaluation are added again, and its global energy
  // and virial are reported
  // a neighbor list build on this step (or a run's set-up, which always builds them): the
  // rows are partitioned again at the next full evaluation (neighbor->ncalls is reset by
  // every run's set-up, so it cannot tell builds apart; this style runs on every step)
  if (update->setupflag || neighbor->ago == 0) part_stale = 1;
  if (every > 1 && hold_ready && !update->setupflag && update->ntimestep % every != 0) {
    ev_init(eflag, vflag);
    double **fa = atom->f;
    double **fh = atom->darray[idx_hold];
    for (int i = 0; i < atom->nlocal; i++) {
      fa[i][0] += fh[i][0];
      fa[i][1] += fh[i][1];
      fa[i][2] += fh[i][2];
    }
    if (eflag_global) eng_vdwl = hold_eng;
    if (vflag_global)
      for (int k = 0; k < 6; k++) virial[k] = hold_virial[k];
    return;
  }
  neval += 1.0;
  // a full evaluation that will be held: always with the global energy and virial
  if (every > 1)
    ev_init(eflag | ENERGY_GLOBAL, vflag | VIRIAL_PAIR);
  else
    ev_init(eflag, vflag);

  double **x = atom->x;
  double **v = atom->v;
  const int nall_f = atom->nlocal + atom->nghost;
  if (every > 1) {
    if (atom->nmax > nmax_fbuf) {
      nmax_fbuf = atom->nmax;
      memory->destroy(fbuf);
      memory->create(fbuf, nmax_fbuf, 3, "pair:fbuf");
    }
    for (int k = 0; k < nall_f; k++) fbuf[k][0] = fbuf[k][1] = fbuf[k][2] = 0.0;
  }
  double **f = (every > 1) ? fbuf : atom->f;
  double *rmass = atom->rmass;
  int *type = atom->type;
  double *rho = atom->dvector[idx_rho];
  double *eps = atom->dvector[idx_eps];
  double *pf = atom->dvector[idx_p];

  // solid volume carried by grain atom k, placed at its centre: the union volume of a
  // clump, else the sphere's (radius and the clump array are border-communicated)
  const auto cv = geom.view(atom);
  auto volume = [&](int k) { return cv.volume(k); };

  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  const double cutsq_k = kernel.cutsq;
  const double w0 = kernel.w(0.0);

  if (part_stale) partition_rows();
  grow_grain();

  // the SPH neighbours j of SPH particle i within the kernel's reach (from its first
  // non-grain neighbour on), of the roles fluid (with_fluid) and boundary (with_boundary):
  // visit(j, rj, W_ij) in neighbour-list order
  auto sph_neighbours = [&](int i, bool with_fluid, bool with_boundary, auto &&visit) {
    int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = nsolid[i]; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const int rj = role[type[j]];
      if (!((with_fluid && rj == FLUID) || (with_boundary && rj == BOUNDARY))) continue;
      const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cutsq_k) continue;
      visit(j, rj, kernel.w(sqrt(rsq)));
    }
  };
  // kernel sums of SPH particle i over its fluid and boundary neighbours: sig += sum W_ij
  // (with_fluid: fluid and boundary j; else none), msb += sum_boundary m_j W_ij (with_fluid
  // false: only the boundary neighbours are visited)
  auto sph_sums = [&](int i, bool with_fluid, double &sig, double &msb) {
    sph_neighbours(i, with_fluid, true, [&](int j, int rj, double w) {
      if (with_fluid) sig += w;
      if (rj == BOUNDARY) msb += rmass[j] * w;
    });
  };

  // pass 0 (porosity normalized): the part of each grain's kernel inside the fluid,
  //   A_k = sum_f V_f W_kf,  V_f = 1 / sigma_f (the fluid particles' volumes),
  // so that the grain's volume V_k is spread over the fluid particles in its reach with the
  // weights V_f W_kf / A_k, which sum to one: a wall holds no grain volume (a fluid particle
  // next to a wall no longer counts the kernel's reach into the wall as pore space), the
  // solid volume of the fluid's porosity field is the grains' to round-off, and a grain takes
  // all of its Archimedes force from the fluid.  sbuf holds 1 / A_k of each grain (local and
  // ghost), 1 elsewhere; A_k is kept at least ASHARE_MIN (a grain at the edge of the fluid)
  double *ainv = sbuf;
  if (eps_normalized) {
    const int nall0 = atom->nlocal + atom->nghost;
    for (int k = 0; k < nall0; k++) ainv[k] = 1.0;
    for (int ii = 0; ii < inum; ii++) {
      const int i = ilist[ii];
      if (role[type[i]] != FLUID) continue;
      double sig = w0, unused = 0.0;
      sph_sums(i, true, sig, unused);
      ainv[i] = 1.0 / sig;    // the fluid particle's volume, for the grains' A_k
      vbuf[i] = sig;          // kept for pass 1 (its number density; vbuf is reset after it)
    }
    comm_stage = COMM_SCALAR;
    comm->forward_comm(this);
    for (int ii = 0; ii < inum; ii++) {
      const int k = ilist[ii];
      if (role[type[k]] != SOLID) continue;
      double a = 0.0;
      int *jlist = firstneigh[k];
      const int jnum = numneigh[k];
      for (int jj = nsolid[k]; jj < jnum; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        if (role[type[j]] != FLUID) continue;
        const double dx = x[k][0] - x[j][0], dy = x[k][1] - x[j][1], dz = x[k][2] - x[j][2];
        const double rsq = dx * dx + dy * dy + dz * dz;
        if (rsq >= cutsq_k) continue;
        a += ainv[j] * kernel.w(sqrt(rsq));
      }
      ainv[k] = DEMSPH::grain_share(a);
    }
    // the fluid particles' volumes are no longer needed: 1 for every non-grain, then 1 / A_k
    // of the ghost grains
    for (int ii = 0; ii < inum; ii++) {
      const int i = ilist[ii];
      if (role[type[i]] != SOLID) ainv[i] = 1.0;
    }
    comm_stage = COMM_SCALAR;
    comm->forward_comm(this);
  }

  // pass 1: superficial density, porosity, pressure of fluid and boundary particles
  double nclamp = 0.0, nfluid = 0.0, nnegative = 0.0;
  // open boundaries (fix sph/open): particles it marks get its pressure instead of Tait's
  int *open = nullptr;
  double *popen = nullptr;
  {
    int flag, cols;
    const int io = atom->find_custom("demsph_open", flag, cols);
    const int ip = atom->find_custom("demsph_popen", flag, cols);
    if (io >= 0 && ip >= 0) {
      open = atom->ivector[io];
      popen = atom->dvector[ip];
    }
  }
  // the state of SPH particle i from its number density sum sigma_i and solid fraction:
  // rhobar, eps (clamped), the Tait pressure (an open boundary's instead); tally: the counters
  // and the internal energy (once per evaluation and particle)
  auto finish = [&](int i, int ri, double rsum, double solid, bool tally) {
    double e = 1.0 - solid;
    if (e < epsmin) {
      e = epsmin;
      if (tally) nclamp += 1.0;
    } else if (e > 1.0)
      e = 1.0;
    rsum *= rmass[i];    // rhobar_i = m_i sigma_i (Hu & Adams 2006)
    rho[i] = rsum;
    eps[i] = e;
    const double ratio = rsum / (e * rho0);
    const double r2 = ratio * ratio;
    pf[i] = B * (r2 * r2 * r2 * ratio - 1.0) + pback;
    if (open && open[i]) pf[i] = popen[i];
    if (ri == FLUID && tally) {
      nfluid += 1.0;
      if (pf[i] < 0.0) nnegative += 1.0;
      if (eflag_either) {
        // internal energy m int_rho0^rho p / rho^2 drho of the Tait law (header comment)
        const double r = ratio, d = ratio - 1.0;
        const double poly = 6.0 + r * (5.0 + r * (4.0 + r * (3.0 + r * (2.0 + r))));
        const double ei = rmass[i] / rho0 * d / r * (B * d * poly / 6.0 + pback);
        if (eflag_global) eng_vdwl += ei;
        if (eflag_atom) eatom[i] += ei;
      }
    }
  };
  // wall image: the kernel sums of SPH particle i split by its neighbours' roles:
  // sf += sum_fluid W_ij (with_fluid), sb += sum_boundary s_j W_ij (the image's number
  // density), ws += sum_boundary phi_j m_j W_ij (the image's solid, times rho0)
  const int image = (wall_extrapolate == 2);
  if (image) grow_image();
  double **img = imgbuf;
  const double *bvol = image ? atom->dvector[idx_bvol] : nullptr;
  // (at a run's first step: set_sph's evaluations, run 0, come before it sets the volumes)
  if (image && !bvol_checked && !update->setupflag) {
    check_bvol_fallback(bvol);
    bvol_checked = 1;
  }
  auto image_parts = [&](int i, bool with_fluid, double &sf, double &sb, double &ws) {
    int nb = 0;
    sph_neighbours(i, with_fluid, true, [&](int j, int rj, double w) {
      if (rj == FLUID) sf += w;
      else {
        sb += img[j][0] * w;
        ws += img[j][1] * rmass[j] * w;
        nb++;
      }
    });
    return nb;
  };
  // wall image, the start of the sweeps: the boundary particles count as the fluid's lattice
  // (s_b = 1) with no solid (phi_b = 0)
  if (image) {
    const int nall0 = atom->nlocal + atom->nghost;
    for (int k = 0; k < nall0; k++) img[k][0] = 1.0, img[k][1] = 0.0;
  }
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int ri = role[type[i]];
    if (ri != FLUID && ri != BOUNDARY) {
      rho[i] = eps[i] = pf[i] = 0.0;
      continue;
    }
    // number density sigma_i = sum_j W_ij (porosity normalized: summed by pass 0 already)
    const int have_sigma = eps_normalized && ri == FLUID;
    double rsum = have_sigma ? vbuf[i] : w0, solid = 0.0;
    int *jlist = firstneigh[i];
    // with wall extrapolate, pass 1b sets the density and pressure of a boundary particle:
    // only its porosity (the grains in reach) is summed here
    const int sum_sph = !(ri == BOUNDARY && wall_extrapolate) && !have_sigma;
    const int ns = nsolid[i];
    for (int jj = 0; jj < ns; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cutsq_k) continue;
      // normalized: a fluid particle takes V_k W_ik / A_k of grain k; the walls' porosity
      // (only read by fix sph/drag, and by the Tait pressure of wall summation) stays plain
      solid += volume(j) * kernel.w(sqrt(rsq)) * ((eps_normalized && ri == FLUID) ? ainv[j] : 1.0);
    }
    // wallsolid PHI: the boundary particles' volumes m_b / rho0 count as solid with the
    // fraction PHI (the packing continued into the wall), sum_b PHI (m_b / rho0) W_ib; a
    // boundary particle counts its own volume too
    // a massless boundary particle would carry no wall solid (and no volume): only set_sph's
    // evaluations (run 0, before it sets the boundary masses) may see one
    if (image) {
      if (ri == BOUNDARY && !(rmass[i] > 0.0) && !update->setupflag)
        error->one(FLERR, "Pair sph/porous wall image: boundary atom {} has mass {}: it would carry "
                   "no volume and no wall solid (give the boundary particles their lattice mass, "
                   "e.g. set_sph ... boundary VOL)", atom->tag[i], rmass[i]);
      // the grains' solid and the fluid's number density are kept for the sweeps below
      img[i][3] = solid;
      double sf = w0, sb = 0.0, ws = (ri == BOUNDARY) ? img[i][1] * rmass[i] * w0 : 0.0;
      const int nb = image_parts(i, ri == FLUID, sf, sb, ws);
      img[i][2] = sf;
      // a fluid particle without boundary neighbours is final already: the sweeps skip it
      if (ri == FLUID) img[i][0] = (nb > 0) ? 1.0 : 0.0;
      finish(i, ri, (ri == FLUID) ? sf + sb : w0, solid + ws / rho0, false);
      continue;
    }
    if (wallsolid > 0.0 && ri == BOUNDARY && !(rmass[i] > 0.0) && !update->setupflag)
      error->one(FLERR, "Pair sph/porous wallsolid {}: boundary atom {} has mass {}: the wall's "
                 "solid is wallsolid x mass / rho0 (give the boundary particles their lattice mass, "
                 "e.g. set_sph ... boundary VOL)", wallsolid, atom->tag[i], rmass[i]);
    double wsol = (wallsolid > 0.0 && ri == BOUNDARY) ? rmass[i] * w0 : 0.0;
    if (sum_sph)
      sph_sums(i, true, rsum, wsol);
    else if (wallsolid > 0.0)
      sph_sums(i, false, rsum, wsol);    // rsum untouched: only the boundary neighbours
    if (wallsolid > 0.0) solid += wallsolid * wsol / rho0;
    finish(i, ri, rsum, solid, true);
  }
  comm_stage = COMM_FIELDS;
  comm->forward_comm(this);

  // wall image: sweeps of the fixed point s_b = v_b <sigma>_b, phi_b = 1 - <eps>_b
  // (Shepard averages over the fluid in reach of b), the fluid's number density and porosity
  // again with them; the last sweep sets the boundary particles' porosity and tallies
  if (image) {
    for (int sweep = 0; sweep < IMAGE_SWEEPS; sweep++) {
      const bool last = (sweep == IMAGE_SWEEPS - 1);
      for (int ii = 0; ii < inum; ii++) {
        const int i = ilist[ii];
        if (role[type[i]] != BOUNDARY) continue;
        double ns = 0.0, ne = 0.0, den = 0.0;
        sph_neighbours(i, true, false, [&](int j, int, double w) {
          if (!(rmass[j] > 0.0)) return;
          ns += rho[j] / rmass[j] * w;    // sigma_j = rhobar_j / m_j
          ne += eps[j] * w;
          den += w;
        });
        if (den > 0.0) {
          // the boundary particle's lattice volume: set_sph's VOL, else m_b / rho0
          const double vref = (bvol[i] > 0.0) ? bvol[i] : rmass[i] / rho0;
          img[i][0] = DEMSPH::wall_image_weight(vref, ns / den);
          img[i][1] = DEMSPH::wall_image_solid(ne / den);
        } else
          img[i][0] = img[i][1] = 0.0;    // no fluid in reach: in no fluid particle's sums
      }
      comm_stage = COMM_IMAGE;
      comm->forward_comm(this);
      for (int ii = 0; ii < inum; ii++) {
        const int i = ilist[ii];
        const int ri = role[type[i]];
        if (ri == FLUID) {
          double sf = 0.0, sb = 0.0, ws = 0.0;
          if (img[i][0] > 0.0)
            image_parts(i, false, sf, sb, ws);
          else if (!last)
            continue;
          finish(i, ri, img[i][2] + sb, img[i][3] + ws / rho0, last);
        } else if (ri == BOUNDARY && last) {
          double sf = 0.0, sb = 0.0, ws = img[i][1] * rmass[i] * w0;
          image_parts(i, false, sf, sb, ws);
          finish(i, ri, w0, img[i][3] + ws / rho0, true);
        }
      }
      comm_stage = COMM_FIELDS;
      comm->forward_comm(this);
    }
  }

  // pass 1b (wall extrapolate): pressure of the boundary particles (Adami, Hu & Adams 2012):
  //   p_w = [sum_f p_f W_wf + g . sum_f rho_f (x_w - x_f) W_wf] / sum_f W_wf,
  //   rho_w from the inverse Tait equation; the wall is not porous (eps_w < 1 there is only
  //   the kernel's reach into it), so its volume is m_w / rho_w (Adami et al.): rhobar_w = rho_w
  if (wall_extrapolate) {
    for (int ii = 0; ii < inum; ii++) {
      const int i = ilist[ii];
      if (role[type[i]] != BOUNDARY) continue;
      double num = 0.0, den = 0.0, enum_ = 0.0;
      int *jlist = firstneigh[i];
      const int jnum = numneigh[i];
      for (int jj = nsolid[i]; jj < jnum; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        if (role[type[j]] != FLUID) continue;
        const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
        const double rsq = dx * dx + dy * dy + dz * dz;
        if (rsq >= cutsq_k) continue;
        const double w = kernel.w(sqrt(rsq));
        const double rhof = rho[j] / eps[j];
        num += (pf[j] + rhof * (gvec[0] * dx + gvec[1] * dy + gvec[2] * dz)) * w;
        den += w;
        enum_ += eps[j] * w;
      }
      if (!(den > 0.0)) {
        // no fluid within 2h: no pressure to extrapolate; volume 0 keeps it out of every sum
        // (a grain closer to the wall than the first fluid layer reaches it)
        pf[i] = pback;
        rho[i] = 0.0;
        continue;
      }
      const double p = num / den;
      const double arg = MAX((p - pback) / B + 1.0, 1.0e-3);
      pf[i] = p;
      rho[i] = rho0 * pow(arg, 1.0 / 7.0);
      // porosity normalized: a wall particle reports the porosity of the fluid next to it
      // (the same weights) instead of the kernel's reach into the wall, for fix sph/drag,
      // which interpolates it at the grains
      if (eps_normalized && eps[i] < 1.0) eps[i] = MIN(enum_ / den, 1.0 - 1.0e-12);
    }
    comm_stage = COMM_FIELDS;
    comm->forward_comm(this);
  }

  // pass 1c: pressure gradient G_j (corrected difference form, demsph_interp.h) of the
  // fluid and boundary particles that have a grain within 2h (eps < 1); zero elsewhere,
  // where no grain reads it
  double **gf = gforce;

  // volume of an SPH particle in its pair sums and in every grain interpolation
  // (demsph_interp.h): V = m / rhobar, so that sum_j V_j W ~ 1 over the fluid and boundary
  // particles alone (the grains are not part of the fluid's partition of unity); once per
  // atom, owned and ghost (rho is forward-communicated)
  double *vb = vbuf;
  const int nall = atom->nlocal + atom->nghost;
  for (int k = 0; k < nall; k++) vb[k] = DEMSPH::interp_volume(rmass[k], rho[k]);
  auto vol = [vb](int k) { return vb[k]; };
  double nsingular = 0.0;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int ri = role[type[i]];
    gf[i][0] = gf[i][1] = gf[i][2] = 0.0;
    if ((ri != FLUID && ri != BOUNDARY) || !(eps[i] < 1.0)) continue;
    if (eps_normalized && ri == BOUNDARY) continue;    // normalized: walls take no grain share
    // wallsolid: a boundary particle's porosity is below 1 from its own wall solid; its
    // gradient is read only by the grains in its list
    if (ri == BOUNDARY && nsolid[i] == 0) continue;
    DEMSPH::CorrectedGradient cg;
    int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = nsolid[i]; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const int rj = role[type[j]];
      if (rj != FLUID && rj != BOUNDARY) continue;
      const double r[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
      const double rsq = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
      if (rsq >= cutsq_k) continue;
      double w, fdw;
      kernel.w_and_grad(sqrt(rsq), w, fdw);
      cg.add(vol(j), r, fdw, pf[j] - pf[i]);
    }
    if (!cg.solve(gf[i])) nsingular += 1.0;
  }
  comm_stage = COMM_GRAIN;
  comm->forward_comm(this);

  // pass 2: forces
  //   pressure, fluid/boundary pairs:  F_i = - sum_j V_i V_j (p_i + p_j) grad_i W_ij
  //   viscosity, fluid/boundary pairs:  F_i = - sum_j m_i m_j Pi_ij grad_i W_ij
  //   grain k - SPH particle j: the grains' share (1 - eps_j) of the mixture pressure force
  //   -V_j G_j of particle j, split by the grain volumes in its kernel:
  //     f_kj = - V_k W_jk V_j G_j on grain k,  + V_k W_jk V_j G_j on particle j
  // Every pair force is antisymmetric, so each pair is evaluated once and applied to both
  // atoms (to a ghost atom only with newton_pair: the reverse communication of the forces
  // brings it to its owner).  Boundary-boundary pairs are skipped: walls are moved by fixes,
  // and their mutual pressure forces would only be internal forces of the wall.
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;

  // pass 2a (full list, grains): force on grain k, the reaction on its SPH neighbours, and
  // the pore pressure at the grain (Shepard)
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    if (role[type[i]] != SOLID) continue;
    int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double fx = 0.0, fy = 0.0, fz = 0.0;
    const double vk = eps_normalized ? volume(i) * ainv[i] : volume(i);    // normalized: V_k / A_k
    double num = 0.0, den = 0.0;
    for (int jj = nsolid[i]; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const int rj = role[type[j]];
      if (rj != FLUID && rj != BOUNDARY) continue;
      const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cutsq_k) continue;
      const double vw = vol(j) * kernel.w(sqrt(rsq));
      num += vw * pf[j];
      den += vw;
      if (eps_normalized && rj == BOUNDARY) continue;    // the fluid carries the whole share
      const double c = -vk * vw;
      const double ex = c * gf[j][0], ey = c * gf[j][1], ez = c * gf[j][2];
      fx += ex;
      fy += ey;
      fz += ez;
      if (newton_pair || j < nlocal) {
        f[j][0] -= ex;
        f[j][1] -= ey;
        f[j][2] -= ez;
      }
      if (vflag_either) ev_tally_xyz(i, j, nlocal, newton_pair, 0.0, 0.0, ex, ey, ez, dx, dy, dz);
    }
    pf[i] = (den > 0.0) ? num / den : 0.0;
    f[i][0] += fx;
    f[i][1] += fy;
    f[i][2] += fz;
  }

  // pass 2b (newton off only): the reaction of ghost grains on local SPH particles, which
  // no local grain list holds (only particles with a grain in reach, eps < 1)
  if (!newton_pair) {
    for (int ii = 0; ii < inum; ii++) {
      const int i = ilist[ii];
      const int ri = role[type[i]];
      if ((ri != FLUID && ri != BOUNDARY) || !(eps[i] < 1.0)) continue;
      const double vi = vol(i);
      int *jlist = firstneigh[i];
      const int jnum = numneigh[i];
      double fx = 0.0, fy = 0.0, fz = 0.0;
      for (int jj = 0; jj < nsolid[i]; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        if (j < nlocal) continue;
        const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
        const double rsq = dx * dx + dy * dy + dz * dz;
        if (rsq >= cutsq_k) continue;
        const double c = (eps_normalized ? volume(j) * ainv[j] : volume(j)) * kernel.w(sqrt(rsq)) * vi;
        const double ex = c * gf[i][0], ey = c * gf[i][1], ez = c * gf[i][2];
        fx += ex;
        fy += ey;
        fz += ez;
        if (vflag_either) ev_tally_xyz(i, j, nlocal, 0, 0.0, 0.0, ex, ey, ez, dx, dy, dz);
      }
      f[i][0] += fx;
      f[i][1] += fy;
      f[i][2] += fz;
    }
  }

  // pass 2c (half list): fluid-fluid and fluid-boundary pairs
  const double eta2 = 0.01 * h * h;
  const int viscous = (lambda > 0.0 || alpha > 0.0);
  const int hinum = listhalf->inum;
  int *hilist = listhalf->ilist;
  int *hnumneigh = listhalf->numneigh;
  int **hfirstneigh = listhalf->firstneigh;
  for (int ii = 0; ii < hinum; ii++) {
    const int i = hilist[ii];
    const int ri = role[type[i]];
    if (ri != FLUID && ri != BOUNDARY) continue;
    int *jlist = hfirstneigh[i];
    const int jnum = hnumneigh[i];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
    const double vi = vol(i), pi = pf[i], mi = rmass[i], rhoi = rho[i];
    double fx = 0.0, fy = 0.0, fz = 0.0;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const int rj = role[type[j]];
      if (rj == FLUID) {
      } else if (rj != BOUNDARY || ri == BOUNDARY)
        continue;
      const double dx = xi - x[j][0], dy = yi - x[j][1], dz = zi - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cutsq_k || rsq == 0.0) continue;
      double w, fdw;
      kernel.w_and_grad(sqrt(rsq), w, fdw);    // grad_i W_ij = (dx, dy, dz) fdw
      // wallsolid PHI: the wall's solid in the kernel of fluid particle a takes its share
      // PHI (m_b / rho0) W_ab of the mixture pressure force -V_a G_a, as a grain does
      if ((wallsolid > 0.0 || image) && ri != rj) {
        const int a = (ri == FLUID) ? i : j, b = (ri == FLUID) ? j : i;
        const double c = -(image ? img[b][1] : wallsolid) * rmass[b] / rho0 * w * vol(a);
        const double ex = c * gf[a][0], ey = c * gf[a][1], ez = c * gf[a][2];
        if (newton_pair || b < nlocal) {
          f[b][0] += ex;
          f[b][1] += ey;
          f[b][2] += ez;
        }
        if (newton_pair || a < nlocal) {
          f[a][0] -= ex;
          f[a][1] -= ey;
          f[a][2] -= ez;
        }
        if (vflag_either) {
          const double sg = (b == i) ? 1.0 : -1.0;    // x_b - x_a
          ev_tally_xyz(b, a, nlocal, newton_pair, 0.0, 0.0, ex, ey, ez, sg * dx, sg * dy, sg * dz);
        }
      }
      double s = -vi * vol(j) * (pi + pf[j]) * fdw;
      if (viscous) {
        const double vdx = (v[i][0] - v[j][0]) * dx + (v[i][1] - v[j][1]) * dy +
            (v[i][2] - v[j][2]) * dz;
        // physical (lambda: all pairs, or approaching ones) + artificial (alpha: approaching)
        const double coef = ((visc_all || vdx < 0.0) ? lambda : 0.0) + (vdx < 0.0 ? alpha : 0.0);
        if (coef > 0.0) {
          const double phi = h * vdx / (rsq + eta2);
          const double visc = -coef * c0 * phi / (0.5 * (rhoi + rho[j]));
          s -= mi * rmass[j] * visc * fdw;
        }
      }
      // force on i is s (dx, dy, dz), on j the opposite
      fx += s * dx;
      fy += s * dy;
      fz += s * dz;
      if (newton_pair || j < nlocal) {
        f[j][0] -= s * dx;
        f[j][1] -= s * dy;
        f[j][2] -= s * dz;
      }
      if (vflag_either) ev_tally(i, j, nlocal, newton_pair, 0.0, 0.0, s, dx, dy, dz);
    }
    f[i][0] += fx;
    f[i][1] += fy;
    f[i][2] += fz;
  }

  double vmax2 = 0.0;
  for (int i = 0; i < nlocal; i++)
    if (role[type[i]] == FLUID)
      vmax2 = MAX(vmax2, v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
  // every N > 1: add this evaluation to the atoms' forces and keep each owned atom's total
  // (the ghosts' shares summed on their owners) for the steps until the next one
  if (every > 1) {
    double **fa = atom->f;
    for (int k = 0; k < nall_f; k++) {
      fa[k][0] += fbuf[k][0];
      fa[k][1] += fbuf[k][1];
      fa[k][2] += fbuf[k][2];
    }
    if (newton_pair) comm->reverse_comm(this);
    double **fh = atom->darray[idx_hold];
    for (int i = 0; i < nlocal; i++) {
      fh[i][0] = fbuf[i][0];
      fh[i][1] = fbuf[i][1];
      fh[i][2] = fbuf[i][2];
    }
    hold_eng = eng_vdwl;
    for (int k = 0; k < 6; k++) hold_virial[k] = virial[k];
    hold_ready = 1;
  }

  pvector[0] = nclamp;
  pvector[1] = nfluid;
  pvector[2] = nsingular;
  pvector[3] = nnegative;

  // velocity guard: c0 >= 10 |u|max keeps density variations below 1 %
  if (dtcheck != DEMSPH::DTCHECK_NO && update->ntimestep % 100 == 0) {
    double vmax = sqrt(vmax2), all;
    MPI_Allreduce(&vmax, &all, 1, MPI_DOUBLE, MPI_MAX, world);
    if (all > 0.1 * c0 && all > 1.01 * vmax_seen && comm->me == 0)
      error->warning(FLERR, "Pair sph/porous: max fluid speed {:.4g} exceeds c0/10 = {:.4g} "
                     "(density variations above 1 %)", all, 0.1 * c0);
    vmax_seen = MAX(vmax_seen, all);
    double nneg = nnegative, nall;
    MPI_Allreduce(&nneg, &nall, 1, MPI_DOUBLE, MPI_SUM, world);
    if (nall > 0.0 && !warned_tensile && comm->me == 0) {
      error->warning(FLERR, "Pair sph/porous: {:.0f} fluid particles have a negative pressure: SPH "
                     "is tensile-unstable there (the default pback auto = B = rho0 c0^2/7 keeps p >= 0 "
                     "for every density)", nall);
    }
    if (nall > 0.0) warned_tensile = 1;
  }
}

/* ---------------------------------------------------------------------- */

int PairSPHPorous::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    buf[m++] = fbuf[i][0];
    buf[m++] = fbuf[i][1];
    buf[m++] = fbuf[i][2];
  }
  return m;
}

void PairSPHPorous::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    fbuf[j][0] += buf[m++];
    fbuf[j][1] += buf[m++];
    fbuf[j][2] += buf[m++];
  }
}

int PairSPHPorous::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  double *rho = atom->dvector[idx_rho];
  double *eps = atom->dvector[idx_eps];
  double *pf = atom->dvector[idx_p];
  int m = 0;
  if (comm_stage == COMM_GRAIN) {
    for (int k = 0; k < n; k++) {
      const int j = list[k];
      for (int c = 0; c < 3; c++) buf[m++] = gforce[j][c];
    }
    return m;
  }
  if (comm_stage == COMM_SCALAR) {
    for (int k = 0; k < n; k++) buf[m++] = sbuf[list[k]];
    return m;
  }
  if (comm_stage == COMM_IMAGE) {
    for (int k = 0; k < n; k++) {
      buf[m++] = imgbuf[list[k]][0];
      buf[m++] = imgbuf[list[k]][1];
    }
    return m;
  }
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    buf[m++] = rho[j];
    buf[m++] = eps[j];
    buf[m++] = pf[j];
  }
  return m;
}

void PairSPHPorous::unpack_forward_comm(int n, int first, double *buf)
{
  double *rho = atom->dvector[idx_rho];
  double *eps = atom->dvector[idx_eps];
  double *pf = atom->dvector[idx_p];
  int m = 0;
  if (comm_stage == COMM_GRAIN) {
    for (int i = first; i < first + n; i++)
      for (int c = 0; c < 3; c++) gforce[i][c] = buf[m++];
    return;
  }
  if (comm_stage == COMM_SCALAR) {
    for (int i = first; i < first + n; i++) sbuf[i] = buf[m++];
    return;
  }
  if (comm_stage == COMM_IMAGE) {
    for (int i = first; i < first + n; i++) {
      imgbuf[i][0] = buf[m++];
      imgbuf[i][1] = buf[m++];
    }
    return;
  }
  for (int i = first; i < first + n; i++) {
    rho[i] = buf[m++];
    eps[i] = buf[m++];
    pf[i] = buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

void PairSPHPorous::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  fwrite(&role[1], sizeof(int), atom->ntypes, fp);
}

void PairSPHPorous::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  if (comm->me == 0) utils::sfread(FLERR, &role[1], sizeof(int), atom->ntypes, fp, nullptr, error);
  MPI_Bcast(&role[1], atom->ntypes, MPI_INT, 0, world);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) setflag[i][j] = 1;
}

// format of the restart settings, written as -RESTART_FORMAT first (2: with wallsolid)
static constexpr double RESTART_FORMAT = 2.0;

void PairSPHPorous::write_restart_settings(FILE *fp)
{
  double d[13] = {h, rho0, c0, mu, lambda, epsmin, B, pback, gvec[0], gvec[1], gvec[2], alpha,
                  wallsolid};
  // the clump property: kept only if it was given explicitly (length 0 otherwise)
  const std::string prop = geom.is_explicit() ? geom.property() : std::string();
  int n[7] = {lambda_set, visc_all, dtcheck, wall_extrapolate, (int) prop.size(), every, eps_normalized};
  // format marker: a negative first value (h > 0 opened the 12-value format of restart files
  // written before wallsolid, which read_restart_settings still reads)
  const double marker = -RESTART_FORMAT;
  fwrite(&marker, sizeof(double), 1, fp);
  fwrite(d, sizeof(double), 13, fp);
  fwrite(n, sizeof(int), 7, fp);
  if (n[4]) fwrite(prop.c_str(), sizeof(char), n[4], fp);
}

void PairSPHPorous::read_restart_settings(FILE *fp)
{
  double d[13];
  int n[7];
  if (comm->me == 0) {
    double first;
    utils::sfread(FLERR, &first, sizeof(double), 1, fp, nullptr, error);
    if (first < 0.0) {
      if (first != -RESTART_FORMAT)
        error->one(FLERR, "Pair sph/porous: restart settings of an unknown format {} (this "
                   "build reads {} and the format before it)", -first, RESTART_FORMAT);
      utils::sfread(FLERR, d, sizeof(double), 13, fp, nullptr, error);
    } else {
      // written before wallsolid: h first, 12 values, no wallsolid (0)
      d[0] = first;
      utils::sfread(FLERR, d + 1, sizeof(double), 11, fp, nullptr, error);
      d[12] = 0.0;
    }
    utils::sfread(FLERR, n, sizeof(int), 7, fp, nullptr, error);
  }
  MPI_Bcast(d, 13, MPI_DOUBLE, 0, world);
  MPI_Bcast(n, 7, MPI_INT, 0, world);
  std::vector<char> prop(n[4] + 1, '\0');
  if (n[4] > 0) {
    if (comm->me == 0) utils::sfread(FLERR, prop.data(), sizeof(char), n[4], fp, nullptr, error);
    MPI_Bcast(prop.data(), n[4], MPI_CHAR, 0, world);
  }
  set_defaults();
  h = d[0], rho0 = d[1], c0 = d[2], mu = d[3], lambda = d[4], epsmin = d[5], B = d[6], pback = d[7];
  gvec[0] = d[8], gvec[1] = d[9], gvec[2] = d[10], alpha = d[11], wallsolid = d[12];
  lambda_set = n[0], visc_all = n[1], dtcheck = n[2], wall_extrapolate = n[3], every = n[5];
  eps_normalized = n[6];
  if (n[4] > 0) geom.parse(prop.data());
  ensure_hold();
}

/* ---------------------------------------------------------------------- */

void *PairSPHPorous::extract(const char *str, int &dim)
{
  dim = 0;
  if (strcmp(str, "kernel") == 0) return (void *) &kernel;
  if (strcmp(str, "h") == 0) return (void *) &h;
  if (strcmp(str, "rho0") == 0) return (void *) &rho0;
  if (strcmp(str, "c0") == 0) return (void *) &c0;
  if (strcmp(str, "mu") == 0) return (void *) &mu;
  if (strcmp(str, "amax") == 0) return (void *) &amax;
  if (strcmp(str, "lambda") == 0) return (void *) &lambda;
  if (strcmp(str, "alpha") == 0) return (void *) &alpha;
  if (strcmp(str, "pback") == 0) return (void *) &pback;
  if (strcmp(str, "epsmin") == 0) return (void *) &epsmin;
  if (strcmp(str, "every") == 0) return (void *) &every;
  if (strcmp(str, "neval") == 0) return (void *) &neval;
  if (strcmp(str, DEMSPH::ClumpGeometry::EXTRACT_KEY) == 0) return (void *) &geom;
  if (strcmp(str, DEMSPH::DtLimits::EXTRACT_KEY) == 0) return (void *) &dtlimits;
  if (strcmp(str, "gravity") == 0) {
    dim = 1;
    return (void *) gvec;
  }
  if (strcmp(str, "role") == 0) {
    dim = 1;
    return (void *) role;
  }
  return nullptr;
}
