/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   compute contact/local/clump (see doc/compute_contact_local_clump.rst)

   The rows come from PairGranularClump::local_contacts(): the pair's own sub-contact
   evaluation (contact_pair) on its current neighbor list and contact history, without
   advancing the springs, so the forces are those of the pair at this step.  Body 1 of a
   row is the neighbor list's i, body 2 its j; the columns are written in the frame "from 1
   to 2": normal and branch vector point from body 1 to body 2, and fn n + ft is the force
   that body 1 exerts on body 2.
------------------------------------------------------------------------- */

#include "compute_contact_local_clump.h"

#include "atom.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "update.h"

using namespace LAMMPS_NS;

/* ---------------------------------------------------------------------- */

ComputeContactLocalClump::ComputeContactLocalClump(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), pair(nullptr), nmax(0), alocal(nullptr)
{
  if (narg != 3)
    error->all(FLERR, "Illegal compute contact/local/clump command: takes no arguments after "
               "the style, got {}", arg[3]);
  local_flag = 1;
  size_local_rows = 0;
  size_local_cols = NCOL;
}

/* ---------------------------------------------------------------------- */

ComputeContactLocalClump::~ComputeContactLocalClump()
{
  memory->destroy(alocal);
}

/* ---------------------------------------------------------------------- */

void ComputeContactLocalClump::init()
{
  pair = dynamic_cast<PairGranularClump *>(force->pair_match("granular/clump", 1, 0));
  if (!pair) error->all(FLERR, "Compute contact/local/clump requires pair_style granular/clump");
}

/* ---------------------------------------------------------------------- */

void ComputeContactLocalClump::compute_local()
{
  invoked_local = update->ntimestep;
  if (!pair) init();
  pair->local_contacts(rows, groupbit);

  const int n = rows.size();
  if (n > nmax) {
    nmax = n;
    memory->destroy(alocal);
    memory->create(alocal, nmax, NCOL, "contact/local/clump:alocal");
    array_local = alocal;
  }
  size_local_rows = n;
  array_local = alocal;

  double **x = atom->x;
  const tagint *tag = atom->tag;
  for (int m = 0; m < n; m++) {
    const auto &c = rows[m];
    double *r = alocal[m];
    r[0] = tag[c.i];
    r[1] = tag[c.j];
    for (int k = 0; k < 3; k++) {
      r[2 + k] = c.point[k];
      r[5 + k] = -c.normal[k];             // from body 1 (i) to body 2 (j)
      r[8 + k] = x[c.j][k] - x[c.i][k];    // branch vector, j's image next to i
      r[12 + k] = -c.ft[k];                // tangential force of body 1 on body 2
    }
    r[11] = c.fn;
    r[15] = c.slip;
    r[16] = c.delta;
  }
}

/* ---------------------------------------------------------------------- */

double ComputeContactLocalClump::memory_usage()
{
  return (double) nmax * NCOL * sizeof(double) +
      (double) rows.capacity() * sizeof(PairGranularClump::SubContact);
}
