/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: fix servo/undrained (see doc/fix_servo_undrained.rst)

   end_of_step: the specimen volume V of the step (fix membrane's state, through compute
   triaxial, after its pre_force of this step), the volume error against the target of the
   constant-mass condition, the increment of u (demsph_undrained.h), and with a pore fluid
   the per-atom total pore pressure u + (p_i - <p>) of the fluid particles (one
   MPI_Allreduce of 2 doubles).  The fix applies no force: the membrane reads sigma3 - u
   through an equal-style variable in its pre_force of the next step; nobody calls this fix.
------------------------------------------------------------------------- */

#include "fix_servo_undrained.h"

#include "atom.h"
#include "citeme.h"
#include "comm.h"
#include "compute_triaxial.h"
#include "demsph_undrained.h"
#include "error.h"
#include "force.h"
#include "input.h"
#include "memory.h"
#include "modify.h"
#include "pair.h"
#include "pair_sph_porous.h"
#include "update.h"
#include "variable.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static const char cite_undrained[] =
    "DEMSPH package, fix servo/undrained (the undrained pore-pressure procedure): "
    "doi:10.22060/ceej.2023.21590.7772\n\n"
    "@Article{Khalili2024,\n"
    " author = {Khalili, A. and Mahboubi, A. and Haji-Sotoudeh, M.},\n"
    " title = {Coupled {DEM-SPH} Modeling of Saturated Sand},\n"
    " journal = {Amirkabir Journal of Civil Engineering},\n"
    " year = 2024, volume = 55, number = 11,\n"
    " doi = {10.22060/ceej.2023.21590.7772}\n"
    "}\n\n";

/* ----------------------------------------------------------------------
   fix ID group servo/undrained triaxial CID sigma3 S|v_name kskel K
       [alpha A] [beta B] [kf KF] [umax DU] [field yes|no]
------------------------------------------------------------------------- */

FixServoUndrained::FixServoUndrained(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), tx(nullptr), s3var(nullptr), role(nullptr), pfield(nullptr)
{
  if (lmp->citeme) lmp->citeme->add(cite_undrained);
  sigma3 = 0.0;
  s3ivar = -1;
  kskel = 0.0;
  alpha = 0.3;
  beta = 100.0;
  kf = 0.0;
  dumax = 0.0;
  field = 0;
  have_fluid = 0;
  u = eprev = v0 = h0 = u0 = 0.0;
  ref_set = 0;
  volume = height = porosity = verr = pmean = 0.0;
  evmax = 0.0;
  idx_rho = idx_p = -1;
  nmax = 0;
  int have_s3 = 0;

  int iarg = 3;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (iarg + 1 >= narg) utils::missing_cmd_args(FLERR, fmt::format("fix servo/undrained {}", kw), error);
    const char *val = arg[iarg + 1];
    if (strcmp(kw, "triaxial") == 0) {
      tx_id = val;
    } else if (strcmp(kw, "sigma3") == 0) {
      delete[] s3var;
      s3var = nullptr;
      if (utils::strmatch(val, "^v_")) s3var = utils::strdup(val + 2);
      else sigma3 = utils::numeric(FLERR, val, false, lmp);
      have_s3 = 1;
    } else if (strcmp(kw, "kskel") == 0) {
      kskel = utils::numeric(FLERR, val, false, lmp);
      if (kskel <= 0.0) error->all(FLERR, "Illegal fix servo/undrained kskel {}: must be > 0 (Pa)", val);
    } else if (strcmp(kw, "alpha") == 0) {
      alpha = utils::numeric(FLERR, val, false, lmp);
      if (alpha <= 0.0) error->all(FLERR, "Illegal fix servo/undrained alpha {}: must be > 0", val);
    } else if (strcmp(kw, "beta") == 0) {
      beta = utils::numeric(FLERR, val, false, lmp);
      if (beta < 0.0) error->all(FLERR, "Illegal fix servo/undrained beta {}: must be >= 0", val);
    } else if (strcmp(kw, "kf") == 0) {
      kf = utils::numeric(FLERR, val, false, lmp);
      if (kf <= 0.0) error->all(FLERR, "Illegal fix servo/undrained kf {}: must be > 0 (Pa; omit it for an incompressible fluid)", val);
    } else if (strcmp(kw, "umax") == 0) {
      dumax = utils::numeric(FLERR, val, false, lmp);
      if (dumax <= 0.0) error->all(FLERR, "Illegal fix servo/undrained umax {}: must be > 0 (Pa per step)", val);
    } else if (strcmp(kw, "field") == 0) {
      field = utils::logical(FLERR, val, false, lmp);
    } else
      error->all(FLERR, "Unknown fix servo/undrained keyword {}", kw);
    iarg += 2;
  }
  if (tx_id.empty()) error->all(FLERR, "Fix servo/undrained: missing keyword triaxial COMPUTE_ID");
  if (!have_s3) error->all(FLERR, "Fix servo/undrained: missing keyword sigma3 S|v_name (the cell pressure)");
  if (kskel <= 0.0) error->all(FLERR, "Fix servo/undrained: missing keyword kskel K (the skeleton's bulk modulus, Pa)");

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = NOUT;
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
  restart_global = 1;
  if (field) {
    peratom_flag = 1;
    size_peratom_cols = 0;
    peratom_freq = 1;
  }
}

