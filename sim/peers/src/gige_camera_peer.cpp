#include "sim/peers/gige_camera_peer.h"

#include <arv.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "drivers/pixel_unpack.h"
#include "sim/peers/pty_pair.h"
#include "sim/sim_camera.h"

namespace gantry::sim::peers {
namespace {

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
               std::to_string(drivers::pfnc_code(f)) + "</Value></EnumEntry>\n\t\t";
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
    const auto format = drivers::from_pfnc_code(pixel_format);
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
  arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT, drivers::pfnc_code(pixel_format_of(c)));
  arv_fake_camera_set_trigger_frequency(fake, 1000.0);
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

}  // namespace gantry::sim::peers
