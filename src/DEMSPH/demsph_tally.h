/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: sums that pair granular/clump tallies for its readers while it
   computes the contact forces (no second evaluation of the contacts).

   RadialTally: the radial components F.e_r of the forces of grains (group A) on the nodes
   of a membrane grid (group B; node (row, col) = tag first + row ncol + col, e_r the unit
   vector from the axis (xc, yc) to the node), summed over the nodes of rows 1 .. nrow-2
   and over the middle half of the rows.  Registered by compute triaxial (by its ID: a
   re-registration replaces the entry) through extract(RadialTallies::EXTRACT_KEY) of the
   pair; the pair fills sum[] and stamp every time it computes.  Each contact is counted
   once over all ranks (newton on: by the rank that computes the pair; newton off: by the
   owner of the node), so the global value is the MPI sum of sum[].
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_TALLY_H
#define LMP_DEMSPH_TALLY_H

#include "lmptype.h"

#include <cmath>
#include <string>
#include <vector>

namespace LAMMPS_NS {
namespace DEMSPH {

  struct RadialTally {
    std::string owner;    // ID of the reader
    int grainbit = 0, nodebit = 0;
    double xc = 0.0, yc = 0.0;
    long long first = 0;
    int nrow = 0, ncol = 0;
    double sum[2] = {0.0, 0.0};    // rows 1 .. nrow-2; middle half (4 row >= nrow, 4 row < 3 nrow)
    bigint stamp = -1;             // step of the sums
  };

  struct RadialTallies {
    std::vector<RadialTally> list;
    int anybit = 0;    // union of the node groups (quick test in the pair loop)
    static constexpr const char *EXTRACT_KEY = "demsph:radial_tally";

    // register (or replace) the tally of reader `owner`; returns its index
    int add(const RadialTally &t)
    {
      int k = 0;
      for (; k < (int) list.size(); k++)
        if (list[k].owner == t.owner) break;
      if (k == (int) list.size()) list.push_back(t);
      else list[k] = t;
      anybit = 0;
      for (auto &e : list) anybit |= e.nodebit;
      return k;
    }

    // the radial component of force fm on node m at xm (tag tm) into tally t
    static void add_force(RadialTally &t, const double *xm, long long tm, const double *fm)
    {
      const double rx = xm[0] - t.xc, ry = xm[1] - t.yc, rn = std::sqrt(rx * rx + ry * ry);
      if (rn <= 0.0) return;
      const int row = (int) ((tm - t.first) / t.ncol);
      const double fr = (fm[0] * rx + fm[1] * ry) / rn;
      if (row > 0 && row < t.nrow - 1) t.sum[0] += fr;
      if (4 * row >= t.nrow && 4 * row < 3 * t.nrow) t.sum[1] += fr;
    }
  };

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
