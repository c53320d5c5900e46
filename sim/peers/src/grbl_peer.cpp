#include "sim/peers/grbl_peer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>

#include "pty_port.h"

namespace gantry::sim::peers {
namespace {

constexpr std::size_t kRxBuffer = 128;
constexpr std::size_t kPlannerBlocks = 15;
constexpr const char* kBanner = "\r\nGrbl 1.1h ['$' for help]\r\n";

enum class GrblState { idle, run, hold, home, alarm };

struct Block {
  std::map<char, double> target;  // machine position per letter
  bool rapid = false;             // G0: at each axis's max rate
  double feed_mm_min = 0;         // G1
};

int letter_index(char l) { return l == 'X' ? 0 : l == 'Y' ? 1 : 2; }

// GRBL 1.1h's defaults (defaults.h, DEFAULTS_GENERIC) for the settings the peer does not derive.
const std::map<int, double> kDefaultSettings = {
    {0, 10},  {1, 25},  {2, 0},    {3, 0},   {4, 0},  {5, 0},     {6, 0},   {10, 1}, {11, 0.010}, {12, 0.002},
    {13, 0},  {20, 0},  {21, 0},   {22, 1},  {23, 0}, {24, 25.0}, {26, 250}, {27, 1.0}, {30, 1000}, {31, 0},
    {32, 0},  {100, 250}, {101, 250}, {102, 250}};

}  // namespace

struct GrblPeer::Impl {
  std::string path;
  std::vector<GrblPeerAxis> axes;
  GrblPeerOptions options;
  std::map<int, double> settings;
  double feed_mm_min = 0;  // modal F
  bool rapid = true;       // modal motion: G0 until a G1
  std::unique_ptr<PtyPort> port;
  std::mutex mutex;
  std::vector<std::pair<Fault, int>> faults;
  std::string rx;
  std::deque<Block> queue;
  Block current;  // the block being executed
  bool running = false, homing = false;
  std::vector<char> homing_axes;
  GrblState state = GrblState::alarm;
  int alarm = 0;
  bool absolute = true;
  int hang_polls = 0;

  GrblPeerAxis* axis(char l) {
    for (auto& a : axes)
      if (a.letter == l) return &a;
    return nullptr;
  }
  bool fault(Fault f) {
    std::lock_guard lock(mutex);
    for (auto it = faults.begin(); it != faults.end(); ++it)
      if (it->first == f) {
        if (--it->second <= 0) faults.erase(it);
        return true;
      }
    return false;
  }
  int take(Fault f) {
    std::lock_guard lock(mutex);
    for (auto it = faults.begin(); it != faults.end(); ++it)
      if (it->first == f) {
        const int n = it->second;
        faults.erase(it);
        return n;
      }
    return 0;
  }
  void send(const std::string& s) { port->write(s); }
  void reply_ok() {
    if (fault(Fault::swallow_ok)) return;
    send("ok\r\n");
  }
  bool any_moving() {
    for (auto& a : axes) {
      auto st = a.motor->state();
      if (st && st->moving) return true;
    }
    return false;
  }
  void stop_all() {
    for (auto& a : axes) a.motor->stop().ok();
  }
  void raise(int code) {
    stop_all();
    alarm = code;
    state = GrblState::alarm;
    queue.clear();
    running = homing = false;
    send("ALARM:" + std::to_string(code) + "\r\n");
  }

  void status_report() {
    if (fault(Fault::malformed_status)) {
      send("<Idle|FS:0,0>\r\n");
      return;
    }
    const char* name = "Idle";
    switch (state) {
      case GrblState::idle: name = "Idle"; break;
      case GrblState::run: name = "Run"; break;
      case GrblState::hold: name = "Hold:0"; break;
      case GrblState::home: name = "Home"; break;
      case GrblState::alarm: name = "Alarm"; break;
    }
    char b[300];
    double m[3] = {0, 0, 0};
    for (int i = 0; i < 3; ++i)
      if (auto* a = axis("XYZ"[i])) {
        auto st = a->motor->state();
        if (st) m[i] = a->scale.to_counts_exact(st->position);
      }
    std::snprintf(b, sizeof b, "<%s|MPos:%.3f,%.3f,%.3f|Bf:%zu,%zu|FS:0,0>\r\n", name, m[0], m[1], m[2],
                  kPlannerBlocks - queue.size(), kRxBuffer - std::min(rx.size(), kRxBuffer));
    send(b);
  }

