#include "drivers/serial_light.h"
#include "../text.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace gantry::drivers {
namespace {

constexpr const char* kLightDevice = "light";

class SerialLight final : public hw::Light {
 public:
  SerialLight(const SerialLightOptions& o, std::shared_ptr<const LightProtocol> p, std::shared_ptr<hw::Clock> clock)
      : o_(o), p_(std::move(p)), clock_(std::move(clock)), link_(make_serial_link(o.serial, kLightDevice)), reader_(*link_) {}

  hw::Status connect() override {
    std::lock_guard lock(mutex_);
    if (auto s = link_->open(); !s) return s;
    reader_.clear();
    auto st = query_status();
    if (!st) return st.status();
    if (st->on && on_since_s_ < 0) on_since_s_ = clock_->now_s();  // on before we came: warm up from now
    return {};
  }

  hw::Result<hw::DeviceInfo> info() override {
    std::lock_guard lock(mutex_);
    hw::DeviceInfo d;
    d.model = p_->name;
    d.link = link_->describe();
    if (!p_->identify) return d;
    auto m = transact(*p_->identify, p_->identify->send);
    if (!m) return m.fault();
    auto group = [&](int g) { return g > 0 && g < static_cast<int>(m->size()) ? (*m)[g] : std::string(); };
    d.vendor = group(p_->id_vendor);
    if (p_->id_model > 0) d.model = group(p_->id_model);
    d.serial = group(p_->id_serial);
    d.firmware = group(p_->id_firmware);
    return d;
  }

  hw::Status set_on(bool on) override {
    std::lock_guard lock(mutex_);
    const LineCommand& c = on ? p_->on : p_->off;
    auto m = transact(c, c.send);
    if (!m) return m.status();
    if (on && on_since_s_ < 0) on_since_s_ = clock_->now_s();
    if (!on) on_since_s_ = -1;
    return {};
  }

  hw::Status set_intensity(double fraction) override {
    std::lock_guard lock(mutex_);
    if (!(fraction > 0 && fraction <= 1))
      return hw::Fault{hw::FaultKind::invalid_argument, kLightDevice, "intensity " + fixed(fraction, 4) + " outside (0, 1]"};
    std::string cmd = p_->intensity.send;
    for (const auto& [key, value] : {std::pair<std::string, double>{"{percent}", fraction * 100}, {"{fraction}", fraction}}) {
      const auto pos = cmd.find(key);
      if (pos != std::string::npos) cmd = cmd.substr(0, pos) + fixed(value, p_->intensity_decimals) + cmd.substr(pos + key.size());
    }
    auto m = transact(p_->intensity, cmd);
    if (!m) return m.status();
    return {};
  }

  hw::Result<hw::LightState> state() override {
    std::lock_guard lock(mutex_);
    return query_status();
  }

 private:
  hw::Fault fault(hw::FaultKind k, const std::string& m) const { return {k, kLightDevice, m + " (" + link_->describe() + ")"}; }

  // Sends `text` and waits for a reply matching c.reply; an error reply is a fault with its code
  // and words; a lost or garbled reply is tried again `retries` times.
  hw::Result<std::smatch> transact(const LineCommand& c, const std::string& text) {
    hw::Fault last;
    for (int attempt = 0; attempt <= o_.retries; ++attempt) {
      if (!link_->is_open())
        if (auto s = link_->open(); !s) return s.fault();
      link_->discard_input();
      reader_.clear();
      if (auto s = link_->write(text + p_->line_end, o_.reply_timeout_s); !s) return s.fault();
      auto line = reader_.read_line(o_.reply_timeout_s);
      if (!line) {
        last = line.fault().kind == hw::FaultKind::timeout
                   ? fault(hw::FaultKind::disconnected, "no reply to \"" + text + "\" within " + fixed(o_.reply_timeout_s, 2) + " s")
                   : fault(line.fault().kind, line.fault().message);
        if (line.fault().kind == hw::FaultKind::disconnected) return last;
        continue;
      }
      reply_ = line.value();
      std::smatch m;
      if (std::regex_match(reply_, m, c.reply)) return m;
      if (p_->error_reply && std::regex_match(reply_, m, *p_->error_reply)) {
        const long code = m.size() > 1 ? std::strtol(m[1].str().c_str(), nullptr, 10) : 0;
        const auto t = p_->fault_texts.find(code);
        std::string words = t != p_->fault_texts.end() ? t->second : (m.size() > 2 ? m[2].str() : std::string());
        return fault(t != p_->fault_texts.end() ? hw::FaultKind::alarm : hw::FaultKind::failed,
                     "\"" + text + "\" refused: error " + std::to_string(code) + (words.empty() ? "" : " (" + words + ")"));
      }
      last = fault(hw::FaultKind::corrupt_data, "unexpected reply \"" + reply_.substr(0, 80) + "\" to \"" + text + "\" (expected " + c.reply_text + ")");
    }
    last.message += " after " + std::to_string(o_.retries + 1) + " attempts";
    return last;
  }

  hw::Result<hw::LightState> query_status() {
    auto m = transact(p_->status, p_->status.send);
    if (!m) return m.fault();
    const std::smatch& g = *m;
    auto field = [&](int i) { return i > 0 && i < static_cast<int>(g.size()) ? g[i].str() : std::string(); };
    hw::LightState st;
    if (p_->field_on > 0) st.on = field(p_->field_on) == p_->on_value;
    if (p_->field_level > 0) st.intensity = std::strtod(field(p_->field_level).c_str(), nullptr) / (p_->level_in_percent ? 100.0 : 1.0);
    if (p_->field_fault > 0) {
      const long code = std::strtol(field(p_->field_fault).c_str(), nullptr, 10);
      st.lamp_ok = code == 0;
      if (!st.lamp_ok) {
        const auto t = p_->fault_texts.find(code);
        st.fault_text = "fault " + std::to_string(code) + (t != p_->fault_texts.end() ? " (" + t->second + ")" : "");
      }
    }
    if (!st.on) on_since_s_ = -1;
    if (p_->field_on_time > 0) st.on_time_s = st.on ? std::strtod(field(p_->field_on_time).c_str(), nullptr) : 0;
    else st.on_time_s = st.on && on_since_s_ >= 0 ? clock_->now_s() - on_since_s_ : 0;
    return st;
  }

  SerialLightOptions o_;
  std::shared_ptr<const LightProtocol> p_;
  std::shared_ptr<hw::Clock> clock_;
  std::unique_ptr<SerialLink> link_;
  LineReader reader_;
  std::mutex mutex_;
  double on_since_s_ = -1;
  std::string reply_;
};

}  // namespace

std::unique_ptr<hw::Light> make_serial_light(const SerialLightOptions& options, std::shared_ptr<const LightProtocol> protocol,
                                             std::shared_ptr<hw::Clock> clock) {
  return std::make_unique<SerialLight>(options, std::move(protocol), std::move(clock));
}

}  // namespace gantry::drivers
