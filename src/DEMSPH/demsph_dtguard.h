/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   Stable time-step limits of DEMSPH styles, gathered in one place.

   Each DEMSPH style computes its limits in init() (contact springs, membrane springs,
   SPH acoustic and viscous limits, explicit drag, ...) into a DtLimits member and returns
   it from extract(DtLimits::EXTRACT_KEY).  The hidden fix DEMSPH/DTGUARD (created by the
   first DEMSPH style, see fix_demsph_dtguard.h) reads all of them at the setup of every run,
   reports the binding one once, and stops the run (mode error, the default of every style's
   dtcheck keyword) or warns (dtcheck warn, unprotected) when the time step exceeds it.
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_DTGUARD_H
#define LMP_DEMSPH_DTGUARD_H

#include <string>
#include <vector>

namespace LAMMPS_NS {
class LAMMPS;
namespace DEMSPH {

  enum DtCheck { DTCHECK_NO = 0, DTCHECK_WARN = 1, DTCHECK_ERROR = 2 };

  // "no" | "warn" | "error" -> DtCheck; error naming the style and value otherwise
  int parse_dtcheck(LAMMPS *lmp, const char *style, const char *value);

  struct DtLimit {
    double dt;           // the largest stable time step of this mechanism
    std::string what;    // what it is and the formula, for the report
  };

  struct DtLimits {
    int mode = DTCHECK_ERROR;    // the style's dtcheck setting
    std::vector<DtLimit> list;
    void clear() { list.clear(); }
    void add(double dt, const std::string &what) { list.push_back({dt, what}); }
    static constexpr const char *EXTRACT_KEY = "demsph:dtlimits";
  };

  // make sure the guard fix exists (call from a pair constructor or a fix post_constructor)
  void ensure_dtguard(LAMMPS *lmp);

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