  // Power-up after a reset of the board: the motors stopped, the stream lost; with homing enabled
  // GRBL starts in the alarm lock (main.c), until $H or $X.
  void power_up() {
    stop_all();
    queue.clear();
    rx.clear();
    running = homing = false;
    alarm = 0;
    state = GrblState::alarm;
    send(kBanner);
    send("[MSG:'$H'|'$X' to unlock]\r\n");
  }

  void soft_reset() {
    const bool in_motion = state == GrblState::run || state == GrblState::home;
    stop_all();
    queue.clear();
    rx.clear();
    running = homing = false;
    if (in_motion) {
      alarm = alarm ? alarm : 3;
      send("ALARM:3\r\n");
    }
    send(kBanner);
    if (alarm || state == GrblState::alarm) {
      state = GrblState::alarm;
      send("[MSG:'$H'|'$X' to unlock]\r\n");
    } else {
      state = GrblState::idle;
    }
  }

  // One command line, upper-cased (GRBL's protocol.c): homing, the other $ commands, or G-code.
  void command(std::string line) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty()) return reply_ok();
    for (auto& c : line) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (line.rfind("$H", 0) == 0) return home(line);
    if (line[0] == '$') return system_command(line);
    gcode(line);
  }

  // $H, $HX: "ok" only when the homing cycle ends (homing blocks the protocol until done).
  void home(const std::string& line) {
    if (settings[22] == 0) return send("error:5\r\n");  // homing not enabled
    homing_axes.clear();
    if (line.size() == 2) {
      for (auto& a : axes) homing_axes.push_back(a.letter);
    } else {
      // system.c: "$HX" exists only with HOMING_SINGLE_AXIS_COMMANDS, one letter of X, Y, Z.
      if (!options.single_axis_homing || line.size() != 3 || !axis(line[2])) return send("error:3\r\n");
      homing_axes.push_back(line[2]);
    }
    for (char l : homing_axes) {
      GrblPeerAxis* a = axis(l);
      const int i = letter_index(l);
      const double c = a->scale.counts_per_unit;
      a->motor->set_profile(settings[110 + i] / 60 / c, settings[120 + i] / c, settings[25] / 60 / c);
      a->motor->reset_alarm().ok();
      a->motor->start_homing().ok();
    }
    homing = true;
    state = GrblState::home;
    alarm = 0;
  }

  // $X, $I, $$, $N=V (system.c, settings.c).
  void system_command(const std::string& line) {
    if (line == "$X") {
      if (state == GrblState::alarm) send("[MSG:Caution: Unlocked]\r\n");
      for (auto& a : axes) a.motor->reset_alarm().ok();
      alarm = 0;
      state = GrblState::idle;
      return reply_ok();
    }
    if (line == "$I") {
      send(std::string("[VER:1.1h.20190825:]\r\n[OPT:V") + (options.single_axis_homing ? "H" : "") + ",15,128]\r\n");
      return reply_ok();
    }
    if (line == "$$") {
      char b[64];
      for (const auto& [n, v] : settings) {
        if (v == std::floor(v) && n != 11 && n != 12 && n != 24 && n != 25 && n != 27 && !(n >= 100 && n < 140))
          std::snprintf(b, sizeof b, "$%d=%.0f\r\n", n, v);
        else
          std::snprintf(b, sizeof b, "$%d=%.3f\r\n", n, v);
        send(b);
      }
      return reply_ok();
    }
    if (line.find('=') != std::string::npos) {  // $N=V (settings.c: a known N, V >= 0)
      char* end = nullptr;
      const long n = std::strtol(line.c_str() + 1, &end, 10);
      if (end == line.c_str() + 1 || *end != '=') return send("error:3\r\n");
      char* vend = nullptr;
      const double v = std::strtod(end + 1, &vend);
      if (vend == end + 1 || *vend != '\0') return send("error:2\r\n");
      if (!settings.count(static_cast<int>(n))) return send("error:3\r\n");
      if (v < 0) return send("error:4\r\n");
      settings[static_cast<int>(n)] = v;
      return reply_ok();
    }
    send("error:3\r\n");  // no such $ command
  }

  // G90 / G91 / G53 / G0 / G1 / F and axis words (gcode.c), queued for the planner.
  void gcode(const std::string& line) {
    if (state == GrblState::alarm) return send("error:9\r\n");
    Block b;
    bool machine = false, abs = absolute, rapid_mode = rapid;
    double feed = feed_mm_min;
    std::size_t i = 0;
    while (i < line.size()) {
      if (line[i] == ' ') {
        ++i;
        continue;
      }
      const char letter = line[i++];
      char* end = nullptr;
      const double v = std::strtod(line.c_str() + i, &end);
      if (end == line.c_str() + i) return send("error:2\r\n");
      i = static_cast<std::size_t>(end - line.c_str());
      if (letter == 'G') {
        if (v == 90) abs = true;
        else if (v == 91) abs = false;
        else if (v == 53) machine = true;
        else if (v == 0 || v == 1) rapid_mode = v == 0;
        else return send("error:20\r\n");
      } else if (letter == 'F') {
        if (v <= 0) return send("error:4\r\n");
        feed = v;
      } else if (axis(letter)) {
        b.target[letter] = v;
      } else {
        return send("error:20\r\n");
      }
    }
    if (!rapid_mode && feed <= 0 && !b.target.empty()) return send("error:22\r\n");  // undefined feed rate
    absolute = abs;
    rapid = rapid_mode;
    feed_mm_min = feed;
    b.rapid = rapid_mode;
    b.feed_mm_min = feed;
    (void)machine;
    for (auto& [l, v] : b.target) {
      GrblPeerAxis* a = axis(l);
      auto st = a->motor->state();
      if (!abs) v += planned_position(*a);
      const double units = a->scale.to_units(v);
      if (units < a->motor->spec().min || units > a->motor->spec().max) return raise(2);
      if (st && !st->homed) return send("error:9\r\n");
    }
    if (!b.target.empty()) queue.push_back(b);
    reply_ok();
  }

  // Where the axis will be once the planner's blocks are done (the base of relative moves).
  double planned_position(GrblPeerAxis& a) {
    for (auto it = queue.rbegin(); it != queue.rend(); ++it)
      if (const auto t = it->target.find(a.letter); t != it->target.end()) return t->second;
    if (running)
      if (const auto t = current.target.find(a.letter); t != current.target.end()) return t->second;
    auto st = a.motor->state();
    return st ? a.scale.to_counts_exact(st->position) : 0.0;
  }

  void step() {
    // Homing ends when every homing axis stands homed.
    if (homing) {
      bool done = true;
      for (char l : homing_axes) {
        auto st = axis(l)->motor->state();
        done = done && st && st->homed && !st->moving;
      }
      if (done) {
        homing = false;
        state = GrblState::idle;
        reply_ok();
      }
    }
    if (running && !any_moving()) {
      running = false;
      if (state == GrblState::run) state = GrblState::idle;
    }
    if (!running && !homing && state == GrblState::idle && !queue.empty()) {
      const Block b = queue.front();
      queue.pop_front();
      current = b;
      for (const auto& [l, v] : b.target) {
        GrblPeerAxis* a = axis(l);
        const int i = letter_index(l);
        const double max_rate = settings[110 + i];
        const double rate = b.rapid ? max_rate : std::min(b.feed_mm_min, max_rate);  // mm/min
        const double c = a->scale.counts_per_unit;
        a->motor->set_profile(rate / 60 / c, settings[120 + i] / c);
        if (!a->motor->start_move(a->scale.to_units(v))) return raise(1);
      }
      running = true;
      state = GrblState::run;
    }
  }

  void receive(const std::string& bytes, long* overflows) {
    for (const char c : bytes) {
      if (c == '?') status_report();
      else if (c == '!') {
        if (state == GrblState::run) {
          stop_all();
          running = false;
          state = GrblState::hold;
        }
      } else if (c == '~') {
        if (state == GrblState::hold) state = GrblState::idle;
      } else if (c == 0x18) {
        soft_reset();
      } else if (rx.size() >= kRxBuffer) {
        ++*overflows;
      } else {
        rx.push_back(c);
      }
    }
  }

  // Lines are taken from the receive buffer while the planner has room (flow control).
  void take_lines(long* lines) {
    while (!homing && queue.size() < kPlannerBlocks) {
      const auto nl = rx.find('\n');
      if (nl == std::string::npos) return;
      std::string line = rx.substr(0, nl);
      rx.erase(0, nl + 1);
      ++*lines;
      if (fault(Fault::garbage_line)) send("#~@ line noise 0x7f\r\n");
      command(line);
    }
  }
};

