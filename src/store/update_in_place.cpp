#include "store/update_in_place.hpp"

#include <unistd.h>

#include <filesystem>

#include "store/space.hpp"
#include "store/store_lock.hpp"

namespace rodperc::store {

void update_in_place(const std::string& path, const std::string& command, std::uint64_t need_bytes,
                     const std::function<void()>& check, const std::function<void()>& write) {
  StoreLock lock = StoreLock::acquire(path, command);
  check();
  const std::string what = "rodperc " + command + " of '" + path + "'";
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  require_space(path, need_bytes, size + need_bytes, what);
  reserve_past_end(path, need_bytes, what);
  write();
  // A truncate to the same size drops the allocation past the end that the change did not
  // use; best effort.
  const std::uint64_t now = std::filesystem::file_size(path, ec);
  if (!ec) (void)::truncate(path.c_str(), static_cast<off_t>(now));
}

}  // namespace rodperc::store
