/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: set_sph (see doc/set_sph.rst)

   set_sph group-ID saturate keyword values ...
     density RHO            target fluid density (default: rho0 of pair sph/porous)
     hydrostatic X Y Z      hydrostatic Tait density below the point X Y Z, where p = pback
     gravity GX GY GZ       gravity vector for hydrostatic (default: the pair's wall gravity)
     boundary VOL           boundary particles of the group get mass rho_f(x) VOL
     iterate N              at most N mass updates (default 20)
     tolerance TOL          stop when max |m_new / m - 1| < TOL (default 1e-10)

   The fluid particles' masses are iterated to m_i = eps_i rho_f(x_i) / sigma_i, so that the
   pair's superficial density rhobar_i = m_i sigma_i equals eps_i rho_f(x_i) at every particle:
   each update evaluates the pair's fields (run 0) and sets m_i <- m_i eps_i rho_f / rhobar_i.
   sigma_i = sum_j W_ij does not depend on the masses (number-density summation), so the
   update is exact for the given positions; the loop repeats it only because the boundary
   particles' extrapolated densities (wall extrapolate) depend on the fluid pressures.
------------------------------------------------------------------------- */

#include "set_sph.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "input.h"
#include "modify.h"
#include "pair_sph_porous.h"
#include "pair.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

namespace {
enum { FLUID = PairSPHPorous::FLUID, BOUNDARY = PairSPHPorous::BOUNDARY };    // pair sph/porous roles
}

void SetSPH::command(int narg, char **arg)
{
  if (narg < 2) utils::missing_cmd_args(FLERR, "set_sph", error);
  if (domain->box_exist == 0) error->all(FLERR, "set_sph command before simulation box is defined");
  if (!atom->rmass_flag) error->all(FLERR, "set_sph requires per-atom masses (atom_style sphere)");
  const int igroup = group->find(arg[0]);
  if (igroup < 0) error->all(FLERR, "Could not find set_sph group ID {}", arg[0]);
  const int groupbit = group->bitmask[igroup];
  const std::string gname = arg[0];    // arg is not valid after the first input->one()
  if (strcmp(arg[1], "saturate") != 0)
    error->all(FLERR, "Illegal set_sph mode {}: the only mode is saturate", arg[1]);

  double density = -1.0, bvol = -1.0, tol = 1.0e-10;
  int hydro = 0, gset = 0, niter = 20;
  double xref[3] = {0.0, 0.0, 0.0}, g[3] = {0.0, 0.0, 0.0};
  int iarg = 2;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "density") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "set_sph density", error);
      density = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(density > 0.0)) error->all(FLERR, "Illegal set_sph density {}: must be > 0", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "hydrostatic") == 0) {
      if (iarg + 4 > narg) utils::missing_cmd_args(FLERR, "set_sph hydrostatic", error);
      for (int d = 0; d < 3; d++) xref[d] = utils::numeric(FLERR, arg[iarg + 1 + d], false, lmp);
      hydro = 1;
      iarg += 4;
    } else if (strcmp(kw, "gravity") == 0) {
      if (iarg + 4 > narg) utils::missing_cmd_args(FLERR, "set_sph gravity", error);
      for (int d = 0; d < 3; d++) g[d] = utils::numeric(FLERR, arg[iarg + 1 + d], false, lmp);
      gset = 1;
      iarg += 4;
    } else if (strcmp(kw, "boundary") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "set_sph boundary", error);
      bvol = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(bvol > 0.0)) error->all(FLERR, "Illegal set_sph boundary volume {}: must be > 0", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "iterate") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "set_sph iterate", error);
      niter = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      if (niter < 1) error->all(FLERR, "Illegal set_sph iterate {}: must be >= 1", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(kw, "tolerance") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "set_sph tolerance", error);
      tol = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(tol > 0.0)) error->all(FLERR, "Illegal set_sph tolerance {}: must be > 0", arg[iarg + 1]);
      iarg += 2;
    } else
      error->all(FLERR, "Illegal set_sph keyword {}", kw);
  }
  if (gset && !hydro) error->all(FLERR, "set_sph gravity needs the keyword hydrostatic X Y Z");

  Pair *pair = force->pair_match("^sph/porous", 0);
  if (!pair) error->all(FLERR, "set_sph needs pair_style sph/porous (alone or in hybrid) to be defined");

  // evaluates the pair's fields for the current positions and masses (no time step)
  auto evaluate = [&]() { lmp->input->one("run 0 post no"); };
  evaluate();

  int dim;
  const double rho0 = *(double *) pair->extract("rho0", dim);
  const double c0 = *(double *) pair->extract("c0", dim);
  const int *role = (const int *) pair->extract("role", dim);
  if (density < 0.0) density = rho0;
  if (hydro && !gset) {
    const double *gp = (const double *) pair->extract("gravity", dim);
    if (gp) for (int d = 0; d < 3; d++) g[d] = gp[d];
    if (g[0] == 0.0 && g[1] == 0.0 && g[2] == 0.0)
      error->all(FLERR, "set_sph hydrostatic: no gravity (give gravity GX GY GZ, or the pair's "
                 "wall extrapolate gravity)");
  }
  const double B = c0 * c0 * rho0 / 7.0;

  // target fluid density at x: the Tait hydrostatic density with rho = density at xref,
  //   rho^6 = density^6 + 6 rho0^7 g.(x - xref) / (7 B)   (integral of dp / rho = g . dx)
  auto rho_f = [&](const double *x) {
    if (!hydro) return density;
    const double gh = g[0] * (x[0] - xref[0]) + g[1] * (x[1] - xref[1]) + g[2] * (x[2] - xref[2]);
    const double r6 = pow(density, 6.0) + 6.0 * pow(rho0, 7.0) * gh / (7.0 * B);
    if (!(r6 > 0.0))
      error->one(FLERR, "set_sph hydrostatic: point ({}, {}, {}) is so far above the reference that "
                 "the fluid would be in tension beyond the Tait law's range", x[0], x[1], x[2]);
    return pow(r6, 1.0 / 6.0);
  };

  int flag, cols;
  const int irho = atom->find_custom("demsph_rhobar", flag, cols);
  const int ieps = atom->find_custom("demsph_eps", flag, cols);
  if (irho < 0 || ieps < 0) error->all(FLERR, "set_sph: pair sph/porous fields not found");

  double **x = atom->x;
  int *mask = atom->mask;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  double *rmass = atom->rmass;

  bigint nf_local = 0, nb_local = 0, nf, nb;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (role[type[i]] == FLUID) nf_local++;
    if (role[type[i]] == BOUNDARY) nb_local++;
  }
  MPI_Allreduce(&nf_local, &nf, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  MPI_Allreduce(&nb_local, &nb, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (nf == 0) error->all(FLERR, "set_sph group {} has no fluid particles of pair sph/porous", gname);
  if (nb > 0 && bvol < 0.0)
    error->all(FLERR, "set_sph: group {} holds {} boundary particles: give boundary VOL (their "
               "masses become rho_f VOL) or use a group of fluid particles only", gname, nb);

  // pair sph/porous wall image keeps each boundary particle's lattice volume (its image
  // weight is that volume times the fluid's number density next to it): stored whatever the
  // pair's wall mode now, so that a restart or a later 'wall image' has it (the pair's init
  // finds this fix and makes none of its own)
  int ibv = atom->find_custom("demsph_bvol", flag, cols);
  if (ibv < 0 && bvol > 0.0 && nb > 0) {
    modify->add_fix(fmt::format("{} all property/atom d_demsph_bvol", PairSPHPorous::BVOL_FIX));
    ibv = atom->find_custom("demsph_bvol", flag, cols);
  }
  if (ibv >= 0 && (flag != 1 || cols != 0))
    error->all(FLERR, "set_sph: the per-atom property demsph_bvol must be a double vector "
               "(d_demsph_bvol, not i_ or d2_)");
  if (bvol > 0.0)
    for (int i = 0; i < nlocal; i++)
      if ((mask[i] & groupbit) && role[type[i]] == BOUNDARY) {
        rmass[i] = rho_f(x[i]) * bvol;
        if (ibv >= 0) atom->dvector[ibv][i] = bvol;
      }

  double change = 0.0;
  int k = 0;
  for (k = 1; k <= niter; k++) {
    if (k > 1 || bvol > 0.0) evaluate();
    double *rho = atom->dvector[irho];
    double *eps = atom->dvector[ieps];
    rmass = atom->rmass;
    x = atom->x;
    mask = atom->mask;
    type = atom->type;
    double local = 0.0;
    for (int i = 0; i < atom->nlocal; i++) {
      if (!(mask[i] & groupbit) || role[type[i]] != FLUID) continue;
      if (!(rho[i] > 0.0)) error->one(FLERR, "set_sph: fluid atom {} has no density", atom->tag[i]);
      const double factor = eps[i] * rho_f(x[i]) / rho[i];
      local = MAX(local, fabs(factor - 1.0));
      rmass[i] *= factor;
    }
    MPI_Allreduce(&local, &change, 1, MPI_DOUBLE, MPI_MAX, world);
    if (change < tol) break;
  }
  evaluate();    // fields (and ghost masses) consistent with the final masses

  double msum = 0.0, all;
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && role[atom->type[i]] == FLUID) msum += atom->rmass[i];
  MPI_Allreduce(&msum, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  if (comm->me == 0)
    utils::logmesg(lmp, "set_sph: {} fluid particles saturated ({} mass updates, last max relative "
                   "change {:.3g}), fluid mass {:.8g}{}\n", nf, MIN(k, niter), change, all,
                   bvol > 0.0 ? fmt::format(", {} boundary particles set to rho_f x {:.6g}", nb, bvol)
                              : std::string());
  if (change >= tol)
    error->all(FLERR, "set_sph: masses not converged to tolerance {} after {} updates (last change "
               "{:.3g}): raise iterate", tol, niter, change);
}
