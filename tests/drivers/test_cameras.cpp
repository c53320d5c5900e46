// The Aravis camera driver against Aravis's fake GigE Vision camera: in this process, fed the
// simulated camera's images, and as the stand-alone arv-fake-gv-camera-0.8 the project did not write.
// One camera at a time (GVCP port 3956 on 127.0.0.1): these tests hold the ctest lock "gige".
#include <catch2/catch.hpp>

#include <fstream>

#include <cmath>
#include <thread>

#include "drivers/aravis_camera.h"
#include "drivers/config/aravis_config.h"
#include "drivers/pixel_unpack.h"
#include "gige_rig.h"
#include "sim/peers/gige_camera_peer.h"
#include "sim/sim_camera.h"
#include "subprocess.h"

using Catch::Matchers::Contains;
namespace hw = gantry::hw;
namespace peers = gantry::sim::peers;

using test::GigeRig;
using test::aravis;

namespace {

double mean(const std::vector<std::uint16_t>& v) {
  double s = 0;
  for (auto x : v) s += x;
  return s / v.size();
}

}  // namespace

TEST_CASE("pixel payloads: 8, 12 and 16 bits unpacked, short payloads and 12-bit overflows refused", "[camera]") {
  std::vector<std::uint16_t> out;
  const std::uint8_t mono8[] = {1, 2, 3, 4};
  CHECK(!gantry::drivers::unpack_pixels(mono8, 4, 2, 2, hw::PixelFormat::mono8, &out));
  CHECK(out == std::vector<std::uint16_t>{1, 2, 3, 4});
  const std::uint8_t le[] = {0xff, 0x0f, 0x01, 0x00};
  CHECK(!gantry::drivers::unpack_pixels(le, 4, 2, 1, hw::PixelFormat::bayer_rg12, &out));
  CHECK(out == std::vector<std::uint16_t>{4095, 1});
  const std::uint8_t over[] = {0x00, 0x10, 0x00, 0x00};
  CHECK_THAT(*gantry::drivers::unpack_pixels(over, 4, 2, 1, hw::PixelFormat::mono12, &out), Contains("above the 12-bit maximum 4095"));
  CHECK(!gantry::drivers::unpack_pixels(over, 4, 2, 1, hw::PixelFormat::mono16, &out));
  CHECK_THAT(*gantry::drivers::unpack_pixels(le, 3, 2, 1, hw::PixelFormat::mono16, &out), Contains("payload of 3 bytes"));
  CHECK(gantry::drivers::from_pfnc_code(gantry::drivers::pfnc_code(hw::PixelFormat::bayer_rg16)) == hw::PixelFormat::bayer_rg16);
  CHECK(!gantry::drivers::from_pfnc_code(0x02180014));  // RGB8: not a raw sensor format
}

TEST_CASE("frame ids: 16-bit GigE Vision ids wrap past 65535 to 1 as one increasing count, gaps are lost frames", "[camera]") {
  gantry::drivers::FrameCounter c;
  std::uint64_t lost = 0;
  CHECK(c.next(65534, &lost) == 1);
  CHECK(c.next(65535, &lost) == 2);
  CHECK(c.next(1, &lost) == 3);
  CHECK(lost == 0);
  CHECK(c.next(4, &lost) == 6);
  CHECK(lost == 2);
}

