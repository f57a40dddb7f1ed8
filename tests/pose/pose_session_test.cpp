// The live path: bytes, frames and GPIO edges into one PoseSession.
#include "pose/pose_session.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <filesystem>

#include "pose/drive_replay.hpp"
#include "pose/input_pump.hpp"
#include "sim/drive_synth.hpp"
#include "support/test_data.hpp"

namespace berann {
namespace {

TEST(PoseSession, NmeaBytesInAnySplitGiveTheSamePose) {
  sim::SimConfig c;
  c.multipath_per_min = 0.0;
  Result<sim::SimDrive> drive = sim::synthesize_drive(
      Route{"r", {{43.7384, 7.4246, 0.0}, {43.7384, 7.4346, 0.0}}, 0, {}}, c);
  ASSERT_TRUE(drive.ok()) << drive.error().message;
  PoseSessionConfig config;
  config.origin = GeoPoint{43.7384, 7.4246, 0.0};
  PoseSession whole(config, std::nullopt, std::nullopt);
  PoseSession pieces(config, std::nullopt, std::nullopt);
  double t_end = 0.0;
  for (const auto& [t, s] : drive->nmea) {
    const std::string line = s + "\r\n";
    whole.on_nmea_bytes(t, line);
    for (std::size_t i = 0; i < line.size(); i += 5) pieces.on_nmea_bytes(t, line.substr(i, 5));
    t_end = t;
  }
  const PoseEstimate a = whole.advance_to(t_end);
  const PoseEstimate b = pieces.advance_to(t_end);
  EXPECT_EQ(whole.counts().nmea.parsed, drive->nmea.size());
  EXPECT_EQ(whole.counts().nmea.parsed, pieces.counts().nmea.parsed);
  EXPECT_EQ(a.status, PoseStatus::tracking);
  EXPECT_DOUBLE_EQ(a.pos_enu.x, b.pos_enu.x);
  EXPECT_NEAR(a.pos_enu.x, 805.0, 10.0);  // 0.01 deg of longitude at 43.74 N
  EXPECT_FALSE(a.can_fresh);              // GNSS only
}

TEST(PoseSession, GpioEdgesSetNightReverseAndCountViewPresses) {
  PoseSession s(PoseSessionConfig{}, std::nullopt, std::nullopt);
  s.on_gpio({1.0, GpioLine::day_night, true});
  s.on_gpio({1.1, GpioLine::view_button, true});
  s.on_gpio({1.2, GpioLine::view_button, false});
  s.on_gpio({1.3, GpioLine::view_button, true});
  s.on_gpio({1.4, GpioLine::reverse, true});
  const PoseEstimate& p = s.advance_to(2.0);
  EXPECT_TRUE(p.night);
  EXPECT_TRUE(p.reversing);
  EXPECT_EQ(p.view_presses, 2u);
  EXPECT_EQ(s.counts().gpio_events, 5u);
  EXPECT_EQ(p.status, PoseStatus::no_fix);
}

TEST(PoseSession, CanErrorFramesAreCountedNotDecoded) {
  Result<DbcDatabase> dbc = DbcDatabase::parse(sim::sim_dbc_text(), "sim.dbc");
  ASSERT_TRUE(dbc.ok());
  Result<VehicleCodec> codec = VehicleCodec::create(sim::sim_vehicle_profile(YawSource::yaw_rate), *dbc);
  ASSERT_TRUE(codec.ok());
  PoseSession s(PoseSessionConfig{}, std::move(*codec), std::nullopt);
  CanFrame err;
  err.error = true;
  err.id = 0x1A0;
  s.on_can_frame(1.0, err);
  CanFrame good;
  good.id = 0x1A0;
  good.len = 8;
  s.on_can_frame(1.0, good);
  EXPECT_EQ(s.counts().can_frames, 2u);
  EXPECT_EQ(s.counts().can_error_frames, 1u);
  EXPECT_EQ(s.codec()->counts().frames_used, 1u);
  EXPECT_TRUE(s.advance_to(1.1).can_fresh);
  EXPECT_FALSE(s.advance_to(5.0).can_fresh);  // the signal stopped
  EXPECT_NEAR(s.pose().can_age_s, 4.0, 1e-9);
}

// In-memory sources: what a test or a file-backed twin hands the pump.
struct MemoryBytes final : ByteStream {
  std::string data;
  std::size_t at = 0;
  std::size_t chunk = 7;
  Result<std::size_t> read_some(std::span<char> out) override {
    const std::size_t n = std::min({chunk, out.size(), data.size() - at});
    data.copy(out.data(), n, at);
    at += n;
    return n;
  }
};

struct MemoryCan final : CanFrameSource {
  std::deque<TimedCanFrame> frames;
  CanSourceCounts c;
  Result<std::size_t> read_frames(std::span<TimedCanFrame> out) override {
    std::size_t n = 0;
    while (n < out.size() && !frames.empty()) {
      out[n++] = frames.front();
      frames.pop_front();
    }
    return n;
  }
  const CanSourceCounts& counts() const override { return c; }
};

struct FailingGpio final : GpioEventSource {
  Result<std::size_t> read_events(std::span<GpioEvent>) override {
    return Error{"gpiod_line_event_read: Bad file descriptor"};
  }
};

TEST(InputPump, HandsEverythingWaitingToTheSession) {
  PoseSession s(PoseSessionConfig{}, std::nullopt, std::nullopt);
  MemoryBytes bytes;
  bytes.data = nmea_with_checksum("GPRMC,101500.00,A,4345.000,N,00725.000,E,0.0,,140526,,,A") + "\r\n";
  Result<std::size_t> n = pump_nmea(bytes, s, 1.0);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, bytes.data.size());
  EXPECT_EQ(s.counts().nmea.parsed, 1u);
  MemoryCan can;
  for (int i = 0; i < 100; ++i) can.frames.push_back({0.01 * i, CanFrame{}});
  ASSERT_EQ(*pump_can(can, s), 100u);
  EXPECT_EQ(s.counts().can_frames, 100u);
  FailingGpio gpio;
  Result<std::size_t> g = pump_gpio(gpio, s);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.error().message.find("gpiod_line_event_read"), std::string::npos);
}

