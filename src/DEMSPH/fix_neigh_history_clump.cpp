/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: fix NEIGH_HISTORY/CLUMP (see fix_neigh_history_clump.h)
------------------------------------------------------------------------- */

#include "fix_neigh_history_clump.h"

#include "comm.h"
#include "update.h"

using namespace LAMMPS_NS;

void FixNeighHistoryClump::write_restart(FILE *fp)
{
  // during a run (restart output) the neighbor list is current: copy it as LAMMPS does
  if (update->whichflag != 0) {
    FixNeighHistory::write_restart(fp);
    return;
  }
  // between runs (write_restart command): the per-atom arrays hold the history since
  // post_run(); only the (empty) global record is written
  if (comm->me == 0) {
    int size = 0;
    fwrite(&size, sizeof(int), 1, fp);
  }
}
