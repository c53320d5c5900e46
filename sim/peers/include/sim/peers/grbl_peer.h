#pragma once
// An emulated GRBL 1.1 controller on the peer end of a pty pair, moving simulated axes by letter:
// start-up banner and alarm lock (homing enforced), "ok"/"error:N", '?' status reports with MPos and
// Bf, "$H"/"$HX" homing (answered when done), "$X", "$I", G90/G91/G53 G0/G1 moves with F, a 15-block
// planner and a 128-byte receive buffer, '!' feed hold, 0x18 soft reset (ALARM:3 when reset in
// motion, position kept after a completed hold), ALARM:2 for a target beyond the machine travel.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/registers.h"
#include "gantry/hw/axis.h"

namespace gantry::sim::peers {

struct GrblPeerAxis {
  char letter = 'X';
  std::shared_ptr<hw::Axis> motor;
  drivers::CountScale scale;  // machine units per axis unit, as the driver's config says
};

class GrblPeer {
 public:
  enum class Fault {
    garbage_line,      // a line of noise before the next reply
    malformed_status,  // the next status report has no MPos
    swallow_ok,        // the next "ok" is never sent
    hard_limit,        // ALARM:1 now: the motors stop and lose their home
    hang,              // answers nothing for `count` x 100 ms
  };

  GrblPeer(std::string pty_path, std::vector<GrblPeerAxis> axes);
  ~GrblPeer();
  void start();
  void stop();
  void inject(Fault f, int count = 1);
  long overflows() const { return overflows_.load(); }  // bytes beyond the receive buffer
  long lines() const { return lines_.load(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<long> overflows_{0}, lines_{0};
};

}  // namespace gantry::sim::peers