GrblPeer::GrblPeer(std::string pty_path, std::vector<GrblPeerAxis> axes, GrblPeerOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->path = std::move(pty_path);
  impl_->axes = std::move(axes);
  impl_->options = options;
  auto& st = impl_->settings;
  st = kDefaultSettings;
  double slowest = 0;
  for (int i = 0; i < 3; ++i) st[110 + i] = 500, st[120 + i] = 10, st[130 + i] = 200;
  for (auto& a : impl_->axes) {
    a.scale.home_position = a.motor->spec().home_position;
    a.motor->connect().ok();
    const auto& spec = a.motor->spec();
    const double c = a.scale.counts_per_unit;
    const int i = letter_index(a.letter);
    st[110 + i] = spec.max_velocity * 60 * c;
    st[120 + i] = spec.acceleration * c;
    st[130 + i] = (spec.max - spec.min) * c + st[27];  // the travel plus the pull-off: the axis fits
    slowest = slowest == 0 ? st[110 + i] : std::min(slowest, st[110 + i]);
    if (spec.home_direction * a.scale.sign < 0) st[23] = static_cast<double>(static_cast<int>(st[23]) | (1 << i));
  }
  st[25] = slowest > 0 ? slowest / 2 : 500;
  for (const auto& [n, v] : options.settings) st[n] = v;
  // Homing leaves each axis where a stock build puts it, whatever the driver's config believes: the
  // simulated axis at its home position is this machine position (homed_machine_position()).
  for (auto& a : impl_->axes) a.scale.home_counts = homed_machine_position(a.letter);
}

