#pragma once
// A GigE Vision camera on 127.0.0.1: Aravis's fake camera (arv_gv_fake_camera_new_full) running in
// this process, speaking GVCP/GVSP, its image filled by the simulated camera's sensor model from the
// simulated world at the moment of the exposure. Its GenICam description is Aravis's own with the
// 12- and 16-bit formats (Mono12, BayerRG12, BayerRG16) added to PixelFormat, its sensor size that of
// the configured camera, and a software trigger served at the next tick of a 200 Hz clock. Only one can run per address (GVCP port 3956).
// The fake camera answers GVCP on the thread that fills the image, so a fill longer than the 3 s
// heartbeat timeout drops the controller and stops the stream (a real camera answers during readout):
// a fill over 1 s is reported on standard error, once.
#include <memory>
#include <string>

#include "gantry/config.h"
#include "gantry/hw/camera.h"

namespace gantry::sim {
class SimCamera;
}

namespace gantry::sim::peers {

class GigeCameraPeer {
 public:
  // gain_db_per_raw: dB per step of the fake camera's GainRaw (0..10).
  GigeCameraPeer(std::string address, std::string serial, std::shared_ptr<SimCamera> sensor, const CameraConfig& camera,
                 double gain_db_per_raw = 1.0);
  ~GigeCameraPeer();
  GigeCameraPeer(const GigeCameraPeer&) = delete;
  GigeCameraPeer& operator=(const GigeCameraPeer&) = delete;

  // Starts serving; throws std::runtime_error when the fake camera cannot bind its address.
  void start();
  void stop();
  // Share of stream packets lost in transport (GVSP), for dropped-frame tests.
  void set_lost_packet_ratio(double ratio);
  long frames() const;
  // The window the camera's registers hold (OffsetX, OffsetY, Width, Height), as a controller set it.
  hw::Region window() const;
  // Whether a controller has started acquisition (AcquisitionStart) and not stopped it.
  bool acquiring() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gantry::sim::peers
