#pragma once
// What every fuzz target counts as a finding: a reader refuses bad input with InputError and
// nothing else. Any other exception is reported with its type and message and turned into an
// abort, so that libFuzzer saves the input as a crash (an escaping exception would also end
// in std::terminate, but without saying which one it was).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include "core/error.hpp"

namespace rodperc::fuzz {

// Aborts with a message: a broken invariant of a reader that accepted the input.
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// Runs read(); true when it returned, false when it refused the input with InputError.
template <class Read>
bool accepts(Read&& read) {
  try {
    read();
    return true;
  } catch (const InputError&) {
    return false;
  } catch (const std::exception& e) {
    finding(std::string("exception ") + typeid(e).name() +
            " (not InputError) escaped: " + e.what());
  } catch (...) {
    finding("an exception that is not a std::exception escaped");
  }
}

}  // namespace rodperc::fuzz
