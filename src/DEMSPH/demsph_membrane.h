/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   The membrane's laws (stateless, header-only, unit-tested in tests/cpp) and the shared
   membrane state.

   Grid: node (row, col) is the atom with tag first + row * ncol + col, row 0 at the bottom
   end, col counterclockwise about the axis (outward normals).  With the left, right,
   lower and upper neighbours of a node (an end row uses the node itself for the missing
   one):
     t_theta = x_right - x_left,  t_z = x_up - x_down,  N = t_theta x t_z
     n = N / |N|                   outward normal (e_theta x e_z = e_r)
     A = |N| / 4                   tributary area (half a cell at the end rows)
     A_in = A (r - r_m) / r        its share of the inner face (r: distance from the axis)
     F = k (|d| - l0) d / |d|      spring from the node to a neighbour at d
   Volume: the membrane centre surface (two triangles per cell) closed by the end planes
   (fans about the axis point), V_c = 1/6 sum a.(b x c); the specimen (inner face) volume
   is V = V_c - r_m A_lateral.  Used by fix membrane (fix_membrane.cpp) and read through
   MembraneState by compute triaxial; the formulas of the retired fix membrane/wall.
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_MEMBRANE_H
#define LMP_DEMSPH_MEMBRANE_H

#include <cmath>
#include <vector>

namespace LAMMPS_NS {
namespace DEMSPH {

  // unnormalised grid normal N (4 A long) and the ring tangent t_theta; returns |N|
  inline double membrane_normal(const double *xl, const double *xr, const double *xd,
                                const double *xu, double tt[3], double n[3])
  {
    const double tz[3] = {xu[0] - xd[0], xu[1] - xd[1], xu[2] - xd[2]};
    for (int d = 0; d < 3; d++) tt[d] = xr[d] - xl[d];
    n[0] = tt[1] * tz[2] - tt[2] * tz[1];
    n[1] = tt[2] * tz[0] - tt[0] * tz[2];
    n[2] = tt[0] * tz[1] - tt[1] * tz[0];
    return std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }

  // the tributary area |N| / 4 of a node
  // orthonormal frame of a grid node from its left, right, lower and upper neighbours:
  // e[0] the outward normal (membrane_normal), e[1] along the ring, e[2] = e[0] x e[1];
  // false for a degenerate node
  inline bool membrane_frame(const double *xl, const double *xr, const double *xd,
                             const double *xu, double e[3][3])
  {
    double tt[3], n[3];
    const double nn = membrane_normal(xl, xr, xd, xu, tt, n);
    const double lt = std::sqrt(tt[0] * tt[0] + tt[1] * tt[1] + tt[2] * tt[2]);
    if (nn <= 0.0 || lt <= 0.0) return false;
    for (int d = 0; d < 3; d++) {
      e[0][d] = n[d] / nn;
      e[1][d] = tt[d] / lt;    // n is normal to tt: e_t is a unit vector normal to e_n
    }
    e[2][0] = e[0][1] * e[1][2] - e[0][2] * e[1][1];
    e[2][1] = e[0][2] * e[1][0] - e[0][0] * e[1][2];
    e[2][2] = e[0][0] * e[1][1] - e[0][1] * e[1][0];
    return true;
  }

  inline double membrane_area(double nlen) { return 0.25 * nlen; }

  // the inner-face fraction (r - r_m) / r of a node at distance r from the axis
  inline double membrane_inner_fraction(double r, double rm) { return (r > rm) ? (r - rm) / r : 0.0; }

  // spring between xi and xj of stiffness k and rest length l0: adds the force on i to f
  inline void membrane_spring(const double *xi, const double *xj, double k, double l0, double f[3])
  {
    const double d[3] = {xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]};
    const double L = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (L <= 0.0) return;
    const double s = k * (L - l0) / L;
    f[0] += s * d[0];
    f[1] += s * d[1];
    f[2] += s * d[2];
  }

