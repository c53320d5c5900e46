#include "sim/peers/gige_camera_peer.h"

#include <arv.h>

#include <atomic>
#include <cstdlib>
#include <optional>
#include <utility>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "sim/peers/pty_pair.h"
#include "sim/sim_camera.h"

namespace gantry::sim::peers {
namespace {

// The PFNC codes of the formats served, as Aravis names them (arvenums.h, after the GenICam Pixel Format
// Naming Convention 2.x): the peer's own table, not the driver's.
constexpr std::pair<hw::PixelFormat, ArvPixelFormat> kPfnc[] = {
    {hw::PixelFormat::mono8, ARV_PIXEL_FORMAT_MONO_8},         {hw::PixelFormat::mono12, ARV_PIXEL_FORMAT_MONO_12},
    {hw::PixelFormat::mono16, ARV_PIXEL_FORMAT_MONO_16},       {hw::PixelFormat::bayer_rg8, ARV_PIXEL_FORMAT_BAYER_RG_8},
    {hw::PixelFormat::bayer_rg12, ARV_PIXEL_FORMAT_BAYER_RG_12}, {hw::PixelFormat::bayer_rg16, ARV_PIXEL_FORMAT_BAYER_RG_16},
};

ArvPixelFormat pfnc_of(hw::PixelFormat f) {
  for (const auto& [format, code] : kPfnc)
    if (format == f) return code;
  std::abort();  // every hw::PixelFormat is in the table
}

std::optional<hw::PixelFormat> format_of(ArvPixelFormat code) {
  for (const auto& [format, c] : kPfnc)
    if (c == code) return format;
  return std::nullopt;
}

// Aravis's fake-camera description with the 12- and 16-bit PFNC formats added to PixelFormat.
std::string genicam_with_more_formats() {
  ArvFakeCamera* probe = arv_fake_camera_new("probe");
  std::size_t size = 0;
  const char* xml = arv_fake_camera_get_genicam_xml(probe, &size);
  std::string s(xml, size);
  g_object_unref(probe);
  const std::string anchor = "<pValue>PixelFormatRegister</pValue>";
  const auto at = s.find(anchor);
  if (at == std::string::npos) throw std::runtime_error("gige peer: Aravis's fake camera has no PixelFormatRegister");
  std::string entries;
  for (const auto f : {hw::PixelFormat::mono12, hw::PixelFormat::bayer_rg12, hw::PixelFormat::bayer_rg16})
    entries += std::string("<EnumEntry Name=\"") + hw::pixel_format_name(f) + "\" NameSpace=\"Standard\"><Value>" +
               std::to_string(pfnc_of(f)) + "</Value></EnumEntry>\n\t\t";
  s.insert(at, entries);
  return s;
}

}  // namespace

struct GigeCameraPeer::Impl {
  std::string address, serial;
  std::shared_ptr<SimCamera> sensor;
  CameraConfig camera;
  double gain_db_per_raw = 1;
  std::unique_ptr<TempDir> dir;
  ArvGvFakeCamera* gv = nullptr;
  std::atomic<long> frames{0};
  bool slow_fill_reported = false;

