/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: plugin registration.
   Loaded automatically from LAMMPS_PLUGIN_PATH (file name ends in plugin.so).
------------------------------------------------------------------------- */

#include "lammpsplugin.h"

#include "error.h"
#include "lammps.h"
#include "output.h"
#include "version.h"

#include "compute_contact_local_clump.h"
#include "compute_triaxial.h"
#ifdef DEMSPH_HAVE_HDF5
#include "dump_h5.h"
#endif
#include "fix_demsph_dtguard.h"
#include "fix_membrane.h"
#include "fix_membrane_boundary.h"
#include "fix_neigh_history_clump.h"
#include "fix_nve_clump.h"
#include "fix_servo_undrained.h"
#include "fix_sph_drag.h"
#include "fix_sph_open.h"
#include "fix_wall_clump.h"
#include "pair_granular_clump.h"
#include "pair_sph_porous.h"
#include "set_clump.h"
#include "set_sph.h"

#include <cstdlib>
#include <cstring>

using namespace LAMMPS_NS;

static Pair *granular_clump_creator(LAMMPS *lmp)
{
  return new PairGranularClump(lmp);
}
static Pair *sph_porous_creator(LAMMPS *lmp)
{
  return new PairSPHPorous(lmp);
}
static Fix *nve_clump_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixNVEClump(lmp, argc, argv);
}
static Fix *membrane_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixMembrane(lmp, argc, argv);
}
static Compute *triaxial_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new ComputeTriaxial(lmp, argc, argv);
}
static Compute *contact_local_clump_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new ComputeContactLocalClump(lmp, argc, argv);
}
static Fix *sph_drag_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixSPHDrag(lmp, argc, argv);
}
static Fix *sph_open_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixSPHOpen(lmp, argc, argv);
}
static Fix *wall_clump_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixWallClump(lmp, argc, argv);
}
static Fix *dtguard_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixDEMSPHDtGuard(lmp, argc, argv);
}
static Fix *neigh_history_clump_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixNeighHistoryClump(lmp, argc, argv);
}
static Fix *membrane_boundary_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixMembraneBoundary(lmp, argc, argv);
}
static Fix *servo_undrained_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixServoUndrained(lmp, argc, argv);
}
#ifdef DEMSPH_HAVE_HDF5
static Dump *dump_h5_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new DumpH5(lmp, argc, argv);
}
#endif
static Command *set_clump_creator(LAMMPS *lmp)
{
  return new SetClump(lmp);
}
static Command *set_sph_creator(LAMMPS *lmp)
{
  return new SetSPH(lmp);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto *lmpptr = (LAMMPS *) lmp;
  // the host must be the LAMMPS version the plugin was compiled against: class layouts
  // differ between versions, so a mismatch would crash or compute garbage
  if (strcmp(lmpptr->version, LAMMPS_VERSION) != 0 && !getenv("DEMSPH_ALLOW_VERSION_MISMATCH"))
    lmpptr->error->all(FLERR,
                       "DEMSPH plugin was compiled for LAMMPS version {} but is loaded into LAMMPS "
                       "version {}: rebuild it (tools/setup.sh) or set "
                       "DEMSPH_ALLOW_VERSION_MISMATCH=1 at your own risk",
                       LAMMPS_VERSION, lmpptr->version);

  lammpsplugin_t plugin;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;
  plugin.version = LAMMPS_VERSION;
  plugin.author = "DEMSPH developers";
  plugin.handle = handle;

  plugin.style = "pair";
  plugin.name = "granular/clump";
  plugin.info = "DEMSPH linear contact between two-sphere clumps";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &granular_clump_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "pair";
  plugin.name = "sph/porous";
  plugin.info = "DEMSPH SPH pore fluid on the locally averaged equations";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &sph_porous_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "nve/clump";
  plugin.info = "DEMSPH integrator for one-atom clumps with local damping";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &nve_clump_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "sph/drag";
  plugin.info = "DEMSPH two-way solid-fluid drag (Ergun / Wen-Yu)";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &sph_drag_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "sph/open";
  plugin.info = "DEMSPH pressure-prescribed open (outflow) boundary of the SPH fluid";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &sph_open_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "wall/clump";
  plugin.info = "DEMSPH rigid walls touching each sphere of a clump with the grain contact law";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &wall_clump_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "membrane";
  plugin.info = "DEMSPH flexible membrane of a triaxial specimen (grid, springs, follower pressure)";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &membrane_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "compute";
  plugin.name = "triaxial";
  plugin.info = "DEMSPH volume, strains and stresses of a triaxial specimen";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &triaxial_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "compute";
  plugin.name = "contact/local/clump";
  plugin.info = "DEMSPH per-contact data of pair granular/clump (fabric, force chains)";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &contact_local_clump_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "DEMSPH/DTGUARD";
  plugin.info = "DEMSPH internal: stable time-step limits of all DEMSPH styles";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &dtguard_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "NEIGH_HISTORY/CLUMP";
  plugin.info = "DEMSPH internal: contact history of pair granular/clump";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &neigh_history_clump_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "membrane/boundary";
  plugin.info = "DEMSPH ghost SPH boundary particles on a fix membrane and its end walls";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &membrane_boundary_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "servo/undrained";
  plugin.info = "DEMSPH mean pore pressure of an undrained specimen from its constant volume";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &servo_undrained_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "command";
  plugin.name = "set_clump";
  plugin.info = "DEMSPH clump geometry, orientation and union mass";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &set_clump_creator;
  (*register_plugin)(&plugin, lmp);

#ifdef DEMSPH_HAVE_HDF5
  // LAMMPS 4Feb2025's plugin loader has no dump styles: enter it in the dump style map
  (*lmpptr->output->dump_map)["h5"] = &dump_h5_creator;
#endif

  plugin.style = "command";
  plugin.name = "set_sph";
  plugin.info = "DEMSPH saturated start of a pore fluid (masses from porosity, hydrostatic)";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &set_sph_creator;
  (*register_plugin)(&plugin, lmp);
}
