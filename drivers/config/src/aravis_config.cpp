#include "drivers/config/aravis_config.h"

namespace gantry::drivers::config {

AravisCameraOptions parse_aravis_camera(const ConfigNode& b) {
  b.only_keys({"type", "id", "serial", "address", "binning", "gain_db_per_unit", "packet_size", "packet_socket", "buffers", "frame_retries",
               "transport_latency_s", "packet_resend", "region_margin_px"});
  AravisCameraOptions o;
  if (b.has("id") == b.has("serial")) b.fail("", "give exactly one of \"id\" (device id or address) and \"serial\"");
  if (b.has("id")) {
    o.id = b.string("id");
    if (o.id.empty()) b.fail("id", "must not be empty");
  } else {
    o.serial = b.string("serial");
    if (o.serial.empty()) b.fail("serial", "must not be empty");
    o.address = b.string("address", "");
  }
  if (b.has("address") && b.has("id")) b.fail("address", "goes with \"serial\" (checked at that address), not with \"id\"");
  if (b.has("binning")) {
    const ConfigNode bin = b.child("binning");
    if (bin.size() != 2) b.fail("binning", "must be [horizontal, vertical]");
    int* out[2] = {&o.binning_x, &o.binning_y};
    for (std::size_t i = 0; i < 2; ++i) {
      const auto& v = bin.json()[i];
      if (!v.is_number_integer() || v.get<long>() < 1 || v.get<long>() > 64) bin.at(i).fail("", "must be a whole number in [1, 64]");
      *out[i] = static_cast<int>(v.get<long>());
    }
  }
  o.gain_db_per_unit = b.at_most("gain_db_per_unit", b.above("gain_db_per_unit", b.number("gain_db_per_unit", 1), 0), 100);
  o.packet_size = static_cast<int>(b.integer("packet_size", 0, 0, 65000));
  if (o.packet_size != 0 && o.packet_size < 576) b.fail("packet_size", "must be 0 (negotiated) or at least 576");
  o.packet_socket = b.boolean("packet_socket", false);
  o.packet_resend = b.boolean("packet_resend", true);
  o.buffers = static_cast<int>(b.integer("buffers", 4, 1, 64));
  o.frame_retries = static_cast<int>(b.integer("frame_retries", 2, 0, 10));
  o.region_margin_px = static_cast<int>(b.integer("region_margin_px", 0, 0, 4096));
  o.transport_latency_s = b.at_most("transport_latency_s", b.at_least("transport_latency_s", b.number("transport_latency_s", 0.5), 0), 30);
  return o;
}

}  // namespace gantry::drivers::config
