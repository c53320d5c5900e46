#pragma once
// A fast 64-bit content checksum (not cryptographic): identifies a model file's payload and detects
// corruption. Processes 8-byte words with a multiply-xorshift mix; the byte order is little-endian.
#include <cstddef>
#include <cstdint>
#include <string>

namespace brdf {

class Checksum64 {
 public:
  void update(const void* data, std::size_t bytes);
  std::uint64_t value() const;

 private:
  std::uint64_t state_ = 0x9E3779B97F4A7C15ull;
  std::uint64_t length_ = 0;
};

std::uint64_t checksum64(const void* data, std::size_t bytes);
std::string hex64(std::uint64_t v);  // 16 lowercase hex digits

}  // namespace brdf