TEST_CASE("aravis + simulated GigE camera: open by serial, ranges from the camera, validated settings", "[camera][gige][loopback]") {
  GigeRig r;
  // The serial number is checked; binning beyond the camera's range is refused with the range.
  const auto other = aravis(nlohmann::json{{"serial", "NOPE"}, {"address", "127.0.0.1"}}, r.sim.clock())->connect();
  REQUIRE(!other);
  CHECK_THAT(other.fault().message, Contains("the camera at 127.0.0.1 has serial number SIMCAM1, not NOPE"));
  const auto binned = aravis(nlohmann::json{{"id", "127.0.0.1"}, {"binning", {32, 1}}}, r.sim.clock())->connect();
  REQUIRE(!binned);
  CHECK_THAT(binned.fault().message, Contains("binning 32 outside the camera's [1, 16]"));
  REQUIRE(r.cam->connect());
  const auto l = r.cam->limits().value();
  CHECK(l.width_px == 1280);
  CHECK(l.height_px == 1024);
  CHECK(l.exposure_min_us == 10);
  CHECK(l.exposure_max_us == 1e7);
  CHECK(l.gain_max_db == 10);
  CHECK(std::find(l.formats.begin(), l.formats.end(), hw::PixelFormat::bayer_rg12) != l.formats.end());
  const auto info = r.cam->info().value();
  CHECK(info.serial == "SIMCAM1");
  CHECK(info.vendor == "Aravis");
  CHECK_THAT(r.cam->set_exposure_us(5).fault().describe(), Contains("camera: invalid argument: ExposureTime 5.000 us outside [10, 1e+07]"));
  CHECK_THAT(r.cam->set_gain_db(12).fault().message, Contains("Gain 12.000 dB outside [0, 10]"));
  CHECK_THAT(r.cam->set_region({1200, 0, 128, 64}).fault().message, Contains("outside the sensor 1280x1024"));
  CHECK(!r.cam->grab(1));  // nothing triggered
  REQUIRE(r.cam->set_pixel_format(hw::PixelFormat::bayer_rg12));
  REQUIRE(r.cam->set_region({600, 480, 64, 48}));
  REQUIRE(r.cam->set_exposure_us(20000));
  REQUIRE(r.cam->set_gain_db(0));
  REQUIRE(r.cam->trigger());
  const auto f = r.cam->grab(2.0);
  REQUIRE(f);
  CHECK(f->region == hw::Region{600, 480, 64, 48});
  CHECK(f->format == hw::PixelFormat::bayer_rg12);
  CHECK(f->pixels.size() == 64u * 48u);
  CHECK(f->checksum == hw::frame_checksum(f->pixels));
  // Light off: the black level (64 DN) and read noise of the simulated sensor.
  CHECK(mean(f->pixels) == Approx(64).margin(3));
}

TEST_CASE("aravis: a region inside the camera's window is cut from its frames, the window kept", "[camera][gige][loopback]") {
  GigeRig r(nlohmann::json{{"serial", "SIMCAM1"}, {"address", "127.0.0.1"}, {"region_margin_px", 32}});
  REQUIRE(r.cam->connect());
  REQUIRE(r.cam->set_pixel_format(hw::PixelFormat::bayer_rg12));
  REQUIRE(r.cam->set_exposure_us(20));
  auto frame = [&](const hw::Region& want) {
    REQUIRE(r.cam->set_region(want));
    REQUIRE(r.cam->trigger());
    const auto f = r.cam->grab(2.0);
    REQUIRE(f);
    CHECK(f->region == want);
    CHECK(f->pixels.size() == static_cast<std::size_t>(want.width) * static_cast<std::size_t>(want.height));
    CHECK(f->checksum == hw::frame_checksum(f->pixels));
    CHECK(mean(f->pixels) == Approx(64).margin(3));  // dark: black level, as in the uncut frame
  };
  frame({606, 486, 68, 52});
  const hw::Region widened{574, 454, 132, 116};  // 32 px more on each side, on the camera's increments
  CHECK(r.peer.window() == widened);
  frame({606, 504, 68, 16});  // a sample's region further out: inside, within twice the margin
  frame({610, 470, 64, 64});
  CHECK(r.peer.window() == widened);
  frame({0, 0, 64, 64});  // elsewhere: the window follows
  CHECK(r.peer.window() == hw::Region{0, 0, 96, 96});
}

TEST_CASE("aravis: standby stops the camera's acquisition, the next trigger starts it again with the settings kept", "[camera][gige][loopback]") {
  GigeRig r;
  REQUIRE(r.cam->connect());
  CHECK(r.cam->standby());  // nothing streams yet: nothing to stop
  const hw::Region want{64, 32, 64, 32};
  REQUIRE(r.cam->set_pixel_format(hw::PixelFormat::mono12));
  REQUIRE(r.cam->set_region(want));
  REQUIRE(r.cam->set_exposure_us(100));
  auto grab = [&] {
    REQUIRE(r.cam->trigger());
    const auto f = r.cam->grab(2.0);
    REQUIRE(f);
    CHECK(f->region == want);
    CHECK(f->exposure_us == Approx(100));
    return f->id;
  };
  const auto first = grab();
  CHECK(r.peer.acquiring());
  REQUIRE(r.cam->standby());
  CHECK(!r.peer.acquiring());
  CHECK(r.cam->standby());  // twice is once
  CHECK(grab() > first);
  CHECK(r.peer.acquiring());
  CHECK(r.cam->stats()->dropped == 0);
}

