#pragma once
// Fast 64-bit content checksums (not cryptographic). Checksum64: 8-byte words with a multiply-xorshift
// mix, little-endian (config hashes, seeds). Xxh3: XXH3 for model files, verified on every load.
#include <cstddef>
#include <cstdint>
#include <string>

namespace brdf {

class Checksum64 {
 public:
  // One section; a tail that is not a multiple of 8 bytes is zero-padded, so the value depends on how
  // the data is cut into sections (the same sections give the same value; cuts at multiples of 8 give
  // the one-shot value).
  void update(const void* data, std::size_t bytes);
  std::uint64_t value() const;

 private:
  std::uint64_t state_ = 0x9E3779B97F4A7C15ull;
  std::uint64_t length_ = 0;
};

std::uint64_t checksum64(const void* data, std::size_t bytes);

// XXH3 64-bit (libxxhash), at memory speed: model files' payload and header hashes.
class Xxh3 {
 public:
  Xxh3();
  ~Xxh3();
  Xxh3(const Xxh3&) = delete;
  Xxh3& operator=(const Xxh3&) = delete;
  void update(const void* data, std::size_t bytes);
  std::uint64_t value() const;

 private:
  void* state_;
};
std::uint64_t xxh3_64(const void* data, std::size_t bytes);
std::string hex64(std::uint64_t v);  // 16 lowercase hex digits

}  // namespace brdf