  static void fill(ArvBuffer* buffer, void* data, guint32 exposure_us, guint32 gain, ArvPixelFormat pixel_format) {
    auto* self = static_cast<Impl*>(data);
    const auto format = format_of(pixel_format);
    const hw::Region r{arv_buffer_get_image_x(buffer), arv_buffer_get_image_y(buffer), arv_buffer_get_image_width(buffer),
                       arv_buffer_get_image_height(buffer)};
    auto* out = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
    if (!format || !out || r.width <= 0 || r.height <= 0 || r.x + r.width > self->camera.width_px ||
        r.y + r.height > self->camera.height_px)
      return;
    const long id = ++self->frames;
    const auto t0 = std::chrono::steady_clock::now();
    const hw::Frame f = self->sensor->capture(r, exposure_us, gain * self->gain_db_per_raw, *format, static_cast<std::uint64_t>(id));
    const double fill_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (fill_s > 1.0 && !self->slow_fill_reported) {
      self->slow_fill_reported = true;
      std::fprintf(stderr,
                   "gige peer %s: frame %ld (%dx%d) took %.2f s to render; the fake camera answers no GVCP meanwhile "
                   "and drops its controller after its 3 s heartbeat timeout\n",
                   self->address.c_str(), id, r.width, r.height, fill_s);
    }
    // PFNC: Mono12/16 and BayerRG12/16 (unpacked) are 16-bit little-endian containers, 8-bit ones one byte.
    const bool wide = hw::pixel_format_bits(*format) > 8;
    for (std::size_t i = 0; i < f.pixels.size(); ++i) {
      if (wide) {
        out[2 * i] = static_cast<std::uint8_t>(f.pixels[i] & 0xff);
        out[2 * i + 1] = static_cast<std::uint8_t>(f.pixels[i] >> 8);
      } else {
        out[i] = static_cast<std::uint8_t>(f.pixels[i]);
      }
    }
  }
};

GigeCameraPeer::GigeCameraPeer(std::string address, std::string serial, std::shared_ptr<SimCamera> sensor,
                               const CameraConfig& camera, double gain_db_per_raw)
    : impl_(std::make_unique<Impl>()) {
  impl_->address = std::move(address);
  impl_->serial = std::move(serial);
  impl_->sensor = std::move(sensor);
  impl_->camera = camera;
  impl_->gain_db_per_raw = gain_db_per_raw;
  impl_->sensor->connect().ok();
}

GigeCameraPeer::~GigeCameraPeer() { stop(); }

void GigeCameraPeer::start() {
  if (impl_->gv) return;
  impl_->dir = std::make_unique<TempDir>("gantry-gige");
  const auto xml = impl_->dir->path() / "camera.xml";
  std::ofstream(xml) << genicam_with_more_formats();
  impl_->gv = arv_gv_fake_camera_new_full(impl_->address.c_str(), impl_->serial.c_str(), xml.c_str());
  if (!impl_->gv || !arv_gv_fake_camera_is_running(impl_->gv)) {
    if (impl_->gv) g_clear_object(&impl_->gv);
    throw std::runtime_error("gige peer: the fake camera cannot serve on " + impl_->address +
                             " (is another GigE Vision camera using its port 3956?)");
  }
  ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(impl_->gv);
  const auto& c = impl_->camera;
  arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_SENSOR_WIDTH, static_cast<guint32>(c.width_px));
  arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_SENSOR_HEIGHT, static_cast<guint32>(c.height_px));
  arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_WIDTH, static_cast<guint32>(std::min(c.width_px, 512)));
  arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT, static_cast<guint32>(std::min(c.height_px, 512)));
  arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT, pfnc_of(pixel_format_of(c)));
  // The fake camera serves a software trigger at the next tick of this clock, and between ticks it
  // polls its sockets with a timeout in whole milliseconds (arvgvfakecamera.c, _thread): the last
  // millisecond before each tick it spins. At 1 kHz that is a core for as long as the stream runs,
  // which slowed the work sharing the machine's cores by a tenth (docs/benchmarks.md, "Protocol dry
  // runs"); at 200 Hz a trigger waits 2.5 ms on average and the spin is a fifth of a core.
  arv_fake_camera_set_trigger_frequency(fake, 200.0);
  arv_fake_camera_set_fill_pattern(fake, &Impl::fill, impl_.get());
}

void GigeCameraPeer::stop() {
  if (impl_->gv) g_clear_object(&impl_->gv);
  impl_->dir.reset();
}

void GigeCameraPeer::set_lost_packet_ratio(double ratio) {
  if (impl_->gv) g_object_set(impl_->gv, "gvsp-lost-ratio", ratio, nullptr);
}

long GigeCameraPeer::frames() const { return impl_->frames.load(); }

bool GigeCameraPeer::acquiring() const {
  return impl_->gv && arv_fake_camera_get_acquisition_status(arv_gv_fake_camera_get_fake_camera(impl_->gv)) != 0;
}

hw::Region GigeCameraPeer::window() const {
  if (!impl_->gv) return {};
  ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(impl_->gv);
  guint32 v[4] = {0, 0, 0, 0};
  const guint32 at[4] = {ARV_FAKE_CAMERA_REGISTER_X_OFFSET, ARV_FAKE_CAMERA_REGISTER_Y_OFFSET, ARV_FAKE_CAMERA_REGISTER_WIDTH,
                         ARV_FAKE_CAMERA_REGISTER_HEIGHT};
  for (int i = 0; i < 4; ++i) arv_fake_camera_read_register(fake, at[i], &v[i]);
  return {static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]), static_cast<int>(v[3])};
}

}  // namespace gantry::sim::peers