FixServoUndrained::~FixServoUndrained()
{
  delete[] s3var;
  memory->destroy(pfield);
}

int FixServoUndrained::setmask()
{
  return END_OF_STEP;
}

/* ---------------------------------------------------------------------- */

void FixServoUndrained::init()
{
  Compute *c = modify->get_compute_by_id(tx_id);
  if (!c) error->all(FLERR, "Fix servo/undrained triaxial: compute {} does not exist", tx_id);
  tx = dynamic_cast<ComputeTriaxial *>(c);
  if (!tx) error->all(FLERR, "Fix servo/undrained triaxial: compute {} is not a compute triaxial (it is {})", tx_id, c->style);
  if (s3var) {
    s3ivar = input->variable->find(s3var);
    if (s3ivar < 0) error->all(FLERR, "Fix servo/undrained sigma3: variable {} does not exist", s3var);
    if (!input->variable->equalstyle(s3ivar))
      error->all(FLERR, "Fix servo/undrained sigma3: variable {} is not equal-style", s3var);
  }
  // the pore fluid: pair sph/porous (alone or in hybrid) with its per-atom fields
  have_fluid = 0;
  role = nullptr;
  neval = nullptr;
  pmean_neval = -1.0;
  pmean_natoms = -1;
  auto *sph = dynamic_cast<PairSPHPorous *>(force->pair_match("sph/porous", 0));
  if (sph) {
    int dim = 0, flag = 0, cols = 0;
    role = (const int *) sph->extract("role", dim);
    idx_rho = atom->find_custom("demsph_rhobar", flag, cols);
    idx_p = atom->find_custom("demsph_pf", flag, cols);
    neval = (const double *) sph->extract("neval", dim);
    if (role && idx_rho >= 0 && idx_p >= 0) have_fluid = 1;
  }
  if (field && !have_fluid)
    error->all(FLERR, "Fix servo/undrained field yes needs pair_style sph/porous (the pore fluid whose "
               "pressure field it gives); a dry specimen has none: use field no");
}

double FixServoUndrained::cell_pressure()
{
  if (s3ivar >= 0) sigma3 = input->variable->compute_equal(s3ivar);
  return sigma3;
}

// V, H and the porosity of this step (no collective: fix membrane's global state)
void FixServoUndrained::measure()
{
  volume = tx->specimen_volume();
  height = tx->specimen_height();
  porosity = (volume > 0.0) ? 1.0 - tx->grains_volume() / volume : 0.0;
}

void FixServoUndrained::take_reference()
{
  if (volume <= 0.0 || height <= 0.0)
    error->all(FLERR, "Fix servo/undrained {}: the specimen volume of compute triaxial {} is {} (height {}): "
               "not defined yet (is the membrane set up?)", id, tx_id, volume, height);
  v0 = volume;
  h0 = height;
  u0 = u;
  eprev = 0.0;
  evmax = 0.0;
  ref_set = 1;
  if (comm->me == 0)
    utils::logmesg(lmp, "Fix servo/undrained {}: reference volume {} and height {} at step {} (u = {})\n", id,
                   v0, h0, update->ntimestep, u);
}

void FixServoUndrained::setup(int)
{
  cell_pressure();
  measure();
  if (!ref_set) take_reference();
  verr = (volume - DEMSPH::undrained_target_volume(v0, u, u0, porosity, kf)) / v0;
  pore_field();
}

