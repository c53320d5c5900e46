#include "drivers/config/aravis_config.h"

namespace gantry::drivers::config {

AravisCameraOptions parse_aravis_camera(const ConfigNode& b) {
  b.only_keys({"type", "id", "serial", "binning", "gain_db_per_unit", "packet_size", "packet_socket", "buffers", "frame_retries",
               "transport_latency_s"});
  AravisCameraOptions o;
  if (b.has("id") == b.has("serial")) b.fail("", "give exactly one of \"id\" (device id or address) and \"serial\"");
  if (b.has("id")) {
    o.id = b.string("id");
    if (o.id.empty()) b.fail("id", "must not be empty");
  } else {
    o.serial = b.string("serial");
    if (o.serial.empty()) b.fail("serial", "must not be empty");
  }
  if (b.has("binning")) {
    const ConfigNode bin = b.child("binning");
    if (bin.size() != 2) b.fail("binning", "must be [horizontal, vertical]");
    o.binning_x = static_cast<int>(ConfigNode(nlohmann::json{{"v", bin.json()[0]}}, b.file(), bin.pointer() + "/0").integer("v", 1, 16));
    o.binning_y = static_cast<int>(ConfigNode(nlohmann::json{{"v", bin.json()[1]}}, b.file(), bin.pointer() + "/1").integer("v", 1, 16));
  }
  o.gain_db_per_unit = b.at_most("gain_db_per_unit", b.above("gain_db_per_unit", b.number("gain_db_per_unit", 1), 0), 100);
  o.packet_size = static_cast<int>(b.integer("packet_size", 0, 0, 65000));
  if (o.packet_size != 0 && o.packet_size < 576) b.fail("packet_size", "must be 0 (negotiated) or at least 576");
  o.packet_socket = b.boolean("packet_socket", false);
  o.buffers = static_cast<int>(b.integer("buffers", 4, 1, 64));
  o.frame_retries = static_cast<int>(b.integer("frame_retries", 2, 0, 10));
  o.transport_latency_s = b.at_most("transport_latency_s", b.at_least("transport_latency_s", b.number("transport_latency_s", 0.5), 0), 30);
  return o;
}

}  // namespace gantry::drivers::config
