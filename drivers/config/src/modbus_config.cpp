#include "drivers/config/modbus_config.h"

#include <cstdlib>

#include "drivers/config/serial_config.h"

namespace gantry::drivers::config {
namespace {

// A register address: a number or a "0x..." string, within [0, 65535].
int address(const ConfigNode& n, const std::string& key) {
  if (!n.has(key)) n.fail(key, "missing");
  const auto& j = n.json().at(key);
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    char* end = nullptr;
    const long v = s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X') ? std::strtol(s.c_str() + 2, &end, 16) : -1;
    if (!end || *end != '\0' || v < 0 || v > 0xFFFF) n.fail(key, "must be a register address in [0, 65535] or \"0x0000\" to \"0xFFFF\"");
    return static_cast<int>(v);
  }
  return static_cast<int>(n.integer(key, 0, 0xFFFF));
}

Register parse_register(const ConfigNode& regs, const std::string& name, bool required) {
  if (!regs.has(name)) {
    if (required) regs.fail(name, "missing: this protocol needs it");
    return {};
  }
  const ConfigNode r = regs.child(name);
  r.only_keys({"address", "words", "signed"});
  Register out;
  out.address = address(r, "address");
  out.words = static_cast<int>(r.integer("words", 1, 1, 2));
  out.is_signed = r.boolean("signed", false);
  if (out.address + out.words > 0x10000) r.fail("address", "the register runs past 0xFFFF");
  return out;
}

int bit(const ConfigNode& bits, const std::string& name, const Register& r) {
  return static_cast<int>(bits.integer(name, 0, r.words * 16 - 1));
}

void parse_cia402(const ConfigNode& root, const ConfigNode& regs, RegisterMap& m) {
  auto& c = m.cia402;
  for (auto [name, reg, required] : std::initializer_list<std::tuple<const char*, Register*, bool>>{
           {"controlword", &c.controlword, true},
           {"statusword", &c.statusword, true},
           {"modes_of_operation", &c.modes_of_operation, true},
           {"modes_display", &c.modes_display, true},
           {"target_position", &c.target_position, true},
           {"profile_velocity", &c.profile_velocity, true},
           {"profile_acceleration", &c.profile_acceleration, true},
           {"profile_deceleration", &c.profile_deceleration, true},
           {"homing_method", &c.homing_method, true},
           {"homing_speed", &c.homing_speed, false},
           {"homing_acceleration", &c.homing_acceleration, false},
           {"following_error_actual", &c.following_error_actual, false}})
    *reg = parse_register(regs, name, required);
  c.position_actual = m.position;
  if (root.has("direct_data")) root.fail("direct_data", "belongs to protocol direct_data");
  const ConfigNode p = root.child("cia402");
  p.only_keys({"mode_profile_position", "mode_homing", "homing_method_negative", "homing_method_positive", "homed_bit"});
  c.mode_profile_position = static_cast<int>(p.integer("mode_profile_position", 1, -128, 127));
  c.mode_homing = static_cast<int>(p.integer("mode_homing", 6, -128, 127));
  c.homing_method_negative = static_cast<int>(p.integer("homing_method_negative", 17, -128, 127));
  c.homing_method_positive = static_cast<int>(p.integer("homing_method_positive", 18, -128, 127));
  c.bit_homed = static_cast<int>(p.integer("homed_bit", -1, -1, 15));
}

// The operation block: its fields in write order, with a position and a trigger, one Modbus write long.
void parse_block(const ConfigNode& p, DirectDataMap& d) {
  const ConfigNode block = p.child("block");
  const std::vector<std::string> fields = {"operation_no", "method", "position", "speed", "acceleration",
                                           "deceleration", "current", "trigger", "unused"};
  bool has_position = false, has_trigger = false;
  for (std::size_t i = 0; i < block.size(); ++i) {
    const auto& e = block.json()[i];
    if (!e.is_string()) block.at(i).fail("", "must be a field name");
    const std::string f = e.get<std::string>();
    bool ok = false;
    for (const auto& k : fields) ok = ok || k == f;
    if (!ok) block.at(i).fail("", "unknown field (known: operation_no, method, position, speed, acceleration, deceleration, current, trigger, unused)");
    has_position = has_position || f == "position";
    has_trigger = has_trigger || f == "trigger";
    d.block.push_back(f);
  }
  if (!has_position || !has_trigger) p.fail("block", "must hold a position and a trigger");
  if (d.block.size() * 2 > 123) p.fail("block", "longer than one Modbus write (61 fields)");
  if (d.block_address + static_cast<int>(d.block.size()) * 2 > 0x10000) p.fail("block_address", "the block runs past 0xFFFF");
}

// The drive's ranges of the block's fields, [min, max] within 32 bits.
void parse_ranges(const ConfigNode& p, DirectDataMap& d) {
  const auto ranges = p.optional_child("ranges");
  if (!ranges) return;
  ranges->only_keys({"speed", "acceleration", "deceleration", "current"});
  for (const auto& [field, _] : ranges->json().items()) {
    const auto v = ranges->numbers(field, 2);
    const double lo = v[0], hi = v[1];
    if (!(lo >= 0 && hi >= lo && hi <= 4294967295.0)) ranges->fail(field, "must be [min, max], 0 <= min <= max <= 4294967295 (a 32-bit field)");
    d.ranges[field] = {lo, hi};
  }
  if (const auto it = d.ranges.find("current");
      it != d.ranges.end() && (d.operating_current < it->second.first || d.operating_current > it->second.second))
    p.fail("operating_current", std::to_string(d.operating_current) + " is outside /direct_data/ranges/current");
}

void parse_direct_data(const ConfigNode& root, const ConfigNode& regs, RegisterMap& m) {
  auto& d = m.direct;
  d.input_command = parse_register(regs, "input_command", true);
  d.output_status = parse_register(regs, "output_status", true);
  if (root.has("cia402")) root.fail("cia402", "belongs to protocol cia402");
  const ConfigNode p = root.child("direct_data");
  p.only_keys({"block_address", "block", "method_absolute", "operating_current", "trigger_value", "ranges", "input_bits", "status_bits"});
  d.block_address = address(p, "block_address");
  parse_block(p, d);
  d.method_absolute = static_cast<std::int32_t>(p.integer("method_absolute", 1, 0, 0x7FFFFFFF));
  d.operating_current = static_cast<std::int32_t>(p.integer("operating_current", 1000, 0, 0x7FFFFFFF));
  d.trigger_value = static_cast<std::int32_t>(p.integer("trigger_value", 1, 1, 0x7FFFFFFF));
  parse_ranges(p, d);
  const ConfigNode in = p.child("input_bits");
  in.only_keys({"home", "stop", "alarm_reset"});
  d.bit_home = bit(in, "home", d.input_command);
  d.bit_stop = bit(in, "stop", d.input_command);
  d.bit_alarm_reset = bit(in, "alarm_reset", d.input_command);
  const ConfigNode out = p.child("status_bits");
  out.only_keys({"home_end", "ready", "alarm", "move", "in_position"});
  d.bit_ready = bit(out, "ready", d.output_status);
  d.bit_alarm = bit(out, "alarm", d.output_status);
  d.bit_move = bit(out, "move", d.output_status);
  d.bit_in_position = bit(out, "in_position", d.output_status);
  d.bit_home_end = out.has("home_end") ? bit(out, "home_end", d.output_status) : -1;
}

// Alarm codes ("0x.." or decimal) to the drive manual's texts.
void parse_alarms(const ConfigNode& root, RegisterMap& m) {
  const auto alarms = root.optional_child("alarms");
  if (!alarms) return;
  for (const auto& [code, text] : alarms->json().items()) {
    char* end = nullptr;
    const long v = code.size() > 2 && code[0] == '0' && (code[1] == 'x' || code[1] == 'X') ? std::strtol(code.c_str() + 2, &end, 16)
                                                                                          : std::strtol(code.c_str(), &end, 10);
    if (code.empty() || !end || *end != '\0' || v < 0 || v > 0xFFFFFFFFL) alarms->fail(code, "alarm codes are \"0x..\" or decimal strings");
    if (!text.is_string()) alarms->fail(code, "must be the alarm's text");
    m.alarm_texts[static_cast<std::uint32_t>(v)] = text.get<std::string>();
  }
}

}  // namespace

