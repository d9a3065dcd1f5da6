#include "store/hdf5_output.hpp"

#include "store/h5.hpp"
#include "store/layout.hpp"

namespace rodperc::store {

namespace {

OutputRequest with_store_rule(OutputRequest r) {
  r.hdf5_refusal = hdf5_output_refusal;
  return r;
}

}  // namespace

std::string hdf5_output_refusal(const std::string& path) {
  h5::init();
  h5::Hid fapl = h5::file_access(false, MPI_COMM_SELF, path);
  h5::Hid f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl));
  if (!f.valid())
    return "is an HDF5 file rodperc cannot open (a damaged store?): never replaced, not even "
           "with --force (move it away yourself)";
  std::string format, kind;
  std::int64_t version = -1;
  try {
    if (h5::has_attr(f, "format")) format = h5::attr_string(f, "format", path);
    if (h5::has_attr(f, "kind")) kind = h5::attr_string(f, "kind", path);
    if (h5::has_attr(f, "format_version")) version = h5::attr_int(f, "format_version", path);
  } catch (const std::exception&) {
    return "";  // attributes of another type: a foreign file, not a store
  }
  // Every format version of a store carries "format"; only a single task's store says "task".
  if (format == kStoreFormat && kind != "task")
    return "is a campaign store (format version " + std::to_string(version) +
           "): never replaced, not even with --force (choose another path)";
  return "";
}

Hdf5Output::Hdf5Output(OutputRequest request)
    : command_(request.command), file_(with_store_rule(std::move(request))) {
  if (file_.replaces_existing())
    lock_ = StoreLock::acquire(file_.final_path(), command_ + " --force");
}

}  // namespace rodperc::store
