/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   Finding the data that DEMSPH styles share.  Every DEMSPH pair style and fix answers
   extract(KEY) for what it shares (its ClumpGeometry, its stable time-step limits);
   these helpers ask every pair style (each sub-style of pair hybrid) and every fix.
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_STYLES_H
#define LMP_DEMSPH_STYLES_H

#include <string>
#include <utility>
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

  // Cundall local damping of the time integrators (fix nve/clump damp alpha answers
  // extract(DAMPING_KEY) with its alpha): the stable step of a spring on a body damped
  // with alpha is 1/sqrt(1 + alpha) of the undamped one (damped_step_factor,
  // demsph_contact.h), so the time-step limits of the contact and membrane springs use it.
  struct Damping {
    static constexpr const char *DAMPING_KEY = "demsph:local_damping";
    std::vector<std::pair<int, double>> groups;    // groupbit, alpha of each damped integrator
    // the largest alpha of the integrators that move an atom of this mask (0: undamped)
    double of(int mask) const
    {
      double a = 0.0;
      for (const auto &g : groups)
        if ((mask & g.first) && g.second > a) a = g.second;
      return a;
    }
  };
  Damping damping_of_integrators(LAMMPS *lmp);

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
