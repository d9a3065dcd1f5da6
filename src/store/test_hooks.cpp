#include "store/test_hooks.hpp"

#include <signal.h>
#include <unistd.h>

#include <cstdlib>

#include "store/h5.hpp"

namespace rodperc::store::test_hooks {

namespace {
long env_long(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : 0;
}
}  // namespace

void before_write(const std::string& file) {
  static const long abort_at = env_long("RODPERC_TEST_ABORT_BEFORE_WRITE");
  static const long fail_at = env_long("RODPERC_TEST_FAIL_WRITE");
  if (abort_at <= 0 && fail_at <= 0) return;
  static long count = 0;
  ++count;
  if (count == abort_at) ::kill(::getpid(), SIGKILL);
  if (fail_at > 0 && count >= fail_at)
    throw h5::H5Error("HDF5: H5Dwrite failed for '" + file +
                      "': No space left on device (RODPERC_TEST_FAIL_WRITE)");
}

}  // namespace rodperc::store::test_hooks