void FixServoUndrained::end_of_step()
{
  const double s3 = cell_pressure();
  measure();
  if (!ref_set) take_reference();
  const double vt = DEMSPH::undrained_target_volume(v0, u, u0, porosity, kf);
  verr = (volume - vt) / v0;
  double du = DEMSPH::undrained_du(verr, eprev, kskel, alpha, beta, dumax, porosity, kf);
  // the effective cell pressure sigma3 - u the membrane applies stays >= 0 (a liquefied
  // specimen: u = sigma3)
  if (u + du > s3) du = s3 - u;
  u += du;
  eprev = DEMSPH::undrained_error_after(verr, du, porosity, kf);    // the target moved with u
  evmax = MAX(evmax, fabs(1.0 - volume / v0));
  pore_field();
}

/* ----------------------------------------------------------------------
   total pore pressure of each fluid particle of the group: u + (p_i - <p>), <p> the mean of
   the EOS pressure over the fluid particles of the group weighted by V_i = m_i / rhobar_i
------------------------------------------------------------------------- */

void FixServoUndrained::pore_field()
{
  if (!have_fluid) {
    pmean = 0.0;
    return;
  }
  const int nlocal = atom->nlocal;
  if (field && atom->nmax > nmax) {
    memory->destroy(pfield);
    nmax = atom->nmax;
    memory->create(pfield, nmax, "servo/undrained:pfield");
    vector_atom = pfield;
  }
  const int *mask = atom->mask, *type = atom->type;
  const double *rmass = atom->rmass;
  const double *rho = atom->dvector[idx_rho], *p = atom->dvector[idx_p];
  // <p> changes only where the pair evaluates the fields (every step, or every N with its
  // every N) or the fluid's atoms change: reduced then, not each step
  if (!neval || *neval != pmean_neval || atom->natoms != pmean_natoms) {
    double loc[2] = {0.0, 0.0}, all[2];
    for (int i = 0; i < nlocal; i++)
      if ((mask[i] & groupbit) && role[type[i]] == PairSPHPorous::FLUID && rho[i] > 0.0) {
        const double vi = rmass[i] / rho[i];
        loc[0] += vi * p[i];
        loc[1] += vi;
      }
    MPI_Allreduce(loc, all, 2, MPI_DOUBLE, MPI_SUM, world);
    pmean = (all[1] > 0.0) ? all[0] / all[1] : 0.0;
    pmean_neval = neval ? *neval : -1.0;
    pmean_natoms = atom->natoms;
  }
  if (!field) return;
  for (int i = 0; i < nlocal; i++)
    pfield[i] = ((mask[i] & groupbit) && role[type[i]] == PairSPHPorous::FLUID) ? u + (p[i] - pmean) : 0.0;
}

/* ---------------------------------------------------------------------- */

int FixServoUndrained::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "reference") == 0) {
    ref_set = 0;    // taken again at the next setup or step
    return 1;
  }
  (void) narg;
  return 0;
}

double FixServoUndrained::compute_scalar()
{
  return u;
}

double FixServoUndrained::compute_vector(int n)
{
  const double s3eff = sigma3 - u;
  auto s1eff = [&]() {
    if (tx->invoked_vector != update->ntimestep) tx->compute_vector();
    return tx->vector[4];
  };
  switch (n) {
    case 0: return u;
    case 1: return verr;
    case 2: return s1eff();
    case 3: return s3eff;
    case 4: return s1eff() + u;
    case 5: return s1eff() - s3eff;
    case 6: return (s1eff() + 2.0 * s3eff) / 3.0;
    case 7: return (h0 > 0.0) ? 1.0 - height / h0 : 0.0;
    case 8: return (v0 > 0.0) ? 1.0 - volume / v0 : 0.0;
    case 9: return porosity;
    case 10: return pmean;
    case 11: return evmax;
  }
  return 0.0;
}

/* ----------------------------------------------------------------------
   restart: u, the previous volume error, the reference (V0, H0, u0); the settings come from
   the command given after read_restart
------------------------------------------------------------------------- */

void FixServoUndrained::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  const double list[8] = {1.0, u, eprev, v0, h0, u0, (double) ref_set, evmax};
  int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 8, fp);
}

void FixServoUndrained::restart(char *buf)
{
  auto *list = (double *) buf;
  if ((int) list[0] != 1) error->all(FLERR, "Fix servo/undrained {}: unknown restart data version {}", id, list[0]);
  u = list[1];
  eprev = list[2];
  v0 = list[3];
  h0 = list[4];
  u0 = list[5];
  ref_set = (int) list[6];
  evmax = list[7];
  if (comm->me == 0)
    utils::logmesg(lmp, "Fix servo/undrained {}: u = {}, reference volume {} and height {} from the restart file\n",
                   id, u, v0, h0);
}

double FixServoUndrained::memory_usage()
{
  return (double) nmax * sizeof(double);
}
