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

  // inline contact coefficients "kn KN kt KT mu MU [dampn Z] [dampt Z]" (any order) from
  // arg[iarg]; stops at the first word that is not one of these keywords and returns the
  // number of words read.  Errors name the style, the keyword and the value; kn, kt and mu
  // are required.  The syntax of pair_coeff granular/clump (pair_granular_clump.cpp, which
  // still has its own copy of this loop) for the styles that take coefficients inline.
  int parse_contact_coeffs(LAMMPS *lmp, int narg, char **arg, int iarg, const char *style,
                           ContactCoeffs &c);

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
