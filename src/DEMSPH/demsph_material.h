/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: material parameter files in potentials/.
   One parser for pair granular/clump (contact coefficients) and set_clump (density).

   File format (LAMMPS potential-file conventions): the first line carries
     # DATE: yyyy-mm-dd UNITS: si CONTRIBUTOR: ... CITATION: ...
   then one material per line, '#' starts a comment:
     name  kn  kt  mu  zeta_n  zeta_t  density
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_MATERIAL_H
#define LMP_DEMSPH_MATERIAL_H

#include "demsph_contact.h"
#include "pointers.h"

#include <string>

namespace LAMMPS_NS {
namespace DEMSPH {

  struct Material {
    std::string name;
    ContactCoeffs c;
    double density;
  };

  // read material `name` from `file` (on rank 0, broadcast); errors name file and material
  Material read_material(LAMMPS *lmp, const std::string &file, const std::string &name,
                         const char *style);

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
