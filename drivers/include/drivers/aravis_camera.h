#pragma once
// A GigE Vision (or USB3 Vision) camera through Aravis 0.8, opened by device id ("Vendor-Model-Serial"
// or its address) or by serial number (found by discovery, or checked at a given address). Exposure, gain, region, binning and pixel
// format are checked against the camera's own ranges and increments before they are set (Aravis does
// not range-check). Acquisition is software triggered; grab() waits with a timeout, counts frames that
// never arrive or arrive incomplete and triggers again up to frame_retries times; GigE Vision's 16-bit
// frame ids become an increasing frame number. Missing stream packets are asked for again (packet
// resend); the stream's packet counts (received, missing, resend requests, resent), the negotiated
// packet size and the receive buffer are in stats().
#include <memory>
#include <string>

#include "gantry/hw/camera.h"
#include "gantry/hw/clock.h"

namespace gantry::drivers {

struct AravisCameraOptions {
  std::string id;                   // device id or address; or
  std::string serial;               // the camera's serial number: found by discovery (broadcasts on every
  std::string address;              // interface), or checked at this address (unicast only)
  int binning_x = 1, binning_y = 1;
  double gain_db_per_unit = 1;      // dB per unit of the camera's gain feature (1 for Gain in dB)
  int packet_size = 0;              // GigE Vision stream packet size [bytes]; 0: negotiated by Aravis
  bool packet_socket = false;       // Aravis's packet socket (root only, and not on loopback)
  bool packet_resend = true;        // GigE Vision PACKETRESEND: missing packets are asked for again
  int buffers = 4;
  int frame_retries = 2;
  double transport_latency_s = 0.5; // [real s] the least a grab waits, however short its timeout
  // [pixels] added on each side of a window the camera must be set to, so that the next windows
  // nearby lie inside it. A window inside the camera's, of at least a quarter of its area or within
  // twice the margin of it on every side, is cut from its frames without stopping acquisition (Width
  // and Height are locked while it runs).
  int region_margin_px = 0;
};

std::unique_ptr<hw::Camera> make_aravis_camera(const AravisCameraOptions& options, std::shared_ptr<hw::Clock> clock);

}  // namespace gantry::drivers
