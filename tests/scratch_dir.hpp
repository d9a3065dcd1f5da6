#pragma once
// A per-process scratch directory for tests that write files, removed when the test ends.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace rodperc::testing {

// `tag` names the test program ("store", "index"): /tmp/rodperc_test_<tag>_<pid>/<name>.
inline std::filesystem::path scratch_in(const std::string& tag, const std::string& name) {
  namespace fs = std::filesystem;
  static const fs::path dir = [&] {
    fs::path d =
        fs::temp_directory_path() / ("rodperc_test_" + tag + "_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  static const struct Cleanup {
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup;
  return dir / name;
}

}  // namespace rodperc::testing
