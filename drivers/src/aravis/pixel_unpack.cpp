#include "drivers/pixel_unpack.h"

namespace gantry::drivers {

std::optional<std::string> unpack_pixels(const std::uint8_t* data, std::size_t size, int width, int height,
                                         hw::PixelFormat format, std::vector<std::uint16_t>* out) {
  if (width <= 0 || height <= 0) return "empty image " + std::to_string(width) + "x" + std::to_string(height);
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const int bits = hw::pixel_format_bits(format);
  const std::size_t bytes = bits == 8 ? 1 : 2;
  if (size < n * bytes)
    return "payload of " + std::to_string(size) + " bytes for a " + std::to_string(width) + "x" + std::to_string(height) + " " +
           hw::pixel_format_name(format) + " image (needs " + std::to_string(n * bytes) + ")";
  out->resize(n);
  if (bytes == 1) {
    for (std::size_t i = 0; i < n; ++i) (*out)[i] = data[i];
    return std::nullopt;
  }
  const std::uint16_t max = static_cast<std::uint16_t>((1u << bits) - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = static_cast<std::uint16_t>(data[2 * i] | (data[2 * i + 1] << 8));
    if (v > max) return "pixel " + std::to_string(i) + " = " + std::to_string(v) + " above the " + std::to_string(bits) + "-bit maximum " + std::to_string(max);
    (*out)[i] = v;
  }
  return std::nullopt;
}

std::uint32_t pfnc_code(hw::PixelFormat f) {
  switch (f) {
    case hw::PixelFormat::mono8: return 0x01080001u;
    case hw::PixelFormat::mono12: return 0x01100005u;
    case hw::PixelFormat::mono16: return 0x01100007u;
    case hw::PixelFormat::bayer_rg8: return 0x01080009u;
    case hw::PixelFormat::bayer_rg12: return 0x01100011u;
    case hw::PixelFormat::bayer_rg16: return 0x0110002fu;
  }
  return 0;
}

std::optional<hw::PixelFormat> from_pfnc_code(std::uint32_t code) {
  for (const auto f : {hw::PixelFormat::mono8, hw::PixelFormat::mono12, hw::PixelFormat::mono16, hw::PixelFormat::bayer_rg8,
                       hw::PixelFormat::bayer_rg12, hw::PixelFormat::bayer_rg16})
    if (pfnc_code(f) == code) return f;
  return std::nullopt;
}

std::uint64_t FrameCounter::next(std::uint64_t raw, std::uint64_t* lost) {
  if (!started_) {
    started_ = true;
    last_raw_ = raw;
    count_ = 1;
    return count_;
  }
  std::uint64_t step;
  if (raw == last_raw_) step = 1;
  else if (raw > 0xFFFF || last_raw_ > 0xFFFF) step = raw > last_raw_ ? raw - last_raw_ : 1;  // 64-bit ids (GigE Vision 2)
  else step = raw > last_raw_ ? raw - last_raw_ : raw + 0xFFFF - last_raw_;                // 16-bit ids skip 0
  if (step == 0) step = 1;
  *lost += step - 1;
  last_raw_ = raw;
  count_ += step;
  return count_;
}

}  // namespace gantry::drivers
