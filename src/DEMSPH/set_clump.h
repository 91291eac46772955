/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: set_clump command (geometry, orientation, union mass)
------------------------------------------------------------------------- */

#ifdef COMMAND_CLASS
// clang-format off
CommandStyle(set_clump,SetClump);
// clang-format on
#else

#ifndef LMP_SET_CLUMP_H
#define LMP_SET_CLUMP_H

#include "command.h"

namespace LAMMPS_NS {

class SetClump : public Command {
 public:
  SetClump(class LAMMPS *lmp) : Command(lmp) {};
  void command(int, char **) override;
};

}    // namespace LAMMPS_NS

#endif
#endif
