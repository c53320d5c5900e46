#include "drivers/aravis_camera.h"

#include <arv.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "drivers/pixel_unpack.h"
#include "../text.h"

namespace gantry::drivers {
namespace {

constexpr const char* kCameraDevice = "camera";
constexpr guint64 kGvcpCapabilityRegister = 0x0934;     // GigE Vision bootstrap: GVCP capability
constexpr guint32 kGvcpCapabilityPacketResend = 1u << 2;  // ... PACKETRESEND answered

// A kernel limit on socket receive buffers, from /proc/sys/net/core (bytes; `fallback` when unreadable),
// read once per camera.
long kernel_limit(const char* name, long fallback) {
  std::FILE* f = std::fopen((std::string("/proc/sys/net/core/") + name).c_str(), "r");
  if (!f) return fallback;
  long v = 0;
  const bool ok = std::fscanf(f, "%ld", &v) == 1 && v > 0;
  std::fclose(f);
  return ok ? v : fallback;
}
std::string bound(double v) { return shortest(v); }

// Takes an Aravis error: its message, or nullopt when there was none.
std::optional<std::string> take(GError*& e) {
  if (!e) return std::nullopt;
  std::string m = e->message;
  g_clear_error(&e);
  return m;
}

class AravisCamera final : public hw::Camera {
 public:
  AravisCamera(const AravisCameraOptions& o, std::shared_ptr<hw::Clock> clock)
      : o_(o), clock_(std::move(clock)), rmem_default_(kernel_limit("rmem_default", 212992)), rmem_max_(kernel_limit("rmem_max", 0)) {}
  ~AravisCamera() override {
    std::lock_guard lock(mutex_);
    drop();
  }

  hw::Status connect() override {
    std::lock_guard lock(mutex_);
    if (cam_) {
      GError* e = nullptr;
      gint w = 0, h = 0;
      arv_camera_get_sensor_size(cam_, &w, &h, &e);
      if (!take(e)) return {};
      drop();
    }
    return open();
  }

  hw::Result<hw::DeviceInfo> info() override {
    std::lock_guard lock(mutex_);
    if (!cam_) return fault(hw::FaultKind::disconnected, "not connected");
    GError* e = nullptr;
    hw::DeviceInfo d;
    auto str = [&](const char* v) { return std::string(v ? v : ""); };
    d.vendor = str(arv_camera_get_vendor_name(cam_, &e));
    d.model = str(arv_camera_get_model_name(cam_, &e));
    d.serial = str(arv_camera_get_device_serial_number(cam_, &e));
    if (const auto m = take(e)) return lost(*m);
    if (arv_camera_is_feature_available(cam_, "DeviceVersion", &e)) d.firmware = str(arv_camera_get_string(cam_, "DeviceVersion", &e));
    take(e);
    d.link = "aravis " + str(arv_camera_get_device_id(cam_, &e)) + (ARV_IS_GV_DEVICE(arv_camera_get_device(cam_)) ? " (GigE Vision)" : "");
    take(e);
    return d;
  }

  hw::Result<hw::CameraLimits> limits() override {
    std::lock_guard lock(mutex_);
    if (!cam_) return fault(hw::FaultKind::disconnected, "not connected");
    return limits_;
  }

  hw::Status set_exposure_us(double us) override {
    std::lock_guard lock(mutex_);
    if (!cam_) return fault(hw::FaultKind::disconnected, "not connected");
    if (!(us >= limits_.exposure_min_us && us <= limits_.exposure_max_us))
      return fault(hw::FaultKind::invalid_argument, "ExposureTime " + fixed(us, 3) + " us outside [" + bound(limits_.exposure_min_us) +
                                                        ", " + bound(limits_.exposure_max_us) + "]");
    if (us == exposure_us_) return {};
    GError* e = nullptr;
    arv_camera_set_exposure_time(cam_, us, &e);
    if (const auto m = take(e)) return lost("setting ExposureTime: " + *m);
    exposure_us_ = us;
    return {};
  }

