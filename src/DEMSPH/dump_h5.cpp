/* ----------------------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   dump h5 (see doc/dump_h5.rst)

   The per-atom columns are those of dump custom: this style derives from DumpCustom and
   replaces only the output.  Each snapshot: the rows are sorted by atom ID with the sort of
   class Dump (after it each rank holds a contiguous, ascending range of IDs), each rank's
   offset is the sum of the row counts of the lower ranks, and every column is written as
   one 1-D dataset by a collective H5Dwrite (MPI-IO driver).  The file is opened for the
   snapshot and closed after it, so a killed run loses at most the snapshot being written.

   Layout: root attribute format = "demsph-h5 1"; group /snapshots/<step, 12 digits> with
   attributes step (int64), time (float64), natoms (int64), boxlo, boxhi (float64[3]);
   in it one dataset per column, named as the keyword of the dump command, int64 for
   integer columns (id, type, mol, proc, i_name), float64 otherwise.
------------------------------------------------------------------------- */

#include "dump_h5.h"

#include "domain.h"
#include "error.h"
#include "input.h"
#include "memory.h"
#include "update.h"
#include "variable.h"

#include <hdf5.h>

#include <cstdint>
#include <cstring>
#include <set>
#include <unistd.h>

using namespace LAMMPS_NS;

static_assert(sizeof(hid_t) <= sizeof(long), "hid_t must fit in a long");

namespace {
// a scalar or 1-D attribute of a native type
void put_attr(hid_t obj, const char *name, hid_t type, const void *data, hsize_t n = 0)
{
  hid_t space = n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, type, data);
  H5Aclose(a);
  H5Sclose(space);
}

// the format string attribute (variable-length UTF-8: h5py returns a str)
void put_string_attr(hid_t obj, const char *name, const char *value)
{
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, type, &value);
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
}

// the format attribute of an open file, "" if it has none
std::string get_format(hid_t file)
{
  std::string out;
  if (H5Aexists(file, "format") <= 0) return out;
  hid_t a = H5Aopen(file, "format", H5P_DEFAULT);
  hid_t ftype = H5Aget_type(a);
  if (H5Tget_class(ftype) == H5T_STRING) {
    if (H5Tis_variable_str(ftype) > 0) {
      hid_t mtype = H5Tcopy(ftype);    // same size and character set
      char *s = nullptr;
      if (H5Aread(a, mtype, &s) >= 0 && s) {
        out = s;
        H5free_memory(s);
      }
      H5Tclose(mtype);
    } else {
      const size_t n = H5Tget_size(ftype);
      std::string s(n, '\0');
      hid_t mtype = H5Tcopy(ftype);
      if (H5Aread(a, mtype, &s[0]) >= 0) out = s.c_str();
      H5Tclose(mtype);
    }
  }
  H5Tclose(ftype);
  H5Aclose(a);
  return out;
}
}    // namespace

/* ---------------------------------------------------------------------- */

DumpH5::DumpH5(LAMMPS *lmp, int narg, char **arg) : DumpCustom(lmp, narg, arg)
{
  colbuf = nullptr;
  maxcol = 0;

  if (!utils::strmatch(filename, "\\.h5$"))
    error->all(FLERR, "Dump h5 file name {} must end in .h5", filename);
  if (strchr(filename, '%') || strchr(filename, '*'))
    error->all(FLERR, "Dump h5 file name {} must not contain % or *: all ranks and all "
               "snapshots go into one file", filename);

  // rows are always sorted by atom ID (the sort of class Dump); no text buffering
  sort_flag = 1;
  sortcol = 0;
  buffer_allow = 0;
  buffer_flag = 0;

  // dataset names: the keywords as written (after wildcard expansion)
  names = utils::split_words(columns_default);
  if ((int) names.size() != size_one)
    error->all(FLERR, "Dump h5: {} column names for {} columns", names.size(), size_one);
  std::set<std::string> seen;
  for (int i = 0; i < size_one; i++) {
    if (vtype[i] == Dump::STRING || vtype[i] == Dump::STRING2)
      error->all(FLERR, "Dump h5 does not write string keyword {}: use type", names[i]);
    if (!seen.insert(names[i]).second)
      error->all(FLERR, "Dump h5 keyword {} is given twice (one dataset per keyword)", names[i]);
    isint.push_back((vtype[i] == Dump::INT || vtype[i] == Dump::BIGINT) ? 1 : 0);
  }
  if (!has_id && me == 0)
    error->warning(FLERR, "Dump h5 {} has no id column: rows are sorted by atom ID, but the "
                   "file does not say which atom a row is", id);
}

