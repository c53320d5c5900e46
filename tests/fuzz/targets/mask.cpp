// MASK.bin: the fuzzer's bytes repeated to the mask's size too, so that the per-byte check is reached.
#include <algorithm>
#include <cstring>

#include "base/error.h"
#include "brdf/dirs_file.h"
#include "brdf/merl_grid.h"
#include "fuzz_target.h"

FUZZ_TARGET(mask) {
  try {
    brdf::parse_mask(fuzz_bytes(data, size), "fuzz.bin");
  } catch (const brdf::InputError&) {
  }
  if (size == 0) return 0;
  std::string full(brdf::merl::kCells, '\0');
  const std::size_t n = std::min(size, full.size());
  for (std::size_t i = 0; i < n; ++i) full[i] = static_cast<char>(data[i] & 1);
  for (std::size_t done = n; done < full.size(); done *= 2)
    std::memcpy(&full[done], full.data(), std::min(done, full.size() - done));
  if (size > 1) full[data[0] * 5683 % full.size()] = static_cast<char>(data[1]);
  try {
    brdf::parse_mask(full, "fuzz.bin");
  } catch (const brdf::InputError&) {
  }
  return 0;
}
