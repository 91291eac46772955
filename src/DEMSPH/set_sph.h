/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: set_sph command (saturated start of a pore fluid)
------------------------------------------------------------------------- */

#ifdef COMMAND_CLASS
// clang-format off
CommandStyle(set_sph,SetSPH);
// clang-format on
#else

#ifndef LMP_SET_SPH_H
#define LMP_SET_SPH_H

#include "command.h"

namespace LAMMPS_NS {

class SetSPH : public Command {
 public:
  SetSPH(class LAMMPS *lmp) : Command(lmp) {};
  void command(int, char **) override;
};

}    // namespace LAMMPS_NS

#endif
#endif
