#pragma once
// Outputs of `run --out` and `bed --out` never silently replace a file: an existing --out is
// refused unless --force is given, and a campaign store is never replaced (not even with
// --force: a single task or a bed is no substitute for a campaign's results). An existing
// single-task store or bed file replaced with --force is locked for the replacement, so that
// no other writer is in the middle of it.
#include <string>

#include "store/store_lock.hpp"

namespace rodperc::cli {

// InputError as above; `flag` names the option ("--out"), `cmd` the command. The returned lock
// (not held when `out` does not exist) lives until the output has been renamed into place.
store::StoreLock guard_output(const std::string& out, bool force, const std::string& cmd,
                              const std::string& flag = "--out");

}  // namespace rodperc::cli