double GrblPeer::homed_machine_position(char letter) const {
  const auto& st = impl_->settings;
  const int i = letter_index(letter);
  const bool negative = (static_cast<int>(st.at(23)) >> i) & 1;
  return negative ? -st.at(130 + i) + st.at(27) : -st.at(27);
}

GrblPeer::~GrblPeer() { stop(); }

void GrblPeer::start() {
  if (thread_.joinable()) return;
  impl_->port = std::make_unique<PtyPort>(impl_->path);
  stop_ = false;
  thread_ = std::thread([this] {
    impl_->send(kBanner);
    impl_->send("[MSG:'$H'|'$X' to unlock]\r\n");
    long overflows = 0, lines = 0;
    while (!stop_) {
      if (const int hang = impl_->take(Fault::hang)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100 * hang));
        impl_->port->read(0);
        impl_->rx.clear();
        continue;
      }
      if (const int boot = impl_->take(Fault::reboot)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100 * boot));
        impl_->port->read(0);
        impl_->power_up();
        continue;
      }
      if (impl_->fault(Fault::hard_limit)) impl_->raise(1);
      const std::string got = impl_->port->read(2);
      impl_->receive(got, &overflows);
      impl_->take_lines(&lines);
      impl_->step();
      overflows_ = overflows;
      lines_ = lines;
    }
  });
}

void GrblPeer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  impl_->port.reset();
}

void GrblPeer::inject(Fault f, int count) {
  std::lock_guard lock(impl_->mutex);
  impl_->faults.emplace_back(f, count);
}

}  // namespace gantry::sim::peers
