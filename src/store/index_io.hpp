#pragma once
// The /index group of a store (docs/index.md): serial HDF5 access, after a campaign.
//
// write_index() takes the store's writer lock (store_lock.hpp: refused while a sweep, a resume
// or another index holds it), reserves the disk space the new index needs past the end of the
// file (a full disk or `ulimit -f` refuses before anything is written), then opens the store
// read-write with the POSIX driver and touches nothing but /index: it writes the new tables
// into /index.tmp (removing a leftover of an interrupted run first), then removes the old
// /index and renames /index.tmp to /index. An interruption before the rename leaves the
// previous index in place; the task data are never written. write_index_file() writes the
// same /index group into a file of its own (`rodperc index --out`), leaving the store
// untouched: the way to index a store a sweep is writing. HDF5 does not reuse the space of a
// removed group, so every rewrite leaves the size of the previous index unused in the file
// (`h5repack` reclaims it).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/output_file.hpp"
#include "core/table.hpp"

namespace rodperc::store {

struct IndexAttributes {
  std::map<std::string, std::string> text;  // string attributes of /index
  std::map<std::string, double> numbers;    // f64 attributes of /index
};

// What /index records besides its tables (attributes written before IndexAttributes): the
// index version and the counts of the build (index::StoreIndex has them).
struct IndexSummary {
  int index_version = 0;
  std::int64_t tasks_used = 0, tasks_excluded = 0, unfitted = 0;
  double R_p = 0;
};

// Replaces /index of the store at `path`. InputError when the file is not a rodperc store;
// RuntimeFailure (H5Error) when it cannot be written or another process holds the lock.
void write_index(const std::string& path, const std::vector<Table>& tables,
                 const IndexSummary& summary, const IndexAttributes& attrs = {});

// The same /index group into a new file `out` (format "rodperc-index-file", attribute "store"),
// through the output gate (hdf5_output.hpp: never onto a campaign store or the store itself);
// the store is only read.
void write_index_file(const OutputRequest& out, const std::string& store_path,
                      const std::vector<Table>& tables, const IndexSummary& summary,
                      const IndexAttributes& attrs = {});

// True when the store has a complete /index.
bool has_index(const std::string& path);

// The tables of /index (InputError when there is none), in the order they were written.
std::vector<Table> read_index(const std::string& path);
// A string or number attribute of /index ("" / NaN when absent).
std::string index_attr_string(const std::string& path, const std::string& name);
double index_attr_number(const std::string& path, const std::string& name);

}  // namespace rodperc::store