  hw::Status set_gain_db(double db) override {
    std::lock_guard lock(mutex_);
    if (!cam_) return fault(hw::FaultKind::disconnected, "not connected");
    if (!(db >= limits_.gain_min_db && db <= limits_.gain_max_db))
      return fault(hw::FaultKind::invalid_argument, "Gain " + fixed(db, 3) + " dB outside [" + bound(limits_.gain_min_db) + ", " +
                                                        bound(limits_.gain_max_db) + "]");
    GError* e = nullptr;
    arv_camera_set_gain(cam_, db / o_.gain_db_per_unit, &e);
    if (const auto m = take(e)) return lost("setting Gain: " + *m);
    gain_db_ = db;
    return {};
  }

  hw::Status set_region(const hw::Region& r) override {
    std::lock_guard lock(mutex_);
    if (!cam_) return fault(hw::FaultKind::disconnected, "not connected");
    const auto& l = limits_;
    const std::string text = std::to_string(r.width) + "x" + std::to_string(r.height) + "+" + std::to_string(r.x) + "+" + std::to_string(r.y);
    if (r.x < 0 || r.y < 0 || r.width < 1 || r.height < 1 || r.x + r.width > l.width_px || r.y + r.height > l.height_px)
      return fault(hw::FaultKind::invalid_argument,
                   "region " + text + " outside the sensor " + std::to_string(l.width_px) + "x" + std::to_string(l.height_px));
    if (r.x % l.offset_step_px || r.y % l.offset_step_px || r.width % l.size_step_px || r.height % l.size_step_px)
      return fault(hw::FaultKind::invalid_argument, "region " + text + ": offsets must be multiples of " + std::to_string(l.offset_step_px) +
                                                        " and sizes of " + std::to_string(l.size_step_px));
    // Width and Height are locked while the camera acquires (GenICam SFNC, TLParamsLocked): a new
    // window stops and restarts acquisition. One inside the camera's window, and not much smaller,
    // is cut from its frames instead.
    if (reusable(r)) {
      requested_ = r;
      return {};
    }
    const hw::Region c = widened(r);
    stop_stream();
    GError* e = nullptr;
    arv_camera_set_region(cam_, c.x, c.y, c.width, c.height, &e);
    if (const auto m = take(e)) return lost("setting the region: " + *m);
    gint x = 0, y = 0, w = 0, h = 0;
    arv_camera_get_region(cam_, &x, &y, &w, &h, &e);
    if (const auto m = take(e)) return lost("reading the region back: " + *m);
    if (x != c.x || y != c.y || w != c.width || h != c.height) {
      std::string asked = "region " + text;
      if (!(c == r))
        asked.append(" (window ").append(std::to_string(c.width)).append("x").append(std::to_string(c.height)).append("+")
            .append(std::to_string(c.x)).append("+").append(std::to_string(c.y)).append(")");
      return fault(hw::FaultKind::invalid_argument, asked + " set, but the camera holds " + std::to_string(w) + "x" +
                                                        std::to_string(h) + "+" + std::to_string(x) + "+" + std::to_string(y));
    }
    region_ = c;
    requested_ = r;
    return {};
  }

  hw::Status set_pixel_format(hw::PixelFormat f) override {
    std::lock_guard lock(mutex_);
    if (!cam_) return fault(hw::FaultKind::disconnected, "not connected");
    if (std::find(limits_.formats.begin(), limits_.formats.end(), f) == limits_.formats.end()) {
      std::string offered;
      for (const auto g : limits_.formats) offered += (offered.empty() ? "" : ", ") + std::string(hw::pixel_format_name(g));
      return fault(hw::FaultKind::invalid_argument, std::string("pixel format ") + hw::pixel_format_name(f) +
                                                        " not offered by this camera (it offers " + (offered.empty() ? "none of Mono8/12/16, BayerRG8/12/16" : offered) + ")");
    }
    if (format_ && *format_ == f) return {};
    stop_stream();
    GError* e = nullptr;
    arv_camera_set_pixel_format(cam_, pfnc_code(f), &e);
    if (const auto m = take(e)) return lost("setting PixelFormat: " + *m);
    format_ = f;
    return {};
  }

