#pragma once
// Error types. The CLI maps InputError to exit code 2 (usage / bad input) and every other
// std::exception to exit code 1 (runtime failure). Messages name the input and the valid range.
#include <stdexcept>
#include <string>

namespace rodperc {

struct InputError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct RuntimeFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace rodperc