RegisterMap read_register_map(const std::filesystem::path& file) { return parse_register_map(read_json_file(file.string()), file); }

RegisterMap parse_register_map(const nlohmann::json& j, const std::filesystem::path& file) {
  const ConfigNode root(j, file.string());
  root.only_keys({"name", "description", "protocol", "word_order", "velocity_scale", "acceleration_scale", "registers",
                  "direct_data", "cia402", "alarms"});
  RegisterMap m;
  m.file = file.string();
  m.name = root.string("name");
  const std::string protocol = root.one_of("protocol", root.string("protocol"), {"direct_data", "cia402"});
  m.protocol = protocol == "cia402" ? ProtocolKind::cia402 : ProtocolKind::direct_data;
  m.word_order = root.one_of("word_order", root.string("word_order", "high_first"), {"high_first", "low_first"}) == "high_first"
                     ? WordOrder::high_first
                     : WordOrder::low_first;
  m.velocity_scale = root.above("velocity_scale", root.number("velocity_scale", 1), 0);
  m.acceleration_scale = root.above("acceleration_scale", root.number("acceleration_scale", 1), 0);
  const ConfigNode regs = root.child("registers");
  const bool cia = m.protocol == ProtocolKind::cia402;
  const std::vector<std::string> generic = {"position", "alarm_code", "vendor_id", "product_code", "revision", "serial_number"};
  const std::vector<std::string> direct = {"input_command", "output_status"};
  const std::vector<std::string> cia402 = {"controlword", "statusword", "modes_of_operation", "modes_display",
                                           "target_position", "profile_velocity", "profile_acceleration",
                                           "profile_deceleration", "homing_method", "homing_speed", "homing_acceleration",
                                           "following_error_actual"};
  std::vector<std::string> known = generic;
  for (const auto& k : cia ? cia402 : direct) known.push_back(k);
  regs.only_keys(known);
  m.position = parse_register(regs, "position", true);
  m.alarm_code = parse_register(regs, "alarm_code", true);
  m.vendor_id = parse_register(regs, "vendor_id", false);
  m.product_code = parse_register(regs, "product_code", false);
  m.revision = parse_register(regs, "revision", false);
  m.serial_number = parse_register(regs, "serial_number", false);
  if (cia) parse_cia402(root, regs, m);
  else parse_direct_data(root, regs, m);
  parse_alarms(root, m);
  return m;
}

