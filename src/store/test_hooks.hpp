#pragma once
// Test-only fault injection at the store's write boundaries, driven by environment variables
// (unset in normal use: one getenv per process, then a counter):
//   RODPERC_TEST_ABORT_BEFORE_WRITE=k  SIGKILL this process just before its k-th hyperslab write
//   RODPERC_TEST_FAIL_WRITE=k          make the k-th hyperslab write fail as ENOSPC would
// "Hyperslab writes" are every independent write after creation: a task's slices, its
// completion record, attempts, a bed. The crash and full-disk tests use them
// (tests/py/test_store_limits.py, test_campaign_crash.py) to hit exact points that random kills
// rarely reach.
#include <string>

namespace rodperc::store::test_hooks {

// Called before each hyperslab write of `file`; may not return (kill) or throw H5Error.
void before_write(const std::string& file);

}  // namespace rodperc::store::test_hooks