  hw::Status trigger() override {
    std::lock_guard lock(mutex_);
    if (!cam_) return fault(hw::FaultKind::disconnected, "not connected");
    if (auto s = start_stream(); !s) return s;
    return fire();
  }

  hw::Result<hw::Frame> grab(double timeout_s) override {
    std::lock_guard lock(mutex_);
    struct Publish {
      AravisCamera* c;
      ~Publish() { c->publish(); }
    } publish_on_return{this};
    if (!cam_) return fault(hw::FaultKind::disconnected, "not connected");
    if (!stream_ || !triggered_) return fault(hw::FaultKind::not_ready, "no frame triggered");
    int retries = o_.frame_retries;
    auto deadline = std::make_unique<hw::Deadline>(*clock_, timeout_s, o_.transport_latency_s);
    while (true) {
      ArvBuffer* b = arv_stream_timeout_pop_buffer(stream_, 10000);
      if (!b) {
        if (!deadline->expired()) continue;
        ++stats_.dropped;
        if (retries-- <= 0) {
          triggered_ = false;
          return fault(hw::FaultKind::timeout, "no frame within " + fixed(timeout_s, 3) + " s (" + std::to_string(o_.frame_retries) +
                                                   " triggered again; " + std::to_string(stats_.dropped) + " dropped so far)");
        }
        ++stats_.retried;
        if (auto s = fire(); !s) return s.fault();
        deadline = std::make_unique<hw::Deadline>(*clock_, timeout_s, o_.transport_latency_s);
        continue;
      }
      auto frame = take_frame(b);
      arv_stream_push_buffer(stream_, b);
      if (frame) {
        triggered_ = false;
        ++stats_.frames;
        return frame;
      }
      ++stats_.incomplete;
      if (retries-- <= 0) {
        triggered_ = false;
        return fault(hw::FaultKind::corrupt_data, frame.fault().message + " (after " + std::to_string(o_.frame_retries) + " retries)");
      }
      ++stats_.retried;
      if (auto s = fire(); !s) return s.fault();
      deadline = std::make_unique<hw::Deadline>(*clock_, timeout_s, o_.transport_latency_s);
    }
  }

  hw::Status standby() override {
    std::lock_guard lock(mutex_);
    if (!cam_ || !stream_) return {};
    if (const auto m = stop_stream()) return lost("stopping acquisition: " + *m);
    return {};
  }

  // From the copy published after every grab: never waits for a grab in progress (the service's
  // status asks while a scan runs).
  hw::Result<hw::CameraStats> stats() override {
    std::lock_guard lock(published_mutex_);
    return published_;
  }

 private:
  hw::Fault fault(hw::FaultKind k, const std::string& m) const { return {k, kCameraDevice, m}; }
  // An Aravis call failed: the control channel is gone (the next connect() reopens).
  hw::Fault lost(const std::string& m) {
    drop();
    return fault(hw::FaultKind::disconnected, m);
  }

  void publish() {
    const auto s = with_stream(stats_);
    std::lock_guard lock(published_mutex_);
    published_ = s;
  }

  // The stream's packet counts (Aravis's stream infos) added to those of the streams before it.
  hw::CameraStats with_stream(hw::CameraStats s) const {
    const auto now = stream_counts();
    s.packets_received += now[0] - primed_[0];
    s.packets_missing += now[1] - primed_[1];
    s.resend_requests += now[2] - primed_[2];
    s.packets_resent += now[3] - primed_[3];
    return s;
  }

  // The current stream's packets received, missing, resend requests, resent (zero without a GigE stream).
  std::array<std::uint64_t, 4> stream_counts() const {
    if (!stream_ || !ARV_IS_GV_STREAM(stream_)) return {0, 0, 0, 0};
    std::array<std::uint64_t, 4> c{};
    const char* names[4] = {"n_received_packets", "n_missing_packets", "n_resend_requests", "n_resent_packets"};
    for (int i = 0; i < 4; ++i) c[i] = arv_stream_get_info_uint64_by_name(stream_, names[i]);
    return c;
  }

