#include "gantry/hw/camera.h"

#include <cstdio>
#include <cstdlib>

namespace gantry::hw {
namespace {

struct FormatEntry {
  PixelFormat format;
  const char* name;
  int bits;
  bool bayer;
};

constexpr FormatEntry kFormats[] = {
    {PixelFormat::mono8, "Mono8", 8, false},          {PixelFormat::mono12, "Mono12", 12, false},
    {PixelFormat::mono16, "Mono16", 16, false},       {PixelFormat::bayer_rg8, "BayerRG8", 8, true},
    {PixelFormat::bayer_rg12, "BayerRG12", 12, true}, {PixelFormat::bayer_rg16, "BayerRG16", 16, true},
};

const FormatEntry& entry(PixelFormat f) {
  for (const auto& e : kFormats)
    if (e.format == f) return e;
  std::abort();
}

}  // namespace

const char* pixel_format_name(PixelFormat f) { return entry(f).name; }
int pixel_format_bits(PixelFormat f) { return entry(f).bits; }
bool pixel_format_is_bayer(PixelFormat f) { return entry(f).bayer; }

std::optional<PixelFormat> pixel_format_from_name(const std::string& name) {
  for (const auto& e : kFormats)
    if (name == e.name) return e.format;
  return std::nullopt;
}

PixelFormat pixel_format(bool bayer, int bits) {
  for (const auto& e : kFormats)
    if (e.bayer == bayer && e.bits == bits) return e.format;
  std::fprintf(stderr, "pixel_format: no %s format of %d bits\n", bayer ? "Bayer" : "mono", bits);
  std::abort();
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
