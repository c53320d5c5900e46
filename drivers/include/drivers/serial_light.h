#pragma once
// A light-source controller that speaks a line protocol on a serial line: commands and the replies
// expected to them are described in config (config/lights/*.json, docs/adding-hardware.md), so a new
// controller of this kind needs a description, not code. Replies are matched with ECMAScript regular
// expressions; numbered groups carry the status fields and the identity.
#include <map>
#include <memory>
#include <regex>
#include <string>

#include "drivers/serial_link.h"
#include "gantry/hw/clock.h"
#include "gantry/hw/light.h"

namespace gantry::drivers {

struct LineCommand {
  std::string send;   // the command; in "intensity", {percent} or {fraction} stands for the level
  std::regex reply;   // what a good reply looks like
  std::string reply_text;
};

struct LightProtocol {
  std::string file, name;
  std::string line_end = "\r\n";
  LineCommand on, off, intensity, status;
  std::optional<LineCommand> identify;
  int intensity_decimals = 1;
  // Groups of the status reply; -1: not reported.
  int field_on = -1, field_level = -1, field_on_time = -1, field_fault = -1;
  bool level_in_percent = true;
  std::string on_value = "1";
  int id_vendor = -1, id_model = -1, id_serial = -1, id_firmware = -1;  // groups of the identify reply
  std::optional<std::regex> error_reply;  // group 1: the error code, group 2 (optional): its text
  std::map<long, std::string> fault_texts;
};

struct SerialLightOptions {
  SerialOptions serial;
  double reply_timeout_s = 0.5;  // [real s]
  int retries = 1;               // further attempts after a lost or garbled reply
};

std::unique_ptr<hw::Light> make_serial_light(const SerialLightOptions& options, std::shared_ptr<const LightProtocol> protocol,
                                             std::shared_ptr<hw::Clock> clock);

}  // namespace gantry::drivers
