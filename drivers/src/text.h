#pragma once
// Numbers in the drivers' fault messages, one way each.
#include <cstdio>
#include <string>

namespace gantry::drivers {

// Fixed decimals: positions, exposures ("12.5000", "5.000").
inline std::string fixed(double v, int decimals) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}
// Shortest form: bounds and timeouts ("1e+07", "0.2").
inline std::string shortest(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace gantry::drivers
