#pragma once
// GigE Vision image payloads to the linear 16-bit values the measurement expects: Mono8/BayerRG8 one
// byte per pixel, Mono12/BayerRG12 (unpacked) and Mono16/BayerRG16 two bytes little-endian. A payload
// of the wrong size, or a 12-bit pixel above 4095, is refused with the reason.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gantry/hw/camera.h"

namespace gantry::drivers {

std::optional<std::string> unpack_pixels(const std::uint8_t* data, std::size_t size, int width, int height,
                                         hw::PixelFormat format, std::vector<std::uint16_t>* out);
// The GenICam PFNC code of a format (Mono8 0x01080001, ...), and back.
std::uint32_t pfnc_code(hw::PixelFormat f);
std::optional<hw::PixelFormat> from_pfnc_code(std::uint32_t code);

// GigE Vision 1.x block ids are 16-bit and skip 0 (1, 2, ..., 65535, 1, ...): an increasing 64-bit
// frame number and the frames lost in between.
class FrameCounter {
 public:
  // Returns the frame number of `raw` and adds the ids skipped since the last one to *lost.
  std::uint64_t next(std::uint64_t raw, std::uint64_t* lost);

 private:
  bool started_ = false;
  std::uint64_t last_raw_ = 0, count_ = 0;
};

}  // namespace gantry::drivers