TEST_CASE("aravis: without a margin the window is the region asked for, and only a quarter smaller is cut", "[camera][gige][loopback]") {
  GigeRig r;
  REQUIRE(r.cam->connect());
  REQUIRE(r.cam->set_pixel_format(hw::PixelFormat::bayer_rg12));
  REQUIRE(r.cam->set_region({600, 480, 64, 64}));
  CHECK(r.peer.window() == hw::Region{600, 480, 64, 64});
  REQUIRE(r.cam->set_region({600, 480, 32, 32}));  // a quarter of the area: cut
  CHECK(r.peer.window() == hw::Region{600, 480, 64, 64});
  REQUIRE(r.cam->trigger());
  const auto f = r.cam->grab(2.0);
  REQUIRE(f);
  CHECK(f->region == hw::Region{600, 480, 32, 32});
  REQUIRE(r.cam->set_region({600, 480, 16, 32}));  // an eighth: the camera is set
  CHECK(r.peer.window() == hw::Region{600, 480, 16, 32});
}

TEST_CASE("aravis: frame ids through the 16-bit wrap, no frame lost", "[camera][gige][loopback]") {
  GigeRig r(nlohmann::json{{"id", "127.0.0.1"}});
  REQUIRE(r.cam->connect());
  REQUIRE(r.cam->set_pixel_format(hw::PixelFormat::bayer_rg12));
  REQUIRE(r.cam->set_region({0, 0, 32, 32}));
  REQUIRE(r.cam->set_exposure_us(20));
  std::uint64_t last = 0;
  for (int i = 0; i < 160; ++i) {  // the fake camera's ids start at 65401
    REQUIRE(r.cam->trigger());
    const auto f = r.cam->grab(2.0);
    INFO("frame " << i << ": " << (f ? std::string("ok") : f.fault().describe()) << " incomplete " << r.cam->stats()->incomplete
                  << " dropped " << r.cam->stats()->dropped << " retried " << r.cam->stats()->retried);
    REQUIRE(f);
    if (i > 0) CHECK(f->id == last + 1);
    last = f->id;
  }
  const auto s = r.cam->stats().value();
  CHECK(s.frames == 160);
  CHECK(s.dropped == 0);
}

TEST_CASE("aravis: lost packets are incomplete frames, retried, a camera that sends nothing is a timeout, not a hang", "[camera][gige][loopback]") {
  GigeRig r(nlohmann::json{{"serial", "SIMCAM1"}, {"address", "127.0.0.1"}, {"frame_retries", 8}, {"transport_latency_s", 0.2}});
  REQUIRE(r.cam->connect());
  REQUIRE(r.cam->set_pixel_format(hw::PixelFormat::bayer_rg12));
  REQUIRE(r.cam->set_region({0, 0, 256, 128}));  // 8 packets of 9000 bytes
  REQUIRE(r.cam->set_exposure_us(20));
  r.peer.set_lost_packet_ratio(0.3);
  // At 30 % loss a frame of 8 packets comes whole 6 % of the time before a retry: grab until the
  // camera has seen a loss, retried and delivered (a few grabs; 6 were once not enough under load).
  int delivered = 0;
  auto s = r.cam->stats().value();
  for (int i = 0; i < 40 && !(delivered > 0 && s.incomplete + s.dropped > 0 && s.retried > 0); ++i) {
    REQUIRE(r.cam->trigger());
    if (r.cam->grab(1.0)) ++delivered;
    s = r.cam->stats().value();
  }
  CHECK(s.incomplete + s.dropped > 0);
  CHECK(s.retried > 0);
  CHECK(delivered > 0);
  r.peer.set_lost_packet_ratio(1.0);
  REQUIRE(r.cam->trigger());
  const auto t0 = std::chrono::steady_clock::now();
  const auto none = r.cam->grab(0.5);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  REQUIRE(!none);
  CHECK((none.fault().kind == hw::FaultKind::timeout || none.fault().kind == hw::FaultKind::corrupt_data));
  CHECK(dt < 9 * (0.2 + 0.5) + 1);
}

