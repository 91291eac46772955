/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   Geometry of rigid walls (stateless, header-only): the distance of a sphere centre to a
   plane or to the inside of a cylinder and the unit normal from the wall to the centre.
   Used by fix wall/clump (fix_wall_clump.cpp, doc/fix_wall_clump.rst).
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_WALL_H
#define LMP_DEMSPH_WALL_H

#include <cmath>

namespace LAMMPS_NS {
namespace DEMSPH {

  enum WallStyle { WALL_XPLANE = 0, WALL_YPLANE = 1, WALL_ZPLANE = 2, WALL_ZCYLINDER = 3 };

  struct WallGeometry {
    int style;    // WallStyle
    int side;     // planes: 0 = lo wall (grains on its + side), 1 = hi wall (grains below it)
    double pos;   // planes: the coordinate of the plane; zcylinder: its radius
    double xc, yc;    // zcylinder: the axis (parallel to z through (xc, yc))
  };

  // distance d of point c from the wall, positive on the grains' side (a sphere of radius R
  // overlaps the wall by R - d when d < R), and the unit normal n from the wall to c.
  // A point on the cylinder axis gets n = -x (any direction is a normal there).
  inline double wall_distance(const WallGeometry &w, const double c[3], double n[3])
  {
    if (w.style == WALL_ZCYLINDER) {
      const double dx = c[0] - w.xc, dy = c[1] - w.yc;
      const double rr = std::sqrt(dx * dx + dy * dy);
      n[2] = 0.0;
      if (rr > 0.0) {
        n[0] = -dx / rr;
        n[1] = -dy / rr;
      } else {
        n[0] = -1.0;
        n[1] = 0.0;
      }
      return w.pos - rr;
    }
    const int dim = w.style;
    n[0] = n[1] = n[2] = 0.0;
    n[dim] = w.side ? -1.0 : 1.0;
    return w.side ? w.pos - c[dim] : c[dim] - w.pos;
  }

  // distance of a body's bounding sphere centre from the wall (the same as wall_distance
  // without the normal), for the quick rejection of bodies far from the wall
  inline double wall_gap(const WallGeometry &w, const double c[3])
  {
    double n[3];
    return wall_distance(w, c, n);
  }

  // what fix wall/clump shares through extract(WallState::EXTRACT_KEY) (read-only for the
  // reader): per wall (0, 1) its geometry, the rate of its coordinate (dR/dt for the
  // cylinder), and the normal force of the grains on it with the contacts of the last force
  // evaluation (step stamp)
  struct WallState {
    int nwall = 0;
    WallGeometry wall[2];
    double rate[2] = {0.0, 0.0};
    double fn[2] = {0.0, 0.0};
    int ncontacts[2] = {0, 0};
    long long stamp = -1;
    static constexpr const char *EXTRACT_KEY = "demsph:wall";
  };

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
