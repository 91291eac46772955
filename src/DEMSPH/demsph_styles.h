/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   Finding the data that DEMSPH styles share.  Every DEMSPH pair style and fix answers
   extract(KEY) for what it shares (its ClumpGeometry, its stable time-step limits);
   these helpers ask every pair style (each sub-style of pair hybrid) and every fix.
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_STYLES_H
#define LMP_DEMSPH_STYLES_H

#include <string>
#include <vector>

namespace LAMMPS_NS {
class LAMMPS;
namespace DEMSPH {

  struct Shared {
    std::string who;    // "pair granular/clump", "fix ID sph/drag", ...
    void *ptr;
  };

  // every non-null extract(key) of the pair styles (sub-styles of hybrid) and fixes
  std::vector<Shared> extract_all(LAMMPS *lmp, const char *key);

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
