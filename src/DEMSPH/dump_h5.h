/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   dump h5: per-atom snapshots (the keywords of dump custom) written by all ranks into one
   HDF5 file with collective MPI-IO writes; the file is flushed and closed after every
   snapshot (doc/dump_h5.rst).  Built only with a parallel HDF5 (DEMSPH_HAVE_HDF5).
------------------------------------------------------------------------- */

#ifdef DUMP_CLASS
// clang-format off
DumpStyle(h5,DumpH5);
// clang-format on
#else

#ifndef LMP_DUMP_H5_H
#define LMP_DUMP_H5_H

#include "dump_custom.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class DumpH5 : public DumpCustom {
 public:
  DumpH5(class LAMMPS *, int, char **);
  ~DumpH5() override;
  void write() override;

  static constexpr const char *FORMAT = "demsph-h5 1";

 protected:
  std::vector<std::string> names;    // dataset name of each column (the keyword as written)
  std::vector<int> isint;            // 1: int64 dataset, 0: float64
  double *colbuf;                    // one column of my rows (contiguous)
  int maxcol;

  void init_style() override;
  void openfile() override;
  void write_header(bigint) override {}
  void write_data(int, double *) override {}
  double memory_usage() override;

  long open_file(bool create);    // hid_t of the opened file (collective)
  void write_snapshot();
};

}    // namespace LAMMPS_NS

#endif
#endif
