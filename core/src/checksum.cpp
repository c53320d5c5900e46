#include "brdf/checksum.h"

#include <cstring>
#include <cstdio>

namespace brdf {
namespace {

// splitmix64 finaliser (Steele, Lea, Flood 2014).
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

void Checksum64::update(const void* data, std::size_t bytes) {
  // Callers feed whole sections; a section's tail that is not a multiple of 8 is zero-padded.
  const auto* p = static_cast<const unsigned char*>(data);
  std::size_t n = 0;
  for (; n + 8 <= bytes; n += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + n, 8);
    state_ = (state_ ^ mix(w + length_)) * 0x100000001B3ull;
    length_ += 8;
  }
  if (n < bytes) {
    std::uint64_t w = 0;
    std::memcpy(&w, p + n, bytes - n);
    state_ = (state_ ^ mix(w + length_)) * 0x100000001B3ull;
    length_ += bytes - n;
  }
}

std::uint64_t Checksum64::value() const { return mix(state_ ^ length_); }

std::uint64_t checksum64(const void* data, std::size_t bytes) {
  Checksum64 c;
  c.update(data, bytes);
  return c.value();
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace brdf
