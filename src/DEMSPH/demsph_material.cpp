/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: material parameter files (see demsph_material.h)
------------------------------------------------------------------------- */

#include "demsph_material.h"

#include "comm.h"
#include "error.h"
#include "potential_file_reader.h"
#include "tokenizer.h"

#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;

DEMSPH::Material DEMSPH::read_material(LAMMPS *lmp, const std::string &file,
                                       const std::string &name, const char *style)
{
  double vals[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  int found = 0;
  if (lmp->comm->me == 0) {
    PotentialFileReader reader(lmp, file, std::string(style) + " material");
    char *line;
    while ((line = reader.next_line(7))) {
      try {
        ValueTokenizer values(line);
        std::string mat = values.next_string();
        if (mat != name) continue;
        for (double &v : vals) v = values.next_double();
        found = 1;
        break;
      } catch (TokenizerException &e) {
        lmp->error->one(FLERR, "Invalid line in {} material file {}: {}", style, file, e.what());
      }
    }
  }
  MPI_Bcast(&found, 1, MPI_INT, 0, lmp->world);
  if (!found) lmp->error->all(FLERR, "Material {} not found in {} file {}", name, style, file);
  MPI_Bcast(vals, 6, MPI_DOUBLE, 0, lmp->world);
  Material m;
  m.name = name;
  m.c = {vals[0], vals[1], vals[2], vals[3], vals[4]};
  m.density = vals[5];
  if (m.c.kn <= 0.0 || m.c.kt < 0.0 || m.c.mu < 0.0 || m.c.zn < 0.0 || m.c.zn >= 1.0 ||
      m.c.zt < 0.0 || m.c.zt >= 1.0 || m.density <= 0.0)
    lmp->error->all(FLERR,
                    "Invalid material {} in {} file {}: need kn > 0, kt >= 0, mu >= 0, "
                    "0 <= zeta < 1, density > 0",
                    name, style, file);
  return m;
}