  // Missing packets are asked for again: configured so, and offered by the camera.
  bool resend() const { return o_.packet_resend && stats_.resend_supported; }

  // Why a frame came incomplete, from the stream's counts, and what would help.
  std::string incomplete_reason(ArvBufferStatus status) const {
    const auto s = with_stream(stats_);
    std::string m = "frame incomplete (Aravis buffer status " + std::to_string(static_cast<int>(status)) + "; " +
                    std::to_string(s.packets_missing) + " packets missing of " + std::to_string(s.packets_received + s.packets_missing) +
                    ", " + std::to_string(s.resend_requests) + " resend requests, " + std::to_string(s.packets_resent) + " resent";
    if (wanted_buffer_bytes_ > s.socket_buffer_bytes)
      m += "; the receive buffer is capped at " + std::to_string(s.socket_buffer_bytes) + " bytes by net.core.rmem_max, below the " +
           std::to_string(wanted_buffer_bytes_) + " asked for: raise it (sysctl net.core.rmem_max=" + std::to_string(wanted_buffer_bytes_) + ")";
    if (!o_.packet_resend) return m + "): packet resend is off; set /camera/backend/packet_resend to true";
    if (!s.resend_supported)
      return m + "): the camera does not offer packet resend (its GVCP capability register 0x0934 says so); lower the loss on the "
                 "link (a dedicated network interface, jumbo frames), or raise /camera/backend/frame_retries";
    if (s.resend_requests > 0 && s.packets_resent == 0)
      return m + "): the camera does not answer packet resend requests; lower the loss on the link (a dedicated network "
                 "interface, jumbo frames), or raise /camera/backend/frame_retries";
    return m + "): raise /camera/backend/frame_retries, or lower /camera/backend/packet_size";
  }

  static bool inside(const hw::Region& a, const hw::Region& b) {
    return a.x >= b.x && a.y >= b.y && a.x + a.width <= b.x + b.width && a.y + a.height <= b.y + b.height;
  }

  // Whether the camera's window serves r: r inside it, and it at most four times r's area or within
  // twice the margin of r on every side.
  bool reusable(const hw::Region& r) const {
    if (region_.width <= 0 || !inside(r, region_)) return false;
    if (4L * r.width * r.height >= 1L * region_.width * region_.height) return true;
    const int m = 2 * o_.region_margin_px;
    return m > 0 && inside(region_, {r.x - m, r.y - m, r.width + 2 * m, r.height + 2 * m});
  }

  // r grown by region_margin_px on each side, on the camera's increments and within its sensor; r
  // itself where that cannot hold it.
  hw::Region widened(const hw::Region& r) const {
    const int m = o_.region_margin_px, os = limits_.offset_step_px, ss = limits_.size_step_px;
    if (m <= 0) return r;
    const int x0 = std::max(0, r.x - m) / os * os, y0 = std::max(0, r.y - m) / os * os;
    auto size = [ss](int from, int to, int sensor) { return std::min((to - from + ss - 1) / ss * ss, (sensor - from) / ss * ss); };
    const hw::Region c{x0, y0, size(x0, r.x + r.width + m, limits_.width_px), size(y0, r.y + r.height + m, limits_.height_px)};
    return inside(r, c) ? c : r;
  }

  // The requested window of a frame of the camera's (larger) window.
  void crop(hw::Frame& f) const {
    if (f.region == requested_ || !inside(requested_, f.region)) return;
    std::vector<std::uint16_t> out(static_cast<std::size_t>(requested_.width) * static_cast<std::size_t>(requested_.height));
    for (int y = 0; y < requested_.height; ++y) {
      const auto from = f.pixels.begin() + static_cast<std::ptrdiff_t>(y + requested_.y - f.region.y) * f.region.width +
                        (requested_.x - f.region.x);
      std::copy(from, from + requested_.width, out.begin() + static_cast<std::ptrdiff_t>(y) * requested_.width);
    }
    f.pixels = std::move(out);
    f.region = requested_;
  }