CountScale parse_count_scale(const ConfigNode& b) {
  CountScale s;
  s.counts_per_unit = b.at_most("counts_per_unit", b.above("counts_per_unit", b.number("counts_per_unit"), 1e-6), 1e9);
  s.sign = static_cast<int>(b.integer("sign", 1, -1, 1));
  if (s.sign == 0) b.fail("sign", "must be 1 or -1");
  s.home_counts = static_cast<double>(b.integer("home_counts", 0, -2147483647L, 2147483647L));
  return s;
}

ModbusTcp parse_tcp_endpoint(const ConfigNode& n, const std::string& key) {
  const std::string s = n.string(key);
  const auto colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0) n.fail(key, "must be \"HOST:PORT\"");
  ModbusTcp t;
  t.host = s.substr(0, colon);
  char* end = nullptr;
  const long port = std::strtol(s.c_str() + colon + 1, &end, 10);
  if (colon + 1 == s.size() || *end != '\0' || port < 1 || port > 65535) n.fail(key, "the port must be a number in [1, 65535]");
  t.port = static_cast<int>(port);
  return t;
}

ModbusRtu parse_rtu(const ConfigNode& n) {
  SerialOptions rtu_defaults;  // Modbus RTU's customary 19200 8E1
  rtu_defaults.baud = 19200;
  rtu_defaults.parity = 'E';
  const SerialOptions line = parse_serial(n, rtu_defaults, false);
  return {line.device, line.baud, line.parity, line.data_bits, line.stop_bits};
}

ModbusAxisConfig parse_modbus_axis(const ConfigNode& b, const std::filesystem::path& config_dir) {
  b.only_keys({"type", "tcp", "rtu", "slave", "register_map", "counts_per_unit", "sign", "home_counts",
               "response_timeout_s", "byte_timeout_s", "retries", "following_error_limit", "poll_interval_s",
               "start_timeout_s"});
  ModbusAxisConfig c;
  if (b.has("tcp") == b.has("rtu")) b.fail("", "give exactly one of \"tcp\" (\"HOST:PORT\") and \"rtu\" (a serial line)");
  if (b.has("tcp")) c.link.transport = parse_tcp_endpoint(b, "tcp");
  else c.link.transport = parse_rtu(b.child("rtu"));
  c.link.slave = static_cast<int>(b.integer("slave", 1, 1, 247));
  c.link.response_timeout_s = b.at_most("response_timeout_s", b.at_least("response_timeout_s", b.number("response_timeout_s", 0.2), 0.001), 10);
  c.link.byte_timeout_s = b.at_most("byte_timeout_s", b.at_least("byte_timeout_s", b.number("byte_timeout_s", 0.05), 0.0001), 10);
  c.link.retries = static_cast<int>(b.integer("retries", 2, 0, 10));
  const std::filesystem::path map = config_dir / b.string("register_map");
  try {
    c.map = std::make_shared<const RegisterMap>(read_register_map(map));
  } catch (const ConfigError& e) {
    b.fail("register_map", e.what());
  }
  c.axis.scale = parse_count_scale(b);
  c.axis.following_error_limit = b.at_least("following_error_limit", b.number("following_error_limit", 0), 0);
  c.axis.poll_interval_s = b.at_most("poll_interval_s", b.at_least("poll_interval_s", b.number("poll_interval_s", 0.005), 0.0005), 1);
  c.axis.start_timeout_s = b.at_most("start_timeout_s", b.at_least("start_timeout_s", b.number("start_timeout_s", 0.5), 0.01), 30);
  return c;
}

}  // namespace gantry::drivers::config
