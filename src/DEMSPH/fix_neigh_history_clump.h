/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   fix NEIGH_HISTORY/CLUMP (internal, created by pair granular/clump): LAMMPS's neighbor
   history with one change for restart files written by the write_restart command.

   FixNeighHistory::write_restart() copies the history from the neighbor list into the
   per-atom arrays (pre_exchange) before they are packed.  The write_restart command,
   between runs, first re-inits, remaps, exchanges atoms and rebuilds the ghosts, so that
   copy reads the old neighbor list with the new ghost indices and attaches histories to
   the wrong partners (in a periodic box on one rank: the forces after read_restart were
   off by up to 100 %, measured also with LAMMPS's pair granular).  Between runs the copy
   is not needed: post_run() made it at the end of the run and the exchange carried it.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(NEIGH_HISTORY/CLUMP,FixNeighHistoryClump);
// clang-format on
#else

#ifndef LMP_FIX_NEIGH_HISTORY_CLUMP_H
#define LMP_FIX_NEIGH_HISTORY_CLUMP_H

#include "fix_neigh_history.h"

namespace LAMMPS_NS {

class FixNeighHistoryClump : public FixNeighHistory {
 public:
  FixNeighHistoryClump(class LAMMPS *lmp, int narg, char **arg) : FixNeighHistory(lmp, narg, arg) {}
  void write_restart(FILE *) override;
};

}    // namespace LAMMPS_NS

#endif
#endif
