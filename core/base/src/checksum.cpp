#include "base/checksum.h"

#include <xxhash.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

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

Xxh3::Xxh3() : state_(XXH3_createState()) {
  if (!state_ || XXH3_64bits_reset(static_cast<XXH3_state_t*>(state_)) != XXH_OK) std::abort();
}
Xxh3::~Xxh3() { XXH3_freeState(static_cast<XXH3_state_t*>(state_)); }
void Xxh3::update(const void* data, std::size_t bytes) { XXH3_64bits_update(static_cast<XXH3_state_t*>(state_), data, bytes); }
std::uint64_t Xxh3::value() const { return XXH3_64bits_digest(static_cast<const XXH3_state_t*>(state_)); }
std::uint64_t xxh3_64(const void* data, std::size_t bytes) { return XXH3_64bits(data, bytes); }

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace brdf
