#pragma once
// Errors raised by the reflectance core.
//
// InputError: the caller's input is wrong (a file, a field, a value out of bounds); the message names
// the file or field, the value and the limit. Command-line tools map it to exit code 2.
// Anything else derived from std::exception is an internal or environment failure (exit code 1).
// Programmer errors (broken preconditions) abort through assert-like checks instead.
#include <stdexcept>
#include <string>

namespace brdf {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A long computation given a cancel callback stopped because it returned true (an abort, an e-stop,
// a shutdown): nothing is wrong with the input, and nothing of the computation is kept.
class Cancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws Cancelled naming `what` when `cancelled` is set and returns true.
template <class F>
void throw_if_cancelled(const F& cancelled, const char* what) {
  if (cancelled && cancelled()) throw Cancelled(std::string(what) + ": cancelled");
}

}  // namespace brdf
