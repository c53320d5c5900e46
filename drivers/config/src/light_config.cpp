#include "drivers/config/light_config.h"

#include "drivers/config/serial_config.h"

namespace gantry::drivers::config {
namespace {

// Reply patterns are short (the shipped ones are at most 89 characters); the bound keeps std::regex's
// recursive compiler and matcher far from the stack's end (a 1,465-character pattern overflowed it:
// tests/fuzz/regressions/light_protocol).
constexpr std::size_t kMaxPatternChars = 256;

std::regex compile(const ConfigNode& n, const std::string& key, const std::string& text) {
  if (text.size() > kMaxPatternChars)
    n.fail(key, "a pattern of " + std::to_string(text.size()) + " characters; at most " + std::to_string(kMaxPatternChars));
  try {
    return std::regex(text, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    n.fail(key, std::string("not a valid regular expression: ") + e.what());
  }
}

LineCommand command(const ConfigNode& cmds, const std::string& name) {
  const ConfigNode c = cmds.child(name);
  c.only_keys(name == "intensity" ? std::vector<std::string>{"send", "reply", "decimals"} : std::vector<std::string>{"send", "reply"});
  LineCommand l;
  l.send = c.string("send");
  if (l.send.empty() || l.send.find_first_of("\r\n") != std::string::npos) c.fail("send", "must be one non-empty line");
  l.reply_text = c.string("reply");
  l.reply = compile(c, "reply", l.reply_text);
  if (name == "intensity" && l.send.find("{percent}") == std::string::npos && l.send.find("{fraction}") == std::string::npos)
    c.fail("send", "must hold {percent} or {fraction} where the level goes");
  return l;
}

int group(const ConfigNode& n, const std::string& key) { return n.has(key) ? static_cast<int>(n.integer(key, 1, 99)) : -1; }

}  // namespace

LightProtocol read_light_protocol(const std::filesystem::path& file) { return parse_light_protocol(read_json_file(file.string()), file); }

LightProtocol parse_light_protocol(const nlohmann::json& j, const std::filesystem::path& file) {
  const ConfigNode root(j, file.string());
  root.only_keys({"name", "description", "line_end", "commands", "identify_fields", "status_fields", "on_value", "error_reply", "faults"});
  LightProtocol p;
  p.file = file.string();
  p.name = root.string("name");
  p.line_end = root.one_of("line_end", root.string("line_end", "\r\n"), {"\r\n", "\n", "\r"});
  const ConfigNode cmds = root.child("commands");
  cmds.only_keys({"identify", "on", "off", "intensity", "status"});
  p.on = command(cmds, "on");
  p.off = command(cmds, "off");
  p.intensity = command(cmds, "intensity");
  p.intensity_decimals = static_cast<int>(cmds.child("intensity").integer("decimals", 1, 0, 6));
  p.status = command(cmds, "status");
  if (cmds.has("identify")) p.identify = command(cmds, "identify");
  const ConfigNode sf = root.child("status_fields");
  sf.only_keys({"on", "level_percent", "level_fraction", "on_time_s", "fault"});
  p.field_on = group(sf, "on");
  if (p.field_on < 0) sf.fail("on", "missing: the status reply must say whether the output is on");
  if (sf.has("level_percent") && sf.has("level_fraction")) sf.fail("level_fraction", "give level_percent or level_fraction, not both");
  p.level_in_percent = !sf.has("level_fraction");
  p.field_level = group(sf, p.level_in_percent ? "level_percent" : "level_fraction");
  p.field_on_time = group(sf, "on_time_s");
  p.field_fault = group(sf, "fault");
  if (const auto id = root.optional_child("identify_fields")) {
    if (!p.identify) id->fail("", "needs commands/identify");
    id->only_keys({"vendor", "model", "serial", "firmware"});
    p.id_vendor = group(*id, "vendor");
    p.id_model = group(*id, "model");
    p.id_serial = group(*id, "serial");
    p.id_firmware = group(*id, "firmware");
  }
  p.on_value = root.string("on_value", "1");
  if (root.has("error_reply")) p.error_reply = compile(root, "error_reply", root.string("error_reply"));
  if (const auto f = root.optional_child("faults")) {
    for (const auto& [code, text] : f->json().items()) {
      char* end = nullptr;
      const long v = std::strtol(code.c_str(), &end, 10);
      if (code.empty() || *end != '\0' || v <= 0) f->fail(code, "fault codes are positive whole numbers");
      if (!text.is_string()) f->fail(code, "must be the fault's text");
      p.fault_texts[v] = text.get<std::string>();
    }
  }
  return p;
}

SerialLightConfig parse_serial_light(const ConfigNode& b, const std::filesystem::path& config_dir) {
  b.only_keys({"type", "serial", "protocol", "reply_timeout_s", "retries"});
  SerialLightConfig c;
  c.options.serial = parse_serial(b.child("serial"), SerialOptions{}, true);
  c.options.reply_timeout_s = b.at_most("reply_timeout_s", b.at_least("reply_timeout_s", b.number("reply_timeout_s", 0.5), 0.01), 30);
  c.options.retries = static_cast<int>(b.integer("retries", 1, 0, 10));
  try {
    c.protocol = std::make_shared<const LightProtocol>(read_light_protocol(config_dir / b.string("protocol")));
  } catch (const ConfigError& e) {
    b.fail("protocol", e.what());
  }
  return c;
}

}  // namespace gantry::drivers::config