TEST_CASE("aravis against the stand-alone arv-fake-gv-camera-0.8: by serial at its address, its ranges, a frame", "[camera][gige][loopback]") {
  const auto log = std::filesystem::temp_directory_path() / "arv-fake-gv-camera-test.log";
  test::Subprocess fake({"arv-fake-gv-camera-0.8", "-i", "127.0.0.1", "-s", "EXT0042"}, log);
  auto cam = aravis(nlohmann::json{{"serial", "EXT0042"}, {"address", "127.0.0.1"}}, std::make_shared<hw::SteadyClock>());
  hw::Status c = test::connect_when_ready([&] { return cam->connect(); });  // until the process listens
  INFO(fake.log());
  REQUIRE(c);
  CHECK(cam->info()->serial == "EXT0042");
  const auto l = cam->limits().value();
  CHECK(l.width_px == 2048);
  const auto no12 = cam->set_pixel_format(hw::PixelFormat::mono12);
  REQUIRE(!no12);
  CHECK_THAT(no12.fault().message, Contains("pixel format Mono12 not offered by this camera (it offers") && Contains("Mono8"));
  REQUIRE(cam->set_pixel_format(hw::PixelFormat::mono8));
  REQUIRE(cam->set_region({0, 0, 256, 256}));
  REQUIRE(cam->set_exposure_us(1000));
  REQUIRE(cam->trigger());
  const auto f = cam->grab(3.0);
  REQUIRE(f);
  CHECK(f->pixels.size() == 256u * 256u);
  CHECK(f->format == hw::PixelFormat::mono8);
  fake.kill();
  const auto gone = cam->trigger();
  REQUIRE(!gone);
  CHECK(gone.fault().kind == hw::FaultKind::disconnected);
}

// Packet loss on the external arv-fake-gv-camera-0.8 (-r: lost packets per thousand), at its full
// frame of 2048 x 2048 Mono8. This camera answers no resend request (Aravis 0.8.26's
// arvgvfakecamera.c handles discovery and register/memory access only) and its GVCP capability
// register says so: the driver asks it for none, and a lossy link gives incomplete frames whose error
// says so and names the settings that would help; at 0 % the frame comes whole, with the stream counts.
TEST_CASE("aravis against arv-fake-gv-camera-0.8 losing packets: no resend from a camera without it, the error names the cause",
          "[camera][gige][loopback]") {
  const int per_thousand = GENERATE(0, 20, 200);
  CAPTURE(per_thousand);
  const auto log = std::filesystem::temp_directory_path() / "arv-fake-gv-camera-loss.log";
  test::Subprocess fake({"arv-fake-gv-camera-0.8", "-i", "127.0.0.1", "-s", "LOSS0001", "-r", std::to_string(per_thousand)}, log);
  auto cam = aravis(nlohmann::json{{"serial", "LOSS0001"}, {"address", "127.0.0.1"}, {"frame_retries", 2}}, std::make_shared<hw::SteadyClock>());
  hw::Status c = test::connect_when_ready([&] { return cam->connect(); });
  REQUIRE(c);
  REQUIRE(cam->set_pixel_format(hw::PixelFormat::mono8));
  REQUIRE(cam->set_region({0, 0, 2048, 2048}));
  REQUIRE(cam->set_exposure_us(1000));
  REQUIRE(cam->trigger());
  const auto f = cam->grab(3.0);
  const auto st = cam->stats().value();
  INFO("received " << st.packets_received << ", missing " << st.packets_missing << ", resend requests " << st.resend_requests
                   << ", resent " << st.packets_resent << ", packet size " << st.packet_size);
  CHECK(!st.resend_supported);
  CHECK(!st.packet_resend);  // configured on, but not offered
  CHECK(st.resend_requests == 0);
  CHECK(st.packet_size > 0);
  long rmem_max = 0;  // the kernel's cap on a receive buffer: what the driver reports as granted
  std::ifstream("/proc/sys/net/core/rmem_max") >> rmem_max;
  CHECK(st.socket_buffer_bytes == std::min<long>(4L * 2048 * 2048, rmem_max));
  CHECK(st.packets_received > 0);
  if (per_thousand == 0 && rmem_max >= 2048L * 2048) {
    REQUIRE(f);
    CHECK(st.packets_missing == 0);
    CHECK(st.incomplete == 0);
  } else if (rmem_max < 2048L * 2048) {
    // A kernel whose receive buffers are capped below one frame (Debian's default net.core.rmem_max
    // is 212,992 bytes) loses the frame on a fast link however good the network: the error says so.
    if (!f) CHECK_THAT(f.fault().message, Contains("sysctl net.core.rmem_max="));
  } else {
    REQUIRE(!f);
    CHECK(f.fault().kind == hw::FaultKind::corrupt_data);
    CHECK(st.incomplete > 0);
    CHECK(st.retried == 2);
    CHECK_THAT(f.fault().message, Contains("the camera does not offer packet resend (its GVCP capability register 0x0934 says so)") &&
                                      Contains("/camera/backend/frame_retries"));
  }
}

