#include "cli/output_guard.hpp"

#include <filesystem>

#include "core/error.hpp"
#include "store/h5.hpp"
#include "store/store.hpp"

namespace rodperc::cli {

store::StoreLock guard_output(const std::string& out, bool force, const std::string& cmd,
                              const std::string& flag) {
  std::error_code ec;
  if (!std::filesystem::exists(out, ec)) return {};
  if (std::filesystem::is_directory(out, ec))
    throw InputError(cmd + ": " + flag + " " + out + " is a directory");
  std::string kind;
  if (h5::is_hdf5_file(out)) {
    try {
      store::StoreReader r(out);
      kind = r.info().kind;
    } catch (const std::exception&) {
      // Not a store (a bed file, another HDF5 file): an ordinary file for what follows.
    }
  }
  if (kind == "campaign")
    throw InputError(cmd + ": " + flag + " " + out + " is a campaign store: " + cmd +
                     " never replaces one, not even with --force (choose another " + flag + ")");
  if (!force)
    throw InputError(cmd + ": " + flag + " " + out +
                     " exists: pass --force to replace it, or choose another " + flag);
  return store::StoreLock::acquire(out, cmd + " --force");
}

}  // namespace rodperc::cli
