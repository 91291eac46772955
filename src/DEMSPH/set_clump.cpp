/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: set_clump (see doc/set_clump.rst)

   set_clump group-ID keyword values ...
     diameter D       sphere diameter (with overlap OV or single)
     overlap OV       two spheres, centre distance l = (1 - OV) D, 0 <= OV < 1
     single           one sphere (a clump of one)
     axis random SEED | axis EX EY EZ
     density RHO | material FILE NAME    mass = density * union volume
     mass keep        with diameter: keep the atoms' masses (geometry-only change)
------------------------------------------------------------------------- */

#include "set_clump.h"

#include "atom.h"
#include "comm.h"
#include "demsph_clump.h"
#include "demsph_material.h"
#include "domain.h"
#include "error.h"
#include "group.h"

#include <cmath>
#include <cstdint>
#include <cstring>

using namespace LAMMPS_NS;

// counter-based hash (splitmix64) so that a random axis depends only on seed and atom ID,
// not on the number of MPI ranks or the atom order
static inline uint64_t splitmix64(uint64_t x)
{
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}
static inline double uniform01(uint64_t x)
{
  return (splitmix64(x) >> 11) * (1.0 / 9007199254740992.0);
}

void SetClump::command(int narg, char **arg)
{
  if (narg < 2) utils::missing_cmd_args(FLERR, "set_clump", error);
  if (domain->box_exist == 0) error->all(FLERR, "set_clump command before simulation box is defined");
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "set_clump requires atom attributes radius and rmass (atom_style sphere)");
  const int igroup = group->find(arg[0]);
  if (igroup < 0) error->all(FLERR, "Could not find set_clump group ID {}", arg[0]);
  const int groupbit = group->bitmask[igroup];

  double diameter = -1.0, overlap = -1.0, density = -1.0;
  int single = 0, axis_mode = 0;    // 0 keep, 1 random, 2 fixed
  int seed = 0;
  int keep_mass = 0;
  double axis[3] = {0.0, 0.0, 0.0};
  std::string name = "clump";

  int iarg = 1;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "diameter") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "set_clump diameter", error);
      diameter = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (diameter <= 0.0) error->all(FLERR, "Illegal set_clump diameter {}: must be > 0", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "overlap") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "set_clump overlap", error);
      overlap = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (overlap < 0.0 || overlap >= 1.0)
        error->all(FLERR, "Illegal set_clump overlap {}: must be in [0,1)", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "single") == 0) {
      single = 1;
      iarg += 1;
    } else if (strcmp(arg[iarg], "axis") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "set_clump axis", error);
      if (strcmp(arg[iarg + 1], "random") == 0) {
        if (iarg + 3 > narg) utils::missing_cmd_args(FLERR, "set_clump axis random", error);
        seed = utils::inumeric(FLERR, arg[iarg + 2], false, lmp);
        if (seed <= 0) error->all(FLERR, "Illegal set_clump axis random seed {}: must be > 0", arg[iarg + 2]);
        axis_mode = 1;
        iarg += 3;
      } else {
        if (iarg + 4 > narg) utils::missing_cmd_args(FLERR, "set_clump axis", error);
        for (int d = 0; d < 3; d++) axis[d] = utils::numeric(FLERR, arg[iarg + 1 + d], false, lmp);
        const double len = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
        if (len == 0.0) error->all(FLERR, "Illegal set_clump axis 0 0 0: must be a non-zero vector");
        for (double &c : axis) c /= len;
        axis_mode = 2;
        iarg += 4;
      }
    } else if (strcmp(arg[iarg], "density") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "set_clump density", error);
      density = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (density <= 0.0) error->all(FLERR, "Illegal set_clump density {}: must be > 0", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "material") == 0) {
      if (iarg + 3 > narg) utils::missing_cmd_args(FLERR, "set_clump material", error);
      density = DEMSPH::read_material(lmp, arg[iarg + 1], arg[iarg + 2], "set_clump").density;
      iarg += 3;
    } else if (strcmp(arg[iarg], "mass") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "set_clump mass", error);
      if (strcmp(arg[iarg + 1], "keep") != 0)
        error->all(FLERR, "Illegal set_clump mass {}: must be keep (or use density / material)",
                   arg[iarg + 1]);
      keep_mass = 1;
      iarg += 2;
    } else if (strcmp(arg[iarg], "property") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "set_clump property", error);
      name = arg[iarg + 1];
      if (utils::strmatch(name, "^d2_")) name = name.substr(3);
      iarg += 2;
    } else
      error->all(FLERR, "Unknown set_clump keyword {}", arg[iarg]);
  }
  if (single && overlap >= 0.0) error->all(FLERR, "set_clump: use either overlap or single, not both");
  if ((single || overlap >= 0.0) && diameter < 0.0)
    error->all(FLERR, "set_clump: overlap and single need the diameter keyword");
  if (diameter > 0.0 && !single && overlap < 0.0)
    error->all(FLERR, "set_clump: diameter needs overlap OV (two spheres) or single");
  // a new size without a density would keep whatever mass the atoms had (create_atoms
  // gives 4/3 pi (1/2)^3 kg, a placeholder): the mass must follow the geometry
  if (diameter > 0.0 && density < 0.0 && !keep_mass)
    error->all(FLERR, "set_clump: diameter needs density RHO or material FILE NAME (the union "
               "mass follows the new geometry), or mass keep");
  if (keep_mass && density > 0.0)
    error->all(FLERR, "set_clump: use either mass keep or density / material, not both");

  int flag, cols;
  const int index = atom->find_custom(name.c_str(), flag, cols);
  if (index < 0 || flag != 1 || cols != 4)
    error->all(FLERR, "set_clump requires the per-atom array d2_{} with 4 columns: "
               "fix ID all property/atom d2_{} 4 ghost yes (before read_data or create_atoms)",
               name, name);
  double **cl = atom->darray[index];
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  int *mask = atom->mask;
  tagint *tag = atom->tag;

  bigint count = 0;
  tagint noaxis = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (diameter > 0.0) {
      const double a = single ? 0.0 : DEMSPH::clump_half_length(diameter, overlap);
      cl[i][3] = a;
      radius[i] = DEMSPH::clump_bounding_radius(0.5 * diameter, a);
    }
    if (axis_mode == 1) {
      const uint64_t key = ((uint64_t) seed << 32) ^ (uint64_t) tag[i];
      const double z = 2.0 * uniform01(2 * key) - 1.0;
      const double phi = 2.0 * DEMSPH::PI * uniform01(2 * key + 1);
      const double rxy = sqrt(MAX(0.0, 1.0 - z * z));
      cl[i][0] = rxy * cos(phi);
      cl[i][1] = rxy * sin(phi);
      cl[i][2] = z;
    } else if (axis_mode == 2) {
      cl[i][0] = axis[0];
      cl[i][1] = axis[1];
      cl[i][2] = axis[2];
    }
    const double a = cl[i][3];
    if (a > 0.0 && !noaxis &&
        fabs(cl[i][0] * cl[i][0] + cl[i][1] * cl[i][1] + cl[i][2] * cl[i][2] - 1.0) > 1.0e-6)
      noaxis = tag[i];
    if (density > 0.0) rmass[i] = density * DEMSPH::clump_volume(radius[i] - a, a);
    count++;
  }
  tagint allnoaxis;
  MPI_Allreduce(&noaxis, &allnoaxis, 1, MPI_LMP_TAGINT, MPI_MAX, world);
  if (allnoaxis)
    error->all(FLERR, "set_clump: clump atom {} has no unit axis: add axis random SEED or axis EX EY EZ",
               allnoaxis);
  bigint allcount;
  MPI_Allreduce(&count, &allcount, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (comm->me == 0) utils::logmesg(lmp, "set_clump: {} atoms updated\n", allcount);
}