  hw::Result<hw::Frame> take_frame(ArvBuffer* b) {
    const ArvBufferStatus status = arv_buffer_get_status(b);
    if (status != ARV_BUFFER_STATUS_SUCCESS) return fault(hw::FaultKind::corrupt_data, incomplete_reason(status));
    const auto format = from_pfnc_code(arv_buffer_get_image_pixel_format(b));
    if (!format) return fault(hw::FaultKind::corrupt_data, "frame in an unexpected pixel format");
    hw::Frame f;
    f.region = {arv_buffer_get_image_x(b), arv_buffer_get_image_y(b), arv_buffer_get_image_width(b), arv_buffer_get_image_height(b)};
    f.format = *format;
    std::size_t size = 0;
    const auto* data = static_cast<const std::uint8_t*>(arv_buffer_get_data(b, &size));
    if (const auto why = unpack_pixels(data, size, f.region.width, f.region.height, *format, &f.pixels))
      return fault(hw::FaultKind::corrupt_data, "frame " + std::to_string(arv_buffer_get_frame_id(b)) + ": " + *why);
    std::uint64_t lost_frames = 0;
    f.id = counter_.next(arv_buffer_get_frame_id(b), &lost_frames);
    stats_.dropped += lost_frames;
    f.exposure_us = exposure_us_;
    f.gain_db = gain_db_;
    f.timestamp_s = clock_->now_s();
    crop(f);
    f.checksum = hw::frame_checksum(f.pixels);
    return f;
  }

  hw::Status fire() {
    GError* e = nullptr;
    arv_camera_software_trigger(cam_, &e);
    if (const auto m = take(e)) return lost("software trigger: " + *m);
    triggered_ = true;
    return {};
  }

  hw::Status start_stream() {
    if (stream_) return {};
    GError* e = nullptr;
    stream_ = arv_camera_create_stream(cam_, nullptr, nullptr, &e);
    if (const auto m = take(e)) return lost("creating the stream: " + *m);
    const guint payload = arv_camera_get_payload(cam_, &e);
    if (const auto m = take(e)) return lost("reading PayloadSize: " + *m);
    // A receive buffer of a few frames: AUTO sizes it to one payload, which drops packets of small
    // frames that arrive back to back.
    const bool gv = ARV_IS_GV_STREAM(stream_);
    if (gv) {
      wanted_buffer_bytes_ = static_cast<long>(std::min<guint>(std::max<guint>(4 * payload, 1u << 20), 1u << 30));
      g_object_set(stream_, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED, "socket-buffer-size", static_cast<gint>(wanted_buffer_bytes_),
                   "packet-resend", resend() ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS : ARV_GV_STREAM_PACKET_RESEND_NEVER, nullptr);
      // The kernel grants at most net.core.rmem_max (setsockopt clamps it without an error).
      stats_.socket_buffer_bytes = static_cast<int>(rmem_max_ > 0 ? std::min(wanted_buffer_bytes_, rmem_max_) : wanted_buffer_bytes_);
      stats_.packet_resend = resend();
    }
    for (int i = 0; i < o_.buffers; ++i) arv_stream_push_buffer(stream_, arv_buffer_new_allocate(payload));
    arv_camera_start_acquisition(cam_, &e);
    if (const auto m = take(e)) return lost("starting acquisition: " + *m);
    // Aravis 0.8 enlarges the socket buffer when the first frame of a stream begins to arrive
    // (arvgvstream.c, _update_socket): a first frame larger than the default buffer overflows it on a
    // fast link. One frame primes the stream and is set aside; its id goes to the frame counter.
    if (gv && static_cast<long>(payload) > rmem_default_) {
      if (auto s = fire(); !s) return s;
      triggered_ = false;
      if (ArvBuffer* b = arv_stream_timeout_pop_buffer(stream_, static_cast<guint64>(std::max(1.0, o_.transport_latency_s) * 1e6))) {
        std::uint64_t ignored = 0;
        if (const auto id = arv_buffer_get_frame_id(b); id != 0) counter_.next(id, &ignored);
        arv_stream_push_buffer(stream_, b);
      }
      primed_ = stream_counts();  // the priming frame's packets are not the link's
    }
    return {};
  }

