// GigE Vision payloads: the first bytes choose the format and the size, the rest is the payload.
#include <vector>

#include "drivers/pixel_unpack.h"
#include "fuzz_target.h"

FUZZ_TARGET(pixel_payload) {
  if (size < 3) return 0;
  const gantry::hw::PixelFormat formats[] = {gantry::hw::PixelFormat::mono8,     gantry::hw::PixelFormat::mono12,
                                             gantry::hw::PixelFormat::mono16,    gantry::hw::PixelFormat::bayer_rg8,
                                             gantry::hw::PixelFormat::bayer_rg12, gantry::hw::PixelFormat::bayer_rg16};
  const auto f = formats[data[0] % 6];
  const int w = data[1] % 64 - 1, h = data[2] % 64 - 1;
  std::vector<std::uint16_t> out;
  (void)gantry::drivers::unpack_pixels(data + 3, size - 3, w, h, f, &out);
  gantry::drivers::FrameCounter c;
  std::uint64_t lost = 0;
  for (std::size_t i = 3; i + 1 < size; i += 2) (void)c.next(static_cast<std::uint64_t>(data[i] << 8 | data[i + 1]), &lost);
  return 0;
}
