#pragma once
// An emulated LED light-source controller on the peer end of a pty pair, over a simulated light.
// The protocol is written here from the controller's description in prose (config/lights/
// led-controller.json, "description"), not read from that file:
//   *IDN?      -> GANTRY-SIM,LED-200,SN0001,2.1
//   OUT 1|0    -> OK, or ERR 1 lamp open circuit
//   LEVEL p    -> OK (0 < p <= 100), or ERR 4 level out of range
//   STAT?      -> STAT OUT=1 LEVEL=75.0 ONTIME=12.5 FAULT=0
//   otherwise  -> ERR 2 unknown command
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gantry/hw/light.h"

namespace gantry::sim::peers {

class LightPeer {
 public:
  enum class Fault { no_reply, garbage_reply, malformed_status };

  LightPeer(std::string pty_path, std::shared_ptr<hw::Light> lamp);
  ~LightPeer();
  void start();
  void stop();
  void inject(Fault f, int count = 1);

 private:
  std::string answer(const std::string& line);
  bool take(Fault f);
  std::string path_;
  std::shared_ptr<hw::Light> lamp_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<std::pair<Fault, int>> faults_;
};

}  // namespace gantry::sim::peers
