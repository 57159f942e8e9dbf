#pragma once
// Errors that reach the user as one line: the CLI prints what() and exits non-zero.
#include <stdexcept>
#include <string>

namespace pebbledem {

// Bad input: a file, line or key the user can fix. The message names where and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A simulation that cannot go on (non-finite state, a pebble through a wall, ...).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace pebbledem
