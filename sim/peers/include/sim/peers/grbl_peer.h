#pragma once
// An emulated GRBL 1.1h controller on the peer end of a pty pair, moving simulated axes by letter, as
// stock GRBL 1.1h behaves (gnea/grbl 1.1h: protocol.c, system.c, report.c, settings.c): start-up banner
// and alarm lock (homing enforced), "ok"/"error:N", '?' status reports with MPos and Bf, "$H" homing
// (answered when done; "$HX" only in a build with single-axis homing, error:3 otherwise, as
// [OPT:...] says with or without 'H'; error:5 with $22=0), "$X", "$I", "$$" and "$N=V" settings,
// G90/G91/G53 G0/G1 moves with F (mm/min, modal; error:22 without one), each move at min(F, $110+i)
// with the acceleration $120+i, a 15-block planner and a 128-byte receive buffer, '!' feed hold, 0x18
// soft reset (ALARM:3 when reset in motion, position kept after a completed hold), ALARM:2 for a
// target beyond the machine travel.
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gantry/hw/axis.h"
#include "gantry/hw/count_scale.h"
#include "sim/sim_axis.h"

namespace gantry::sim::peers {

struct GrblPeerAxis {
  char letter = 'X';
  std::shared_ptr<SimAxis> motor;
  // Machine units per axis unit and sign, as the driver's config says; home_counts is not taken
  // from it but from where a stock build's homing lands (homed_machine_position).
  hw::CountScale scale;
};

// The build and the settings the controller starts with. Settings not given: $110+i, $120+i and
// $130+i from the simulated axis (its max velocity x 60, acceleration, travel + $27, in machine
// units), $23 bit i set where the axis homes toward negative machine positions,
// $22=1, $25 (homing seek, mm/min) half the slowest axis's max rate; the rest GRBL's defaults.
struct GrblPeerOptions {
  bool single_axis_homing = false;   // built with HOMING_SINGLE_AXIS_COMMANDS ($HX)
  std::map<int, double> settings;    // $N = value, over the defaults
};

class GrblPeer {
 public:
  enum class Fault {
    garbage_line,      // a line of noise before the next reply
    malformed_status,  // the next status report has no MPos
    swallow_ok,        // the next "ok" is never sent
    hard_limit,        // ALARM:1 now: the motors stop and lose their home
    hang,              // answers nothing for `count` x 100 ms
    reboot,            // a board reset (as an Arduino's when its port opens): deaf for `count` x 100 ms,
                       // what came meanwhile lost, then its power-up: banner, not homed, locked
  };

  GrblPeer(std::string pty_path, std::vector<GrblPeerAxis> axes, GrblPeerOptions options = {});
  ~GrblPeer();
  void start();
  void stop();
  void inject(Fault f, int count = 1);
  long overflows() const { return overflows_.load(); }  // bytes beyond the receive buffer
  long lines() const { return lines_.load(); }
  // Where homing leaves an axis in machine units [mm]: -$130+$27 toward negative ($23 bit set),
  // -$27 toward positive (a stock 1.1h build, limits.c). The driver's home_machine_position.
  double homed_machine_position(char letter) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<long> overflows_{0}, lines_{0};
};

}  // namespace gantry::sim::peers
