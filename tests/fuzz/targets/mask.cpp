// MASK.bin: the fuzzer's bytes repeated to the mask's size too, so that the per-byte check is reached.
#include "brdf/dirs_file.h"
#include "brdf/error.h"
#include "brdf/merl_grid.h"
#include "fuzz_target.h"

FUZZ_TARGET(mask) {
  try {
    brdf::parse_mask(fuzz_bytes(data, size), "fuzz.bin");
  } catch (const brdf::InputError&) {
  }
  if (size == 0) return 0;
  std::string full(brdf::merl::kCells, '\0');
  for (std::size_t i = 0; i < full.size(); ++i) full[i] = static_cast<char>(data[i % size] & 1);
  if (size > 1) full[data[0] * 5683 % full.size()] = static_cast<char>(data[1]);
  try {
    brdf::parse_mask(full, "fuzz.bin");
  } catch (const brdf::InputError&) {
  }
  return 0;
}
