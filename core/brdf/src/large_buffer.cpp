#include "brdf/large_buffer.h"

#include <sys/mman.h>

#include <cassert>
#include <new>
#include <utility>

namespace brdf {

LargeBuffer::LargeBuffer(std::size_t floats) : size_(floats) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  bytes_ = (floats * sizeof(float) + kHuge - 1) / kHuge * kHuge;
  if (bytes_ == 0) return;
  void* p = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  ::madvise(p, bytes_, MADV_HUGEPAGE);  // advisory; ignored where unsupported
  data_ = static_cast<float*>(p);
}

LargeBuffer::LargeBuffer(LargeBuffer&& o) noexcept
    : data_(std::exchange(o.data_, nullptr)), size_(std::exchange(o.size_, 0)), bytes_(std::exchange(o.bytes_, 0)) {}

LargeBuffer& LargeBuffer::operator=(LargeBuffer&& o) noexcept {
  if (this != &o) {
    this->~LargeBuffer();
    data_ = std::exchange(o.data_, nullptr);
    size_ = std::exchange(o.size_, 0);
    bytes_ = std::exchange(o.bytes_, 0);
  }
  return *this;
}

LargeBuffer::~LargeBuffer() {
  if (data_) ::munmap(data_, bytes_);
  data_ = nullptr;
}

void LargeBuffer::shrink(std::size_t floats) {
  assert(floats <= size_);
  size_ = floats;
}

}  // namespace brdf
