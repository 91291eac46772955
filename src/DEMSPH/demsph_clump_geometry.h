/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   One accessor of the clump geometry for every DEMSPH style.

   A grain is one LAMMPS atom: a single sphere, or a clump of two equal spheres whose
   centres sit at x +/- a e (e unit axis, a half centre distance).  e and a live in a
   per-atom array d2_NAME with 4 columns (fix property/atom d2_NAME 4 ghost yes); the
   atom's radius is the bounding radius R + a.

   Every style that needs the geometry owns a ClumpGeometry, parses its "property NAME"
   keyword with parse(), and calls init() from its own init: init() resolves the name over
   all DEMSPH styles of the run (a name given to one style is used by all; two different
   names are an error), finds the array and checks it.  "property none" says explicitly
   that every atom is a single sphere.  A style that needs the array and does not find it
   stops with an error naming the property.  The arithmetic (sphere centres, point
   velocity, solid volume) is in the inline ClumpView, so no style computes it itself.
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_CLUMP_GEOMETRY_H
#define LMP_DEMSPH_CLUMP_GEOMETRY_H

#include "demsph_clump.h"

#include <string>

namespace LAMMPS_NS {
class LAMMPS;
class Atom;
namespace DEMSPH {

  // the stateless arithmetic on one snapshot of the per-atom arrays (valid until the
  // arrays grow: take a new view in every compute/post_force)
  struct ClumpView {
    double **cl;        // d2_NAME (nullptr: all atoms are single spheres)
    double **x, **v, **omega;
    double *radius;

    // half centre distance a (0 for a single sphere)
    inline double half_length(int i) const { return cl ? cl[i][3] : 0.0; }
    // radius of each of the body's spheres
    inline double sphere_radius(int i) const { return radius[i] - half_length(i); }
    // number of spheres of the body (1 or 2)
    inline int nspheres(int i) const { return (cl && cl[i][3] > 0.0) ? 2 : 1; }
    // offset of sphere s (0: +a e, 1: -a e) from the body centre
    inline void offset(int i, int s, double *r) const
    {
      if (nspheres(i) == 1) {
        r[0] = r[1] = r[2] = 0.0;
        return;
      }
      const double sa = s ? -cl[i][3] : cl[i][3];
      r[0] = sa * cl[i][0];
      r[1] = sa * cl[i][1];
      r[2] = sa * cl[i][2];
    }
    // centre of sphere s
    inline void centre(int i, int s, double *c) const
    {
      offset(i, s, c);
      c[0] += x[i][0];
      c[1] += x[i][1];
      c[2] += x[i][2];
    }
    // velocity of the body's material point at offset r from its centre: v + omega x r
    inline void point_velocity(int i, const double *r, double *vp) const
    {
      const double *w = omega ? omega[i] : nullptr;
      vp[0] = v[i][0];
      vp[1] = v[i][1];
      vp[2] = v[i][2];
      if (!w) return;
      vp[0] += w[1] * r[2] - w[2] * r[1];
      vp[1] += w[2] * r[0] - w[0] * r[2];
      vp[2] += w[0] * r[1] - w[1] * r[0];
    }
    // solid volume of the body (union volume of a clump, sphere volume otherwise)
    inline double volume(int i) const { return grain_volume(radius[i], half_length(i)); }
  };

  class ClumpGeometry {
   public:
    explicit ClumpGeometry(const char *style_name) : style(style_name) {}

    // "property NAME" (NAME or d2_NAME; "none": every atom is a single sphere)
    void parse(const char *value);
    // resolve the name over all DEMSPH styles and find the array.  needed = the style
    // cannot work without clump data (error if the array is missing and the name is not
    // none); a found array must have 4 columns and ghost yes.  Call from init().
    void init(LAMMPS *lmp, bool needed);
    // settings() of pair styles: back to the default (name not given)
    void reset()
    {
      given = name = "clump";
      explicit_name = false;
      index = -1;
    }

    ClumpView view(Atom *atom) const;
    bool spheres_only() const { return index < 0; }
    const std::string &property() const { return name; }    // without "d2_"
    int array_index() const { return index; }
    bool is_explicit() const { return explicit_name; }
    const std::string &given_name() const { return given; }
    // restart files: the name as given and whether it was given
    void restore(const std::string &g, bool ex)
    {
      given = name = g;
      explicit_name = ex;
      index = -1;
    }
    const char *style_name() const { return style; }

    // extract() key under which every DEMSPH style returns its ClumpGeometry
    static constexpr const char *EXTRACT_KEY = "demsph:clump_geometry";

   private:
    const char *style;
    std::string given = "clump";    // as given by "property NAME" (or the default)
    std::string name = "clump";     // as resolved by init()
    bool explicit_name = false;
    int index = -1;
  };

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
