#pragma once
// A machine-vision camera (GigE Vision through Aravis, or the simulation). Settings are validated by
// the camera, which answers invalid_argument naming the value and its bounds. Acquisition is software
// triggered: trigger() exposes one frame, grab() returns it or times out.
#include <cstdint>
#include <vector>

#include "gantry/camera_model.h"
#include "gantry/hw/status.h"

namespace gantry::hw {

enum class PixelFormat { mono12, mono16, bayer_rg12, bayer_rg16 };
const char* pixel_format_name(PixelFormat f);
int pixel_format_bits(PixelFormat f);
bool pixel_format_is_bayer(PixelFormat f);
// The format a configured sensor delivers (mono or RGGB, 12 or 16 bits).
PixelFormat pixel_format_of(const CameraConfig& c);
// Colour channel (0 R, 1 G, 2 B) of sensor pixel (x, y) under an RGGB pattern starting at (0, 0).
inline int bayer_channel(int x, int y) {
  const int sx = x & 1, sy = y & 1;
  return sx == 0 && sy == 0 ? 0 : (sx == 1 && sy == 1 ? 2 : 1);
}

struct Frame {
  std::uint64_t id = 0;          // block id; a gap means dropped frames
  Region region;                 // where the pixels sit on the sensor
  PixelFormat format = PixelFormat::mono12;
  double exposure_us = 0;
  double gain_db = 0;
  double timestamp_s = 0;        // gantry clock at the end of the exposure
  std::vector<std::uint16_t> pixels;  // region.width x region.height, row-major, raw sensor values
  std::uint32_t checksum = 0;    // of the pixels (frame_checksum); a mismatch is a corrupt frame
};

std::uint32_t frame_checksum(const std::vector<std::uint16_t>& pixels);

struct CameraLimits {
  int width_px = 0, height_px = 0;
  double exposure_min_us = 0, exposure_max_us = 0;
  double gain_max_db = 0;
  std::vector<PixelFormat> formats;
};

struct CameraStats {
  std::uint64_t frames = 0;
  std::uint64_t dropped = 0;     // frames lost in transport
};

class Camera {
 public:
  virtual ~Camera() = default;
  virtual Status connect() = 0;
  virtual Result<CameraLimits> limits() = 0;
  virtual Status set_exposure_us(double exposure_us) = 0;
  virtual Status set_gain_db(double gain_db) = 0;
  virtual Status set_region(const Region& r) = 0;
  virtual Status set_pixel_format(PixelFormat f) = 0;
  virtual Status trigger() = 0;
  virtual Result<Frame> grab(double timeout_s) = 0;
  virtual Result<CameraStats> stats() = 0;
};

}  // namespace gantry::hw
