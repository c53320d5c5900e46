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

}  // namespace brdf
