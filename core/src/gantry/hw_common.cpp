#include "gantry/hw/camera.h"

namespace gantry::hw {

const char* pixel_format_name(PixelFormat f) {
  switch (f) {
    case PixelFormat::mono12: return "Mono12";
    case PixelFormat::mono16: return "Mono16";
    case PixelFormat::bayer_rg12: return "BayerRG12";
    case PixelFormat::bayer_rg16: return "BayerRG16";
  }
  return "?";
}

int pixel_format_bits(PixelFormat f) {
  return f == PixelFormat::mono12 || f == PixelFormat::bayer_rg12 ? 12 : 16;
}

bool pixel_format_is_bayer(PixelFormat f) { return f == PixelFormat::bayer_rg12 || f == PixelFormat::bayer_rg16; }

PixelFormat pixel_format_of(const CameraConfig& c) {
  const bool bayer = c.sensor == SensorKind::bayer_rggb;
  return c.bits == 12 ? (bayer ? PixelFormat::bayer_rg12 : PixelFormat::mono12)
                      : (bayer ? PixelFormat::bayer_rg16 : PixelFormat::mono16);
}

// FNV-1a over the 16-bit values.
std::uint32_t frame_checksum(const std::vector<std::uint16_t>& pixels) {
  std::uint32_t h = 2166136261u;
  for (const std::uint16_t p : pixels) {
    h = (h ^ (p & 0xff)) * 16777619u;
    h = (h ^ (p >> 8)) * 16777619u;
  }
  return h;
}

}  // namespace gantry::hw
