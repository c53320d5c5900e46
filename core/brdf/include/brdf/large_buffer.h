#pragma once
// An uninitialised, 2 MiB-aligned float array for the gigabyte-sized training matrices, backed by
// transparent huge pages where the kernel allows (madvise): first-touch page faults dominate the cost
// of filling 1.3 GB with 4 KiB pages. Movable, not copyable.
#include <cstddef>

namespace brdf {

class LargeBuffer {
 public:
  LargeBuffer() = default;
  explicit LargeBuffer(std::size_t floats);
  LargeBuffer(LargeBuffer&& o) noexcept;
  LargeBuffer& operator=(LargeBuffer&& o) noexcept;
  LargeBuffer(const LargeBuffer&) = delete;
  LargeBuffer& operator=(const LargeBuffer&) = delete;
  ~LargeBuffer();

  float* data() { return data_; }
  const float* data() const { return data_; }
  std::size_t size() const { return size_; }
  // Forgets the tail (no reallocation).
  void shrink(std::size_t floats);

 private:
  float* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t bytes_ = 0;
};

}  // namespace brdf
