/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: shared data of DEMSPH styles (see demsph_styles.h),
   the clump-geometry accessor (demsph_clump_geometry.h)
------------------------------------------------------------------------- */

#include "demsph_styles.h"

#include "demsph_clump_geometry.h"

#include "atom.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "lammps.h"
#include "modify.h"
#include "pair.h"

#include <set>

using namespace LAMMPS_NS;

// the pair styles of the package (what pair hybrid may hold that answers DEMSPH keys)
static const char *const PAIR_STYLES[] = {"granular/clump", "sph/porous"};

std::vector<DEMSPH::Shared> DEMSPH::extract_all(LAMMPS *lmp, const char *key)
{
  std::vector<Shared> out;
  Force *force = lmp->force;
  if (force->pair) {
    std::vector<std::pair<std::string, Pair *>> pairs;
    if (utils::strmatch(force->pair_style, "^hybrid")) {
      // the sub-styles of pair hybrid by name (Force::pair_match with a pattern would return
      // the hybrid style itself, whose extract() answers for its first sub-style only); n-th
      // instance of a name; pair_match returns the same one again when there is only one
      std::set<Pair *> seen;
      for (const char *name : PAIR_STYLES)
        for (int n = 1;; n++) {
          Pair *p = force->pair_match(name, 1, n);
          if (!p || seen.count(p)) break;
          seen.insert(p);
          pairs.emplace_back(name, p);
        }
    } else
      pairs.emplace_back(force->pair_style, force->pair);
    for (auto &p : pairs) {
      int dim = 0;
      void *ptr = p.second->extract(key, dim);
      if (ptr) out.push_back({"pair " + p.first, ptr});
    }
  }
  for (Fix *f : lmp->modify->get_fix_list()) {
    int dim = 0;
    void *ptr = f->extract(key, dim);
    if (ptr) out.push_back({fmt::format("fix {} {}", f->id, f->style), ptr});
  }
  return out;
}

/* ---------------------------------------------------------------------- */

void DEMSPH::ClumpGeometry::parse(const char *value)
{
  std::string v = value;
  if (utils::strmatch(v, "^d2_")) v = v.substr(3);
  given = name = v;
  explicit_name = true;
}

DEMSPH::ClumpView DEMSPH::ClumpGeometry::view(Atom *atom) const
{
  ClumpView cv;
  cv.cl = (index >= 0) ? atom->darray[index] : nullptr;
  cv.x = atom->x;
  cv.v = atom->v;
  cv.omega = atom->omega_flag ? atom->omega : nullptr;
  cv.radius = atom->radius;
  return cv;
}

void DEMSPH::ClumpGeometry::init(LAMMPS *lmp, bool needed)
{
  Error *error = lmp->error;

  // the name: the one given explicitly to any DEMSPH style; two different ones are an error
  std::string chosen, chosen_by;
  for (auto &s : extract_all(lmp, EXTRACT_KEY)) {
    auto *g = (const ClumpGeometry *) s.ptr;
    if (!g->explicit_name) continue;
    if (chosen.empty()) {
      chosen = g->given;
      chosen_by = s.who;
    } else if (g->given != chosen)
      error->all(FLERR,
                 "DEMSPH styles disagree on the clump geometry: {} uses property {}, {} uses "
                 "property {}: give the same property NAME to every style (or to one only)",
                 chosen_by, chosen, s.who, g->given);
  }
  name = explicit_name ? given : (chosen.empty() ? std::string("clump") : chosen);

  index = -1;
  if (name == "none") return;    // explicitly a scene of single spheres

  int flag = 0, cols = 0, ghost = 0;
  const int idx = lmp->atom->find_custom_ghost(name.c_str(), flag, cols, ghost);
  if (idx < 0) {
    if (!needed) return;
    error->all(FLERR,
               "{}: no clump geometry array d2_{}: add fix property/atom d2_{} 4 ghost yes (set by "
               "set_clump) before the atoms, or use property NAME, or property none for single "
               "spheres", style, name, name);
  }
  if (flag != 1 || cols != 4)
    error->all(FLERR, "{}: clump geometry d2_{} must be an array of 4 columns (axis e, half "
               "length a)", style, name);
  if (!ghost)
    error->all(FLERR, "{}: clump geometry d2_{} needs ghost yes (fix property/atom)", style, name);
  index = idx;
}

/* ----------------------------------------------------------------------
   the damped integrators (time_integrate fixes answering Damping::DAMPING_KEY)
------------------------------------------------------------------------- */

LAMMPS_NS::DEMSPH::Damping LAMMPS_NS::DEMSPH::damping_of_integrators(LAMMPS *lmp)
{
  Damping d;
  for (auto *ifix : lmp->modify->get_fix_list()) {
    if (!ifix->time_integrate) continue;
    int dim = 0;
    auto *alpha = (double *) ifix->extract(Damping::DAMPING_KEY, dim);
    if (alpha && *alpha > 0.0) d.groups.emplace_back(ifix->groupbit, *alpha);
  }
  return d;
}
