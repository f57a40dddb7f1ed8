// The live path: bytes, frames and GPIO edges into one PoseSession.
#include <berann/pose/pose_session.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <numbers>
#include <optional>
#include <vector>

#include <berann/pose/drive_replay.hpp>
#include <berann/pose/input_pump.hpp>
#include "sim/drive_eval.hpp"
#include "sim/drive_synth.hpp"
#include "support/sim_drive.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace berann {
namespace {

constexpr double kPi = std::numbers::pi;
// 2019 -> 2006, 2006 -> 2010, 19:35 -> 23:59 the same day, 2010 -> 1999 (docs/pose.md).
constexpr std::uint64_t kColdbootClockJumps = 4;

TEST(PoseSession, NmeaBytesInAnySplitGiveTheSamePose) {
  sim::SimConfig c;
  c.multipath_per_min = 0.0;
  Result<sim::SimDrive> drive =
      sim::synthesize_drive(Route{"r", {{43.7384, 7.4246, 0.0}, {43.7384, 7.4346, 0.0}}, 0, {}}, c);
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

// An RMC at 10:15:ss UTC on 2026-05-14 at 43.75 N, `east_m` east of 7 deg 25' E, driving
// east at 10 m/s.
std::string rmc_east(int ss, double east_m) {
  char body[128];
  const double lon_min = 25.0 + east_m / (111320.0 * std::cos(43.75 * kPi / 180.0)) * 60.0;
  std::snprintf(body, sizeof body,
                "GPRMC,1015%02d.00,A,4345.0000,N,007%07.4f,E,19.438,090.0,140526,,,A", ss, lon_min);
  return nmea_with_checksum(body);
}

TEST(PoseSession, AFixIsStampedWithItsOwnEpochNotWithTheSentenceThatClosedIt) {
  PoseSession s(PoseSessionConfig{}, std::nullopt, std::nullopt);
  s.on_nmea_sentence(100.0, rmc_east(0, 0.0));
  s.on_nmea_sentence(
      100.2,
      nmea_with_checksum("GPGGA,101500.00,4345.0000,N,00725.0000,E,1,08,0.9,50.0,M,48.0,M,,"));
  EXPECT_EQ(s.counts().fixes, 0u);  // the first epoch closes only when the next begins
  s.on_nmea_sentence(101.0, rmc_east(1, 10.0));
  ASSERT_EQ(s.counts().fixes, 1u);
  EXPECT_DOUBLE_EQ(s.filter().state().t_s, 100.2);  // its last sentence, not 101.0
}

TEST(PoseSession, DisplayPredictionDoesNotMoveTheFilter) {
  PoseSession s(PoseSessionConfig{}, std::nullopt, std::nullopt);
  s.on_nmea_sentence(100.0, rmc_east(0, 0.0));
  s.on_nmea_sentence(101.0, rmc_east(1, 10.0));  // closes 10:15:00; 10:15:01 is complete
  ASSERT_EQ(s.filter().counts().fixes_used, 2u);
  const double x1 = s.advance_to(103.0).pos_enu.x;  // two seconds of silence
  EXPECT_DOUBLE_EQ(s.filter().state().t_s, 101.0);
  EXPECT_NEAR(x1, 30.0, 3.0);
  // A fix stamped a second before the display time is still taken.
  s.on_nmea_sentence(102.0, rmc_east(2, 20.0));
  EXPECT_EQ(s.filter().counts().out_of_order, 0u);
  EXPECT_EQ(s.filter().counts().fixes_used, 3u);
  EXPECT_NEAR(s.advance_to(103.0).pos_enu.x, 30.0, 3.0);
  EXPECT_NEAR(s.advance_to(103.5).pos_enu.x, 35.0, 3.0);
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
  Result<VehicleCodec> codec =
      VehicleCodec::create(sim::sim_vehicle_profile(YawSource::yaw_rate), *dbc);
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

// The soak's drive (bench_soak.cpp) in small: the route there and back, its frames and
// sentences in the order they arrive, the pose taken every 0.67 s. A car that turns at the
// route's ends as a car can must give a filter that calls nothing absurd, finds nothing out of
// order and gates little beyond the multipath epochs.
TEST(PoseSession, ADriveThereAndBackIsCleanThroughItsTurningLoops) {
  sim::SimConfig c;
  c.multipath_per_min = 1.0;
  const Route route = sim::there_and_back(sim::city_route(), 4);
  const sim::SimDrive drive = test::simulate(c, route);
  double max_yaw_rate = 0.0;
  for (const sim::TruthRow& r : drive.truth)
    max_yaw_rate = std::max(max_yaw_rate, std::fabs(r.yaw_rate_rps));
  EXPECT_LT(max_yaw_rate, 1.0) << "a turn no car makes";
  Result<DbcDatabase> dbc = DbcDatabase::parse(drive.dbc_text, "sim.dbc");
  ASSERT_TRUE(dbc.ok());
  Result<VehicleCodec> codec = VehicleCodec::create(drive.profile, *dbc);
  ASSERT_TRUE(codec.ok());
  PoseSessionConfig config;
  config.origin = route.points.front();
  PoseSession session(config, std::move(*codec), drive.route);
  std::size_t next_nmea = 0, next_can = 0;
  const double t0 = drive.truth.front().t_s;
  for (double t = t0; t < drive.truth.back().t_s; t += 20.0 / 30.0) {
    for (;;) {
      const double t_nmea = next_nmea < drive.nmea.size() ? drive.nmea[next_nmea].first : 1e300;
      const double t_can = next_can < drive.can.size() ? drive.can[next_can].time_s : 1e300;
      if (std::min(t_nmea, t_can) > t) break;
      if (t_nmea <= t_can)
        session.on_nmea_bytes(t_nmea, drive.nmea[next_nmea++].second + "\r\n");
      else
        session.on_can_frame(t_can, drive.can[next_can++].frame);
    }
    (void)session.advance_to(t);
  }
  const PoseFilterCounts& fc = session.filter().counts();
  std::printf(
      "%d multipath epochs, %llu fixes: used %llu, gated %llu, absurd %llu, out of "
      "order %llu, resets %llu\n",
      drive.multipath_epochs, (unsigned long long)session.counts().fixes,
      (unsigned long long)fc.fixes_used, (unsigned long long)fc.fixes_gated,
      (unsigned long long)fc.absurd, (unsigned long long)fc.out_of_order,
      (unsigned long long)fc.resets);
  EXPECT_EQ(fc.absurd, 0u);
  EXPECT_EQ(fc.out_of_order, 0u);
  EXPECT_EQ(fc.resets, 0u);
  EXPECT_GE(fc.fixes_gated, std::uint64_t(drive.multipath_epochs) / 2);
  EXPECT_LE(fc.fixes_gated, std::uint64_t(drive.multipath_epochs) * 2);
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
  bytes.data =
      nmea_with_checksum("GPRMC,101500.00,A,4345.000,N,00725.000,E,0.0,,140526,,,A") + "\r\n";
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

// Replays a copy of a real receiver log as a drive folder (GNSS only), 0.5 s steps.
struct LogReplay {
  PoseSessionCounts counts;
  DriveReplayInfo info;
  int steps = 0;
  int tracking = 0;
  double duration_s = 0.0;
};

std::optional<LogReplay> replay_log(const std::string& log) {
  test::TempDir dir("log_replay");
  std::filesystem::copy_file(log, dir.path("drive.nmea"));
  Result<DriveReplay> replay = DriveReplay::open(dir.root());
  EXPECT_TRUE(replay.ok()) << replay.error().message;
  if (!replay.ok()) return std::nullopt;
  LogReplay r;
  r.duration_s = replay->end_time_s() - replay->start_time_s();
  for (double t = replay->start_time_s(); replay->step_until(t) && r.steps < 100000; t += 0.5) {
    ++r.steps;
    r.tracking += replay->pose().status == PoseStatus::tracking;
  }
  r.counts = replay->session().counts();
  r.info = replay->info();
  return r;
}

TEST(DriveReplay, ARealReceiverLogReplaysGnssOnly) {
  BERANN_REQUIRE_DATA(log, "nmea/gpsd_nl2008u.log");
  const std::optional<LogReplay> r = replay_log(log);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->counts.nmea.parsed, 45u);  // the same counts as parsing the log directly
  EXPECT_EQ(r->counts.nmea.unsupported, 82u);
  EXPECT_EQ(r->counts.fixes - r->counts.fixes_invalid, 9u);
  EXPECT_EQ(r->info.nmea_clock_jumps, 0u);
  EXPECT_GT(r->tracking, 0);  // the car moved: a course gave the heading
}

TEST(DriveReplay, TheColdbootLogReplaysWithItsClockJumpsCounted) {
  // Its receiver's date bounces 2019 -> 2006 -> 2010 -> 1999 while it boots.
  BERANN_REQUIRE_DATA(log, "nmea/gpsd_gp-320fw-2019-04-07-coldboot.log");
  const std::optional<LogReplay> r = replay_log(log);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.nmea_clock_jumps, kColdbootClockJumps);
  EXPECT_EQ(r->counts.nmea.parsed, 51u);  // as parsed directly (gpsd_logs_test)
  // Re-based, the drive is its epochs plus the 4-minute gap at 00:00:02 -> 00:04:10 that the
  // receiver reports (a gap, not a jump): 274 s, where the raw times spanned 20 years. (The
  // gap is not the receiver's epoch step: a jump after it carries on 1-3 s on, not 248 s.)
  EXPECT_GT(r->duration_s, 250.0);
  EXPECT_LT(r->duration_s, 300.0);
  EXPECT_LE(r->steps, r->duration_s / 0.5 + 2.0);
}

TEST(TimeNmeaLog, ClockJumpsAreReBasedAndCounted) {
  // 2019-04-07 00:03:44, :45, then the receiver says 2006-12-16 23:59:48 and 2006 goes on;
  // then forward by years to 2030-01-01.
  const std::string log =
      nmea_with_checksum("GPRMC,000344.00,A,4808.9992,N,01135.0798,E,0.1,0.0,070419,,,A") + "\n" +
      nmea_with_checksum("GPGGA,000344.00,4808.9992,N,01135.0798,E,1,04,1.4,460.0,M,46.2,M,,") +
      "\n" + nmea_with_checksum("GPRMC,000345.00,A,4808.9992,N,01135.0798,E,0.1,0.0,070419,,,A") +
      "\n" + nmea_with_checksum("GPRMC,235948.00,V,0000.0000,N,00000.0000,E,,,161206,,,N") + "\n" +
      nmea_with_checksum("GPGGA,235948.00,0000.0000,N,00000.0000,E,0,00,0.0,,M,,M,,") + "\n" +
      nmea_with_checksum("GPRMC,235949.00,V,0000.0000,N,00000.0000,E,,,161206,,,N") + "\n" +
      nmea_with_checksum("GPRMC,120000.00,V,0000.0000,N,00000.0000,E,,,010130,,,N") + "\n" +
      nmea_with_checksum("GPRMC,120000.50,V,0000.0000,N,00000.0000,E,,,010130,,,N") + "\n";
  const TimedNmeaLog timed = time_nmea_log(log);
  EXPECT_EQ(timed.clock_jumps, 2u);
  ASSERT_EQ(timed.sentences.size(), 8u);
  const double t0 = timed.sentences[0].first;
  const std::vector<double> expected = {0.0, 0.0, 1.0, 2.0, 2.0, 3.0, 4.0, 4.5};
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_DOUBLE_EQ(timed.sentences[i].first - t0, expected[i]) << "sentence " << i;
  EXPECT_DOUBLE_EQ(t0, 1554595424.0);  // 2019-04-07 00:03:44 UTC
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