  // triangle (a, b, c): adds a.(b x c) / 6 to vol and its area to area; returns the signed
  // area of its projection on the xy plane.  Coordinates by value: the grid loops of fix
  // membrane call it per column and stay vectorised.
  inline double membrane_triangle_xyz(double ax, double ay, double az, double bx, double by, double bz,
                                      double cx, double cy, double cz, double &vol, double &area)
  {
    const double ux = bx - ax, uy = by - ay, uz = bz - az, wx = cx - ax, wy = cy - ay, wz = cz - az;
    const double nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx;
    area += 0.5 * std::sqrt(nx * nx + ny * ny + nz * nz);
    vol += (ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)) / 6.0;
    return 0.5 * nz;
  }
  inline double membrane_triangle(const double *a, const double *b, const double *c, double &vol,
                                  double &area)
  {
    return membrane_triangle_xyz(a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2], vol, area);
  }

  // contribution of the cell owned by node p = (r, c) (corners p, right pr, upper-right pd,
  // upper pu) to the volume and lateral area
  inline void membrane_cell(const double *p, const double *pr, const double *pd, const double *pu,
                            double &vol, double &area)
  {
    membrane_triangle(p, pr, pd, vol, area);
    membrane_triangle(p, pd, pu, vol, area);
  }

  // the closing fans of the end planes: bottom (ref = axis point in the bottom plane) and
  // top; the bottom fan is oriented downwards, the top one upwards.  Returns the signed
  // projected area of the top fan triangle (its cross-section share)
  inline double membrane_bottom_fan(const double *ref, const double *p, const double *pr, double &vol)
  {
    double dummy = 0.0;
    return membrane_triangle(ref, pr, p, vol, dummy);
  }
  inline double membrane_top_fan(const double *ref, const double *p, const double *pr, double &vol)
  {
    double dummy = 0.0;
    return membrane_triangle(ref, p, pr, vol, dummy);
  }

  // ring rest length (mean spacing of the row) and axial rest length ((1 - tension) times
  // the mean distance of two rows) from the sums over the ncol columns
  inline double membrane_ring_spacing(double sum, int ncol) { return sum / ncol; }
  inline double membrane_axial_rest(double sum, int ncol, double tension)
  {
    return (1.0 - tension) * sum / ncol;
  }

  /* backstop of a grain sphere (centre p, radius R) against one triangle (a, b, c) of the
     membrane's centre surface (node centres; the triangle's normal (b - a) x (c - a) points
     outward), membrane particle radius rm: with the signed distance s = (p - a).n of the
     centre (s < 0: inside) and its projection inside the triangle, the sphere reaches
     beyond the membrane's outer face when delta = s + R - rm > 0.  Only while the centre is
     still inside (s < 0): a grain whose centre is through has escaped and is left alone.
     Returns delta (> 0: held), the unit outward normal n and the barycentric weights lam of
     the projection (which share the reaction over the three nodes); 0 otherwise. */
  inline double membrane_backstop(const double *p, double R, double rm, const double *a,
                                  const double *b, const double *c, double n[3], double lam[3])
  {
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double m[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                   e1[0] * e2[1] - e1[1] * e2[0]};
    const double mm = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    if (!(mm > 0.0)) return 0.0;
    for (int d = 0; d < 3; d++) n[d] = m[d] / mm;
    const double w[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    const double s = w[0] * n[0] + w[1] * n[1] + w[2] * n[2];
    const double delta = s + R - rm;
    if (!(s < 0.0) || !(delta > 0.0)) return 0.0;
    // barycentric coordinates of the projection q = p - s n (Cramer on the edge Gram matrix)
    const double q[3] = {w[0] - s * n[0], w[1] - s * n[1], w[2] - s * n[2]};
    const double d11 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2];
    const double d12 = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2];
    const double d22 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
    const double q1 = q[0] * e1[0] + q[1] * e1[1] + q[2] * e1[2];
    const double q2 = q[0] * e2[0] + q[1] * e2[1] + q[2] * e2[2];
    const double det = d11 * d22 - d12 * d12;
    if (!(det > 0.0)) return 0.0;
    const double u = (q1 * d22 - q2 * d12) / det, v = (q2 * d11 - q1 * d12) / det;
    if (u < 0.0 || v < 0.0 || u + v > 1.0) return 0.0;
    lam[0] = 1.0 - u - v;
    lam[1] = u;
    lam[2] = v;
    return delta;
  }

  /* does the ray p + t d (t > 0) cross the triangle (a, b, c)?  (Moller & Trumbore 1997)
     Used by compute triaxial's escape test: a point is inside the closed membrane surface
     when a ray from it crosses the surface an odd number of times. */
  inline bool membrane_ray_crosses(const double *p, const double *d, const double *a,
                                   const double *b, const double *c)
  {
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double h[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2],
                         d[0] * e2[1] - d[1] * e2[0]};
    const double det = e1[0] * h[0] + e1[1] * h[1] + e1[2] * h[2];
    if (std::fabs(det) < 1.0e-300) return false;    // the ray is parallel to the triangle
    const double inv = 1.0 / det;
    const double sv[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    const double u = inv * (sv[0] * h[0] + sv[1] * h[1] + sv[2] * h[2]);
    if (u < 0.0 || u > 1.0) return false;
    const double q[3] = {sv[1] * e1[2] - sv[2] * e1[1], sv[2] * e1[0] - sv[0] * e1[2],
                         sv[0] * e1[1] - sv[1] * e1[0]};
    const double v = inv * (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]);
    if (v < 0.0 || u + v > 1.0) return false;
    const double t = inv * (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]);
    return t > 0.0;
  }

  /* the membrane state owned by fix membrane, read by other styles through
     extract(MembraneState::EXTRACT_KEY) (never written by them).  Per-node data in grid
     order (slot()), for the nodes owned by this rank. */
  struct MembraneState {
    int nrow = 0, ncol = 0;
    long long first = 0;       // tag of node (0, 0)
    double xc = 0.0, yc = 0.0;    // axis (parallel to z)
    double rm = 0.0;            // particle radius of the membrane
    int groupbit = 0;           // the membrane's group
    std::vector<double> ring;     // mean ring spacing of each row
    std::vector<double> axial;    // mean distance of rows r and r + 1
    std::vector<double> rrow;     // mean distance of the row's nodes from the axis
    std::vector<double> zrow;     // mean z of each row
    std::vector<double> arow;     // area enclosed by the row polygon (node centres)
    std::vector<double> xrow, yrow;    // centroid of the row polygon
    std::vector<double> th0;      // angle about the axis of the row's column 0
    // per node, in grid order: slot(tag) = row width + col + 1; valid for the nodes this
    // rank owns (of the step of stamp)
    int width = 0;              // ncol + 2
    const double *avec[3] = {nullptr, nullptr, nullptr};    // area vector A n = N / 4
    const double *inner = nullptr;    // inner-face fraction (r - r_m) / r: A_in = A inner
    int row_of(long long tag) const { return (int) ((tag - first) / ncol); }
    int slot(long long tag) const
    {
      const long long k = tag - first;
      return (int) (k / ncol) * width + (int) (k % ncol) + 1;
    }
    double zbot = 0.0, ztop = 0.0;    // the end planes
    double volume = 0.0;        // specimen volume enclosed by the inner face and the end planes
    double height = 0.0;        // ztop - zbot
    double lateral = 0.0;       // lateral area of the centre surface
    double top_area = 0.0;      // cross-section of the top row polygon
    double area_radial = 0.0;     // sum over rows 1 .. nrow-2 of A_in n.e_r (projected inner area)
    double area_radial_mid = 0.0; // the same over the middle half of the rows
    double pressure = 0.0;      // the follower pressure of this step
    long long stamp = -1;       // time step the geometry belongs to
    // backstop (fix membrane backstop): F.e_r of its forces on the nodes, this rank's part,
    // over rows 1 .. nrow-2 and over the middle half of the rows (as RadialTally), and the
    // step they belong to (read by compute triaxial with the contact forces)
    double backstop_radial[2] = {0.0, 0.0};
    long long backstop_stamp = -1;
    static constexpr const char *EXTRACT_KEY = "demsph:membrane";
  };

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