/* ---------------------------------------------------------------------- */

DumpH5::~DumpH5()
{
  memory->destroy(colbuf);
}

/* ---------------------------------------------------------------------- */

void DumpH5::init_style()
{
  if (!sort_flag || sortcol != 0)
    error->all(FLERR, "Dump h5 {} always sorts its rows by atom ID: dump_modify sort other "
               "than id is not supported", id);
  if (pbcflag) error->all(FLERR, "Dump h5 {} does not support dump_modify pbc yes", id);
  if (domain->triclinic)
    error->all(FLERR, "Dump h5 {} supports orthogonal boxes only", id);
  DumpCustom::init_style();    // columns, computes, fixes, variables; calls openfile()
}

/* ----------------------------------------------------------------------
   open (create = truncate or make) the file with the MPI-IO driver; collective
------------------------------------------------------------------------- */

long DumpH5::open_file(bool create)
{
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_mpio(fapl, world, MPI_INFO_NULL);
  H5Pset_all_coll_metadata_ops(fapl, true);
  H5Pset_coll_metadata_write(fapl, true);
  hid_t file;
  H5E_BEGIN_TRY
  {
    if (create)
      file = H5Fcreate(filename, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    else
      file = H5Fopen(filename, H5F_ACC_RDWR, fapl);
  }
  H5E_END_TRY;
  H5Pclose(fapl);
  if (file < 0)
    error->all(FLERR, "Dump h5 {} cannot {} file {}", id, create ? "create" : "open",
               filename);
  return (long) file;
}

/* ----------------------------------------------------------------------
   once, at the first init: a new file (truncate), or with dump_modify append yes an
   existing dump h5 file to add snapshots to
------------------------------------------------------------------------- */

void DumpH5::openfile()
{
  if (singlefile_opened) return;
  singlefile_opened = 1;
  fp = nullptr;

  int exists = 0;
  if (me == 0) exists = (access(filename, F_OK) == 0) ? 1 : 0;
  MPI_Bcast(&exists, 1, MPI_INT, 0, world);

  if (append_flag && exists) {
    int ishdf5 = 0;
    if (me == 0) {
      H5E_BEGIN_TRY { ishdf5 = (H5Fis_hdf5(filename) > 0) ? 1 : 0; }
      H5E_END_TRY;
    }
    MPI_Bcast(&ishdf5, 1, MPI_INT, 0, world);
    if (!ishdf5)
      error->all(FLERR, "Dump h5 {}: file {} to append to is not a dump h5 file (not HDF5)", id,
                 filename);
    hid_t file = (hid_t) open_file(false);
    const std::string fmt = get_format(file);
    if (fmt != FORMAT) {
      H5Fclose(file);
      error->all(FLERR, "Dump h5 {}: file {} to append to is not a dump h5 file (format "
                 "attribute '{}', expected '{}')", id, filename, fmt, FORMAT);
    }
    if (H5Lexists(file, "snapshots", H5P_DEFAULT) <= 0) {
      hid_t g = H5Gcreate2(file, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Gclose(g);
    }
    H5Fclose(file);
    return;
  }
  hid_t file = (hid_t) open_file(true);
  put_string_attr(file, "format", FORMAT);
  hid_t g = H5Gcreate2(file, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Gclose(g);
  H5Fflush(file, H5F_SCOPE_GLOBAL);
  H5Fclose(file);
}

/* ----------------------------------------------------------------------
   one snapshot: select, pack and sort the rows as dump custom does, then write
------------------------------------------------------------------------- */

void DumpH5::write()
{
  boxxlo = domain->boxlo[0];
  boxxhi = domain->boxhi[0];
  boxylo = domain->boxlo[1];
  boxyhi = domain->boxhi[1];
  boxzlo = domain->boxlo[2];
  boxzhi = domain->boxhi[2];

  nme = count();    // invokes the computes, applies region / thresholds

  if (delay_flag && update->ntimestep < delaystep) return;
  if (skipflag) {
    double value = input->variable->compute_equal(skipindex);
    if (value != 0.0) return;
  }

  bigint bnme = nme;
  MPI_Allreduce(&bnme, &ntotal, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  int nmax;
  MPI_Allreduce(&nme, &nmax, 1, MPI_INT, MPI_MAX, world);
  if ((bigint) nmax * size_one > MAXSMALLINT) error->all(FLERR, "Too much per-proc info for dump");
  if (nmax * size_one > maxbuf) {
    maxbuf = nmax * size_one;
    memory->destroy(buf);
    memory->create(buf, maxbuf, "dump:buf");
  }
  if (nmax > maxids) {
    maxids = nmax;
    memory->destroy(ids);
    memory->create(ids, maxids, "dump:ids");
  }

  if (ntotal > 1) {
    pack(ids);
    sort();    // nme changes: rank r now holds the r-th ascending block of IDs
  } else
    pack(nullptr);

  write_snapshot();
}

/* ----------------------------------------------------------------------
   open the file, add the snapshot group with its attributes and one dataset per column,
   write my rows at my offset (collective), flush, close
------------------------------------------------------------------------- */

void DumpH5::write_snapshot()
{
  // my first row in the snapshot: the rows of the lower ranks come first
  bigint mine = nme, offset = 0;
  MPI_Exscan(&mine, &offset, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (me == 0) offset = 0;

  if (nme > maxcol) {
    maxcol = nme;
    memory->destroy(colbuf);
    memory->create(colbuf, maxcol, "dump:colbuf");
  }
  auto *ibuf = reinterpret_cast<int64_t *>(colbuf);    // same size as a double

  hid_t file = (hid_t) open_file(false);
  const std::string gname = fmt::format("snapshots/{:012d}", update->ntimestep);
  if (H5Lexists(file, "snapshots", H5P_DEFAULT) <= 0) {
    hid_t g = H5Gcreate2(file, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
  }
  if (H5Lexists(file, gname.c_str(), H5P_DEFAULT) > 0) {
    if (me == 0)
      error->warning(FLERR, "Dump h5 {}: replacing snapshot {} of step {} in {}", id, gname,
                     update->ntimestep, filename);
    H5Ldelete(file, gname.c_str(), H5P_DEFAULT);
  }
  hid_t grp = H5Gcreate2(file, gname.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (grp < 0) error->all(FLERR, "Dump h5 {}: cannot create group {} in {}", id, gname, filename);

  const int64_t step = update->ntimestep, natoms = ntotal;
  const double time = compute_time();
  const double lo[3] = {boxxlo, boxylo, boxzlo}, hi[3] = {boxxhi, boxyhi, boxzhi};
  put_attr(grp, "step", H5T_NATIVE_INT64, &step);
  put_attr(grp, "time", H5T_NATIVE_DOUBLE, &time);
  put_attr(grp, "natoms", H5T_NATIVE_INT64, &natoms);
  put_attr(grp, "boxlo", H5T_NATIVE_DOUBLE, lo, 3);
  put_attr(grp, "boxhi", H5T_NATIVE_DOUBLE, hi, 3);

  const hsize_t ntot = ntotal, count = nme, start = offset;
  hid_t fspace = H5Screate_simple(1, &ntot, nullptr);
  hid_t mspace = H5Screate_simple(1, &count, nullptr);
  if (nme > 0)
    H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &start, nullptr, &count, nullptr);
  else {
    H5Sselect_none(fspace);
    H5Sselect_none(mspace);
  }
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER);    // every element is written below
  hid_t dxpl = H5Pcreate(H5P_DATASET_XFER);
  H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE);

  int bad = 0;
  for (int k = 0; k < size_one; k++) {
    const hid_t ftype = isint[k] ? H5T_STD_I64LE : H5T_IEEE_F64LE;
    const hid_t mtype = isint[k] ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE;
    hid_t dset = H5Dcreate2(grp, names[k].c_str(), ftype, fspace, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (dset < 0) {
      bad = 1;
      break;
    }
    if (isint[k])
      for (int i = 0; i < nme; i++) ibuf[i] = static_cast<int64_t>(buf[i * size_one + k]);
    else
      for (int i = 0; i < nme; i++) colbuf[i] = buf[i * size_one + k];
    if (ntot > 0 && H5Dwrite(dset, mtype, mspace, fspace, dxpl, colbuf) < 0) bad = 1;
    H5Dclose(dset);
    if (bad) break;
  }
  H5Pclose(dxpl);
  H5Pclose(dcpl);
  H5Sclose(mspace);
  H5Sclose(fspace);
  H5Gclose(grp);
  H5Fflush(file, H5F_SCOPE_GLOBAL);
  const herr_t closed = H5Fclose(file);
  if (bad) error->all(FLERR, "Dump h5 {}: writing snapshot {} to {} failed", id, gname, filename);
  if (closed < 0) error->all(FLERR, "Dump h5 {}: closing {} failed", id, filename);
}

/* ---------------------------------------------------------------------- */

double DumpH5::memory_usage()
{
  return DumpCustom::memory_usage() + (double) maxcol * sizeof(double);
}
