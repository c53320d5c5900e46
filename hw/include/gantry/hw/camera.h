#pragma once
// A machine-vision camera (GigE Vision through Aravis, or the simulation). Settings are validated by
// the camera's driver against the camera's own ranges and refused with invalid_argument naming the
// value and its bounds. Acquisition is software triggered: trigger() exposes one frame, grab() returns
// it or times out.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gantry/hw/status.h"

namespace gantry::hw {

struct Region {  // a sensor window, as GigE Vision's OffsetX/OffsetY/Width/Height [pixels]
  int x = 0, y = 0, width = 0, height = 0;
  bool operator==(const Region&) const = default;
  bool contains(int px, int py) const { return px >= x && py >= y && px < x + width && py < y + height; }
};

enum class PixelFormat { mono8, mono12, mono16, bayer_rg8, bayer_rg12, bayer_rg16 };
// The GenICam PixelFormat name ("Mono12", "BayerRG16", ...).
const char* pixel_format_name(PixelFormat f);
std::optional<PixelFormat> pixel_format_from_name(const std::string& name);
int pixel_format_bits(PixelFormat f);  // significant bits of a pixel value
bool pixel_format_is_bayer(PixelFormat f);
PixelFormat pixel_format(bool bayer, int bits);  // bits 8, 12 or 16; aborts on others
// Colour channel (0 R, 1 G, 2 B) of sensor pixel (x, y) under an RGGB pattern starting at (0, 0).
inline int bayer_channel(int x, int y) {
  const int sx = x & 1, sy = y & 1;
  return sx == 0 && sy == 0 ? 0 : (sx == 1 && sy == 1 ? 2 : 1);
}

struct Frame {
  std::uint64_t id = 0;          // frame number, increasing; a gap means dropped frames
  Region region;                 // where the pixels sit on the sensor
  PixelFormat format = PixelFormat::mono12;
  double exposure_us = 0;
  double gain_db = 0;
  double timestamp_s = 0;        // gantry clock when the frame arrived
  // region.width x region.height, row-major: linear raw sensor values in [0, 2^bits - 1]
  std::vector<std::uint16_t> pixels;
  std::uint32_t checksum = 0;    // of the pixels (frame_checksum); a mismatch is a corrupt frame
};

std::uint32_t frame_checksum(const std::vector<std::uint16_t>& pixels);

struct CameraLimits {
  int width_px = 0, height_px = 0;    // the sensor (after binning)
  int offset_step_px = 1, size_step_px = 1;  // region increments
  double exposure_min_us = 0, exposure_max_us = 0;
  double gain_min_db = 0, gain_max_db = 0;
  std::vector<PixelFormat> formats;
};

struct CameraStats {
  std::uint64_t frames = 0;      // delivered by grab()
  std::uint64_t dropped = 0;     // lost in transport (never arrived, or a gap in the frame ids)
  std::uint64_t incomplete = 0;  // arrived with missing packets or failed checks
  std::uint64_t retried = 0;     // re-triggered by the driver after a drop or an incomplete frame
  // The stream (GigE Vision; zero for cameras without one), since the camera was opened:
  std::uint64_t packets_received = 0, packets_missing = 0, resend_requests = 0, packets_resent = 0;
  bool resend_supported = false; // the camera answers packet resend requests (GVCP capability)
  bool packet_resend = false;    // missing packets are asked for again (configured and supported)
  int packet_size = 0;           // [bytes] as negotiated with the camera
  int socket_buffer_bytes = 0;   // the receive buffer asked for
};

class Camera {
 public:
  virtual ~Camera() = default;
  virtual Status connect() = 0;
  virtual Result<DeviceInfo> info() = 0;
  virtual Result<CameraLimits> limits() = 0;
  virtual Status set_exposure_us(double exposure_us) = 0;
  virtual Status set_gain_db(double gain_db) = 0;
  virtual Status set_region(const Region& r) = 0;
  virtual Status set_pixel_format(PixelFormat f) = 0;
  virtual Status trigger() = 0;
  // The frame of the last trigger, or a timeout fault after `timeout_s` (gantry time).
  virtual Result<Frame> grab(double timeout_s) = 0;
  virtual Result<CameraStats> stats() = 0;
  // No frame is wanted for a while (a scan has ended): a camera that streams stops its stream
  // (GenICam SFNC AcquisitionStop); the settings stay and the next trigger() starts it again.
  virtual Status standby() = 0;
};

}  // namespace gantry::hw