// The same camera behind a relay that loses packets and resends them (gige_resend_relay.py, written
// from the GVCP/GVSP wire formats: it offers PACKETRESEND in the capability register, takes the
// camera's stream, loses a share of its data packets and answers resend requests from the frames it
// keeps). Aravis asks for every missing packet again, and full frames of 2048 x 2048 come whole.
TEST_CASE("aravis through a lossy link to a camera that resends: full frames come whole, resends counted", "[camera][gige][loopback]") {
  long rmem_max = 0;
  std::ifstream("/proc/sys/net/core/rmem_max") >> rmem_max;
  if (rmem_max < 2048L * 2048) {
    WARN("net.core.rmem_max " << rmem_max << " holds less than one frame: the kernel, not the link, would lose it");
    return;
  }
  const int per_thousand = GENERATE(0, 20, 200);
  CAPTURE(per_thousand);
  const auto tmp = std::filesystem::temp_directory_path();
  test::Subprocess fake({"arv-fake-gv-camera-0.8", "-i", "127.0.0.1", "-s", "RSND0001"}, tmp / "arv-fake-gv-camera-resend.log");
  test::Subprocess relay({"/usr/bin/python3", std::string(GANTRY_SOURCE_DIR) + "/tests/drivers/gige_resend_relay.py", "--listen", "127.0.0.2",
                          "--camera", "127.0.0.1", "--loss", std::to_string(per_thousand / 1000.0), "--lifetime", "120"},
                         tmp / "gige-resend-relay.log");
  auto cam = aravis(nlohmann::json{{"serial", "RSND0001"}, {"address", "127.0.0.2"}, {"frame_retries", 0}}, std::make_shared<hw::SteadyClock>());
  hw::Status c = test::connect_when_ready([&] { return cam->connect(); });
  INFO(relay.log());
  REQUIRE(c);
  REQUIRE(cam->set_pixel_format(hw::PixelFormat::mono8));
  REQUIRE(cam->set_region({0, 0, 2048, 2048}));
  REQUIRE(cam->set_exposure_us(1000));
  for (int frame = 0; frame < 3; ++frame) {
    REQUIRE(cam->trigger());
    const auto f = cam->grab(5.0);
    INFO("frame " << frame << ": " << (f ? std::string("whole") : f.fault().message));
    REQUIRE(f);
    CHECK(f->pixels.size() == 2048u * 2048u);
  }
  const auto st = cam->stats().value();
  INFO("received " << st.packets_received << ", missing " << st.packets_missing << ", resend requests " << st.resend_requests
                   << ", resent " << st.packets_resent << ", packet size " << st.packet_size);
  CHECK(st.resend_supported);
  CHECK(st.packet_resend);
  CHECK(st.incomplete == 0);
  CHECK(st.retried == 0);  // whole by resends alone: no frame was triggered again
  if (per_thousand == 0) {
    CHECK(st.packets_missing == 0);
    CHECK(st.resend_requests == 0);
  } else {
    CHECK(st.resend_requests > 0);
    CHECK(st.packets_resent > 0);
  }
}