  // What failed in AcquisitionStop, if anything; the stream is let go either way.
  std::optional<std::string> stop_stream() {
    if (!stream_) return std::nullopt;
    stats_ = with_stream(stats_);  // the packet counts of this stream are kept
    primed_ = {0, 0, 0, 0};
    GError* e = nullptr;
    if (cam_) arv_camera_stop_acquisition(cam_, &e);
    auto failed = take(e);
    g_clear_object(&stream_);
    triggered_ = false;
    return failed;
  }

  void drop() {
    stop_stream();
    g_clear_object(&cam_);
  }

  // Finds the camera (by serial: through discovery), sets the transport, binning and trigger, reads
  // the ranges.
  hw::Status open() {
    std::string id = o_.id;
    if (!o_.serial.empty() && !o_.address.empty()) id = o_.address;
    if (!o_.serial.empty() && o_.address.empty()) {
      arv_update_device_list();
      std::string seen;
      for (unsigned i = 0; i < arv_get_n_devices(); ++i) {
        const char* serial = arv_get_device_serial_nbr(i);
        seen += (seen.empty() ? "" : ", ") + std::string(serial ? serial : "?");
        if (serial && o_.serial == serial) id = arv_get_device_id(i);
      }
      if (id.empty())
        return fault(hw::FaultKind::disconnected, "no camera with serial number " + o_.serial + " found (seen: " +
                                                      (seen.empty() ? "none" : seen) + ")");
    }
    GError* e = nullptr;
    cam_ = arv_camera_new(id.c_str(), &e);
    if (const auto m = take(e)) {
      g_clear_object(&cam_);
      return fault(hw::FaultKind::disconnected, "cannot open camera \"" + id + "\": " + *m);
    }
    if (!o_.serial.empty()) {
      const char* serial = arv_camera_get_device_serial_number(cam_, &e);
      const std::string got = serial ? serial : "";
      if (const auto m = take(e)) return lost("reading the serial number: " + *m);
      if (got != o_.serial) {
        drop();
        return fault(hw::FaultKind::failed, "the camera at " + id + " has serial number " + got + ", not " + o_.serial);
      }
    }
    if (arv_camera_is_gv_device(cam_)) {
      if (!o_.packet_socket) arv_camera_gv_set_stream_options(cam_, ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
      if (o_.packet_size > 0) {
        arv_camera_gv_set_packet_size(cam_, o_.packet_size, &e);
        if (const auto m = take(e)) return lost("setting the packet size " + std::to_string(o_.packet_size) + ": " + *m);
      } else {
        arv_camera_gv_auto_packet_size(cam_, &e);  // a camera that cannot test packets keeps its own size
        take(e);
      }
      stats_.packet_size = static_cast<int>(arv_camera_gv_get_packet_size(cam_, &e));
      take(e);
      // GigE Vision bootstrap register 0x0934, GVCP capability: bit value 1 << 2 says the camera
      // answers PACKETRESEND (Aravis's arvgvcpprivate.h, ARV_GVBS_GVCP_CAPABILITY_*). A host asks
      // for resends only from a camera that says it answers them.
      guint32 capability = 0;
      arv_device_read_register(arv_camera_get_device(cam_), kGvcpCapabilityRegister, &capability, &e);
      stats_.resend_supported = !take(e) && (capability & kGvcpCapabilityPacketResend) != 0;
    }
    if (o_.binning_x != 1 || o_.binning_y != 1) {
      gint lo = 1, hi = 1;
      arv_camera_get_x_binning_bounds(cam_, &lo, &hi, &e);
      take(e);
      if (o_.binning_x < lo || o_.binning_x > hi)
        return fault(hw::FaultKind::invalid_argument, "binning " + std::to_string(o_.binning_x) + " outside the camera's [" +
                                                          std::to_string(lo) + ", " + std::to_string(hi) + "]");
      arv_camera_get_y_binning_bounds(cam_, &lo, &hi, &e);
      take(e);
      if (o_.binning_y < lo || o_.binning_y > hi)
        return fault(hw::FaultKind::invalid_argument, "vertical binning " + std::to_string(o_.binning_y) + " outside the camera's [" +
                                                          std::to_string(lo) + ", " + std::to_string(hi) + "]");
      arv_camera_set_binning(cam_, o_.binning_x, o_.binning_y, &e);
      if (const auto m = take(e)) return lost("setting the binning: " + *m);
    }
    arv_camera_set_acquisition_mode(cam_, ARV_ACQUISITION_MODE_CONTINUOUS, &e);
    take(e);
    if (!arv_camera_is_software_trigger_supported(cam_, &e)) {
      take(e);
      return fault(hw::FaultKind::failed, "the camera has no software trigger");
    }
    arv_camera_set_trigger(cam_, "Software", &e);
    if (const auto m = take(e)) return lost("setting the software trigger: " + *m);
    publish();
    return read_limits();
  }

  hw::Status read_limits() {
    GError* e = nullptr;
    hw::CameraLimits l;
    gint lo = 0, hi = 0;
    arv_camera_get_width_bounds(cam_, &lo, &hi, &e);
    l.width_px = hi;
    arv_camera_get_height_bounds(cam_, &lo, &hi, &e);
    l.height_px = hi;
    const gint xi = arv_camera_get_x_offset_increment(cam_, &e), wi = arv_camera_get_width_increment(cam_, &e);
    if (const auto m = take(e)) return lost("reading the region ranges: " + *m);
    l.offset_step_px = std::max(1, xi);
    l.size_step_px = std::max(1, wi);
    arv_camera_get_exposure_time_bounds(cam_, &l.exposure_min_us, &l.exposure_max_us, &e);
    if (const auto m = take(e)) return lost("reading the exposure range: " + *m);
    double glo = 0, ghi = 0;
    if (arv_camera_is_gain_available(cam_, &e)) arv_camera_get_gain_bounds(cam_, &glo, &ghi, &e);
    if (const auto m = take(e)) return lost("reading the gain range: " + *m);
    l.gain_min_db = glo * o_.gain_db_per_unit;
    l.gain_max_db = ghi * o_.gain_db_per_unit;
    guint n = 0;
    const char** names = arv_camera_dup_available_pixel_formats_as_strings(cam_, &n, &e);
    if (const auto m = take(e)) return lost("reading the pixel formats: " + *m);
    for (guint i = 0; i < n; ++i)
      if (const auto f = hw::pixel_format_from_name(names[i])) l.formats.push_back(*f);
    g_free(names);
    exposure_us_ = arv_camera_get_exposure_time(cam_, &e);
    take(e);
    limits_ = l;
    region_ = requested_ = {};
    format_.reset();
    return {};
  }

  AravisCameraOptions o_;
  std::shared_ptr<hw::Clock> clock_;
  std::mutex mutex_;
  ArvCamera* cam_ = nullptr;
  ArvStream* stream_ = nullptr;
  hw::CameraLimits limits_;
  hw::Region region_;     // the camera's window
  hw::Region requested_;  // the window asked for: region_ or inside it (frames are cut to it)
  std::optional<hw::PixelFormat> format_;
  double exposure_us_ = 0, gain_db_ = 0;
  bool triggered_ = false;
  FrameCounter counter_;
  hw::CameraStats stats_;
  std::array<std::uint64_t, 4> primed_{};  // the current stream's counts after its priming frame
  long rmem_default_, rmem_max_;  // the kernel's receive buffer default and cap (0: unknown)
  long wanted_buffer_bytes_ = 0;  // the receive buffer asked of the kernel for the current stream
  std::mutex published_mutex_;
  hw::CameraStats published_;
};

}  // namespace

std::unique_ptr<hw::Camera> make_aravis_camera(const AravisCameraOptions& options, std::shared_ptr<hw::Clock> clock) {
  return std::make_unique<AravisCamera>(options, std::move(clock));
}

}  // namespace gantry::drivers