TEST(DriveReplay, ARealReceiverLogReplaysGnssOnly) {
  BERANN_REQUIRE_DATA(log, "nmea/gpsd_nl2008u.log");
  const std::string dir = (std::filesystem::temp_directory_path() / "berann_pose_nl2008u").string();
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(log, dir + "/drive.nmea", std::filesystem::copy_options::overwrite_existing);
  Result<DriveReplay> replay = DriveReplay::open(dir);
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  int tracking = 0;
  for (double t = replay->start_time_s(); replay->step_until(t); t += 0.5)
    tracking += replay->pose().status == PoseStatus::tracking;
  const PoseSessionCounts& c = replay->session().counts();
  EXPECT_EQ(c.nmea.parsed, 45u);  // the same counts as parsing the log directly
  EXPECT_EQ(c.nmea.unsupported, 82u);
  EXPECT_EQ(c.fixes - c.fixes_invalid, 9u);
  EXPECT_GT(tracking, 0);  // the car moved: a course gave the heading
  std::filesystem::remove_all(dir);
}

TEST(Debouncer, BouncesShorterThanTheHoldAreIgnored) {
  Debouncer d(0.03);
  bool level = false;
  d.raw(0.000, true);
  d.raw(0.005, false);  // bounce
  d.raw(0.010, true);
  EXPECT_FALSE(d.poll(0.020, level));
  EXPECT_TRUE(d.poll(0.041, level));  // settled 30 ms after the first edge of this level
  EXPECT_TRUE(level);
  d.raw(0.100, false);
  d.raw(0.110, true);  // back before it settled
  EXPECT_FALSE(d.poll(0.2, level));
  EXPECT_TRUE(d.level());
}

}  // namespace
}  // namespace berann
