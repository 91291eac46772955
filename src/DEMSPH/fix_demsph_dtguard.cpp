/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: fix DEMSPH/DTGUARD (see demsph_dtguard.h)
------------------------------------------------------------------------- */

#include "fix_demsph_dtguard.h"

#include "demsph_dtguard.h"
#include "demsph_styles.h"

#include "comm.h"
#include "error.h"
#include "modify.h"
#include "update.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static constexpr const char *GUARD_ID = "DEMSPH_DTGUARD";

int DEMSPH::parse_dtcheck(LAMMPS *lmp, const char *style, const char *value)
{
  if (strcmp(value, "no") == 0) return DTCHECK_NO;
  if (strcmp(value, "warn") == 0) return DTCHECK_WARN;
  if (strcmp(value, "error") == 0) return DTCHECK_ERROR;
  lmp->error->all(FLERR, "Illegal {} dtcheck value {}: must be error, warn or no", style, value);
  return DTCHECK_ERROR;
}

void DEMSPH::ensure_dtguard(LAMMPS *lmp)
{
  if (!lmp->modify->get_fix_by_id(GUARD_ID))
    lmp->modify->add_fix(fmt::format("{} all DEMSPH/DTGUARD", GUARD_ID));
}

/* ---------------------------------------------------------------------- */

FixDEMSPHDtGuard::FixDEMSPHDtGuard(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  if (narg != 3) error->all(FLERR, "Illegal fix DEMSPH/DTGUARD command (internal fix)");
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
  binding = 0.0;
}

int FixDEMSPHDtGuard::setmask()
{
  return 0;
}

void FixDEMSPHDtGuard::setup(int)
{
  check();
}

/* ----------------------------------------------------------------------
   all limits of all DEMSPH styles (computed in their init()): report the binding one once
   per change, stop if it is exceeded and its style says error, warn if it says warn
------------------------------------------------------------------------- */

void FixDEMSPHDtGuard::check()
{
  const double dt = update->dt;
  struct Entry {
    std::string who, what;
    double dt;
    int mode;
  };
  std::vector<Entry> all;
  for (auto &s : DEMSPH::extract_all(lmp, DEMSPH::DtLimits::EXTRACT_KEY)) {
    auto *lim = (const DEMSPH::DtLimits *) s.ptr;
    for (auto &l : lim->list)
      if (l.dt > 0.0) all.push_back({s.who, l.what, l.dt, lim->mode});
  }
  binding = 0.0;
  if (all.empty()) return;

  // the binding limit among the checked ones (dtcheck no: reported, never binding)
  int ib = -1;
  for (int k = 0; k < (int) all.size(); k++)
    if (all[k].mode != DEMSPH::DTCHECK_NO && (ib < 0 || all[k].dt < all[ib].dt)) ib = k;
  std::string report = fmt::format("DEMSPH time step {:.6g}:", dt);
  for (int k = 0; k < (int) all.size(); k++)
    report += fmt::format("{} {} {}: {:.6g}{}", k ? ";" : "", all[k].who, all[k].what, all[k].dt,
                          (k == ib) ? " (binding)" : (all[k].mode == DEMSPH::DTCHECK_NO ? " (unchecked)" : ""));
  if (ib < 0) {
    if (comm->me == 0 && report != last_report) utils::logmesg(lmp, report + "\n");
    last_report = report;
    return;
  }
  binding = all[ib].dt;
  if (comm->me == 0 && report != last_report) utils::logmesg(lmp, report + "\n");
  last_report = report;

  // every exceeded limit whose style stops: the smallest one names the cause
  int ie = -1, iw = -1;
  for (int k = 0; k < (int) all.size(); k++) {
    if (dt <= all[k].dt) continue;
    if (all[k].mode == DEMSPH::DTCHECK_ERROR && (ie < 0 || all[k].dt < all[ie].dt)) ie = k;
    if (all[k].mode == DEMSPH::DTCHECK_WARN && (iw < 0 || all[k].dt < all[iw].dt)) iw = k;
  }
  if (ie >= 0)
    error->all(FLERR, "Time step {:.6g} exceeds the stable limit {:.6g} of {} ({}): reduce the "
               "timestep (or run unprotected with dtcheck warn of that style)", dt, all[ie].dt,
               all[ie].who, all[ie].what);
  if (iw >= 0 && comm->me == 0)
    error->warning(FLERR, "Time step {:.6g} exceeds the stable limit {:.6g} of {} ({}); running "
                   "unprotected (dtcheck warn)", dt, all[iw].dt, all[iw].who, all[iw].what);
}

double FixDEMSPHDtGuard::compute_scalar()
{
  return binding;
}
