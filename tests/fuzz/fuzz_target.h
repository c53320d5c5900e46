#pragma once
// One fuzz target per parser (docs/reliability.md). Built two ways: with libFuzzer (GANTRY_LIBFUZZER,
// clang, AddressSanitizer and UndefinedBehaviorSanitizer; scripts/fuzz) and into the ordinary test
// suite, which replays every seed and every kept crash (fuzz_replay). A target feeds the bytes to the
// parser and accepts only the parser's own refusal (an InputError naming the problem); anything else
// (a crash, a sanitizer report, another exception) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#ifdef GANTRY_LIBFUZZER
#define FUZZ_TARGET(name) extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
#else
#define FUZZ_TARGET(name) int fuzz_##name(const std::uint8_t* data, std::size_t size)
#endif

inline std::string fuzz_bytes(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}
