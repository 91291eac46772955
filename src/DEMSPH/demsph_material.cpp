/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: material parameter files (see demsph_material.h)
------------------------------------------------------------------------- */

#include "demsph_material.h"

#include "comm.h"
#include "error.h"
#include "potential_file_reader.h"
#include "tokenizer.h"
#include "utils.h"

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

int DEMSPH::parse_contact_coeffs(LAMMPS *lmp, int narg, char **arg, int iarg, const char *style,
                                 ContactCoeffs &c)
{
  Error *error = lmp->error;
  c = {-1.0, -1.0, -1.0, 0.0, 0.0};
  const int start = iarg;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    double *slot = nullptr;
    if (strcmp(kw, "kn") == 0) slot = &c.kn;
    else if (strcmp(kw, "kt") == 0) slot = &c.kt;
    else if (strcmp(kw, "mu") == 0) slot = &c.mu;
    else if (strcmp(kw, "dampn") == 0) slot = &c.zn;
    else if (strcmp(kw, "dampt") == 0) slot = &c.zt;
    else break;
    if (iarg + 2 > narg) error->all(FLERR, "{} keyword {} needs a value", style, kw);
    const double val = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    if (slot == &c.kn && val <= 0.0)
      error->all(FLERR, "Illegal {} value {} for kn: must be > 0", style, arg[iarg + 1]);
    if ((slot == &c.kt || slot == &c.mu) && val < 0.0)
      error->all(FLERR, "Illegal {} value {} for {}: must be >= 0", style, arg[iarg + 1], kw);
    if ((slot == &c.zn || slot == &c.zt) && (val < 0.0 || val >= 1.0))
      error->all(FLERR, "Illegal {} value {} for {}: must be in [0,1)", style, arg[iarg + 1], kw);
    *slot = val;
    iarg += 2;
  }
  if (c.kn < 0.0) error->all(FLERR, "{}: missing kn (coefficients kn KN kt KT mu MU)", style);
  if (c.kt < 0.0) error->all(FLERR, "{}: missing kt (coefficients kn KN kt KT mu MU)", style);
  if (c.mu < 0.0) error->all(FLERR, "{}: missing mu (coefficients kn KN kt KT mu MU)", style);
  return iarg - start;
}
