// Simulated drives through files and back: the CAN signals decode to what was encoded, and
// the filter's errors against truth stay within bounds (justified next to each).
#include <berann/pose/drive_replay.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <ostream>

#include <glm/geometric.hpp>

#include <berann/core/file_io.hpp>

#include "sim/drive_eval.hpp"
#include "sim/drive_synth.hpp"
#include "support/sim_drive.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace berann {
namespace {

using test::simulate;
using test::TempDir;

TEST(DriveRoundTrip, DecodedCanEqualsWhatWasEncoded) {
  sim::SimConfig c;
  c.seed = 7;
  const sim::SimDrive drive = simulate(c);
  TempDir dir("roundtrip");
  ASSERT_TRUE(sim::write_drive_folder(drive, dir.root()).ok());
  // Read the folder back the way the replay does.
  Result<DbcDatabase> dbc = DbcDatabase::load(dir.root() + "/vehicle.dbc");
  ASSERT_TRUE(dbc.ok()) << dbc.error().message;
  EXPECT_TRUE(dbc->warnings().empty());
  Result<VehicleProfile> profile = load_vehicle_profile(dir.root() + "/vehicle.json");
  ASSERT_TRUE(profile.ok()) << profile.error().message;
  Result<VehicleCodec> codec = VehicleCodec::create(*profile, *dbc);
  ASSERT_TRUE(codec.ok()) << codec.error().message;
  Result<CandumpLog> log = read_candump_file(dir.root() + "/drive.candump");
  ASSERT_TRUE(log.ok());
  ASSERT_EQ(log->bad_lines, 0u);
  ASSERT_EQ(log->frames.size(), 2 * drive.encoded.size());
  constexpr double kph = 1.0 / 3.6;
  constexpr double deg = std::numbers::pi / 180.0;
  std::size_t checked = 0;
  VehicleSample s;
  for (std::size_t i = 0; i < drive.encoded.size(); ++i) {
    const sim::EncodedSample& e = drive.encoded[i];
    const auto& dyn = log->frames[2 * i];
    const auto& wheels = log->frames[2 * i + 1];
    EXPECT_NEAR(dyn.time_s, e.t_s, 1e-6);
    ASSERT_TRUE(codec->decode(dyn.frame, s));
    // Within half a DBC step: 0.005 kph, 0.005 deg/s, 0.05 deg.
    EXPECT_NEAR(s.get(VehicleSignal::speed), e.speed_mps, 0.0051 * kph);
    EXPECT_NEAR(s.get(VehicleSignal::yaw_rate), e.yaw_rate_rps, 0.0051 * deg);
    EXPECT_NEAR(s.get(VehicleSignal::steering_angle), e.steering_rad, 0.051 * deg);
    EXPECT_EQ(s.gear, e.gear);
    ASSERT_TRUE(codec->decode(wheels.frame, s));
    EXPECT_NEAR(s.get(VehicleSignal::wheel_speed_rl), e.wheel_rl_mps, 0.0051 * kph);
    EXPECT_NEAR(s.get(VehicleSignal::wheel_speed_rr), e.wheel_rr_mps, 0.0051 * kph);
    ++checked;
    if (HasFailure()) break;
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_EQ(codec->counts().out_of_range, 0u);
  // And through DriveReplay itself: every frame decoded, every sentence parsed.
  Result<DriveReplay> replay = DriveReplay::open(dir.root());
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  while (replay->step_until(replay->end_time_s() + 1.0)) {
  }
  const PoseSession& session = replay->session();
  EXPECT_EQ(session.codec()->counts().frames_used, log->frames.size());
  EXPECT_EQ(session.codec()->counts().out_of_range, 0u);
  EXPECT_EQ(session.counts().nmea.parsed, drive.nmea.size());
  EXPECT_EQ(session.counts().nmea.sentences(), drive.nmea.size());
  EXPECT_EQ(replay->pose().gear, Gear::park);  // parked at the end
}

TEST(ReplayClock, RunsAtItsRateFromTheFirstCall) {
  ReplayClock clock(1000.0, 2.0);
  EXPECT_DOUBLE_EQ(clock.drive_time_s(50.0), 1000.0);
  EXPECT_DOUBLE_EQ(clock.drive_time_s(51.5), 1003.0);
}

TEST(DriveRoundTrip, SameSeedSameDriveOtherSeedOtherNoise) {
  sim::SimConfig c;
  c.seed = 3;
  const sim::SimDrive a = simulate(c);
  const sim::SimDrive b = simulate(c);
  c.seed = 4;
  const sim::SimDrive other = simulate(c);
  ASSERT_EQ(a.nmea.size(), b.nmea.size());
  EXPECT_EQ(a.nmea[40].second, b.nmea[40].second);
  EXPECT_NE(a.nmea[40].second, other.nmea[40].second);
}

struct FilterCase {
  const char* name;
  double gnss_hz;
  double sigma_m;
  double multipath_per_min;
  std::vector<sim::Outage> outages;
  YawSource yaw;
  bool use_can;
  double max_rms_m;        // bound on the filtered position RMS
  double max_heading_deg;  // bound on the heading RMS above 3 m/s
  double max_drift_pct;    // bound on the outage drift, % of distance driven in it
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const FilterCase& c, std::ostream* os) {
  *os << c.name;
}

class SimulatedDrive : public ::testing::TestWithParam<FilterCase> {};

// Bounds: GNSS noise 2 m + 1 m bias per axis (2.24 m claimed) -> a raw fix is ~3.2 m off on
// average (2D). The EKF must beat the raw fixes (RMS well under 3 m); the bias it cannot
// see, so ~1.5 m RMS is the floor. Heading from CAN yaw + GNSS course: a few degrees.
// A 30 s outage at ~14 m/s (420 m) with a 0.001 rad/s yaw bias and 0.5 % speed error drifts
// ~0.5 * 0.001 * 30^2 * 14 = 6 m + 2 m + the bias at entry: < 5 % of the distance.
TEST_P(SimulatedDrive, ErrorAgainstTruthWithinBounds) {
  const FilterCase& fc = GetParam();
  sim::SimConfig c;
  c.seed = 11;
  c.gnss_rate_hz = fc.gnss_hz;
  c.gnss_sigma_m = fc.sigma_m;
  c.multipath_per_min = fc.multipath_per_min;
  c.outages = fc.outages;
  c.yaw_source = fc.yaw;
  const sim::SimDrive drive = simulate(c);
  TempDir dir(fc.name);
  ASSERT_TRUE(sim::write_drive_folder(drive, dir.root()).ok());
  DriveReplayOptions options;
  options.use_can = fc.use_can;
  options.session.filter.use_can = fc.use_can;
  Result<DriveReplay> replay = DriveReplay::open(dir.root(), options);
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  const sim::DriveErrors e = sim::evaluate(*replay);
  const PoseFilterCounts& fcnt = replay->session().filter().counts();
  std::printf(
      "%s: rms %.2f m, p95 %.2f m, max %.2f m, heading rms %.2f deg, outage drift %.2f m "
      "(%.2f %%), gated %llu of %d multipath\n",
      fc.name, e.pos_rms_m, e.pos_p95_m, e.pos_max_m, e.heading_rms_deg, e.outage_drift_m,
      e.outage_drift_pct, static_cast<unsigned long long>(fcnt.fixes_gated),
      drive.multipath_epochs);
  EXPECT_GT(e.samples, 1000);
  EXPECT_LT(e.pos_rms_m, fc.max_rms_m);
  EXPECT_LT(e.heading_rms_deg, fc.max_heading_deg);
  if (!fc.outages.empty()) {
    EXPECT_LT(e.outage_drift_pct, fc.max_drift_pct);
  }
  // Every multipath jump is rejected (and few good fixes with it): right after each outlier
  // epoch the pose is still within 5 m of the truth (a 50 m jump taken would be ~25 m off).
  ASSERT_EQ(drive.multipath_utc_s.size(), static_cast<std::size_t>(drive.multipath_epochs));
  if (fc.use_can) {
    EXPECT_GE(fcnt.fixes_gated, static_cast<std::uint64_t>(drive.multipath_epochs));
    EXPECT_LE(fcnt.fixes_gated, static_cast<std::uint64_t>(drive.multipath_epochs) + 10u);
    Result<DriveReplay> again = DriveReplay::open(dir.root(), options);
    ASSERT_TRUE(again.ok()) << again.error().message;
    for (const double t : drive.multipath_utc_s) {
      again->step_until(t + 0.01);  // the outlier's epoch has been applied
      const std::optional<TruthSample> truth = again->truth_at(t + 0.01);
      ASSERT_TRUE(truth);
      EXPECT_LT(glm::distance(again->pose().pos_enu, truth->pos_enu), 5.0) << "multipath at " << t;
    }
  }
  EXPECT_EQ(fcnt.resets, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Drives, SimulatedDrive,
    ::testing::Values(
        FilterCase{"yaw_rate_5hz", 5, 2.0, 2.0, {}, YawSource::yaw_rate, true, 2.5, 4.0, 0},
        FilterCase{"yaw_rate_1hz", 1, 2.0, 2.0, {}, YawSource::yaw_rate, true, 2.5, 4.0, 0},
        FilterCase{"steering_10hz", 10, 2.0, 2.0, {}, YawSource::steering, true, 2.5, 4.0, 0},
        FilterCase{"wheels_5hz", 5, 2.0, 2.0, {}, YawSource::wheel_speeds, true, 2.5, 4.0, 0},
        FilterCase{
            "outage_30s", 5, 2.0, 0.0, {{60.0, 30.0}}, YawSource::yaw_rate, true, 3.0, 4.0, 5.0},
        FilterCase{"gnss_only_5hz", 5, 2.0, 0.0, {}, YawSource::yaw_rate, false, 3.5, 15.0, 0}),
    [](const ::testing::TestParamInfo<FilterCase>& i) { return std::string(i.param.name); });

TEST(DriveSynth, AngleFieldsRoundBeforeSplittingDegreesAndMinutes) {
  struct Case {
    double deg;
    int digits;
    const char* expected;
  };
  for (const Case& c :
       {Case{48.9999999999, 2, "4900.000000,N"}, Case{-7.99999999999, 3, "00800.000000,W"},
        Case{43.5, 2, "4330.000000,N"}, Case{-0.0000001, 2, "0000.000006,S"},
        Case{11.516666666, 3, "01131.000000,E"}}) {
    const std::string f = sim::nmea_angle_field(c.deg, c.digits, c.digits == 2 ? 'N' : 'E',
                                                c.digits == 2 ? 'S' : 'W');
    EXPECT_EQ(f, c.expected) << c.deg;
    // The minutes never read 60, and a parser takes the field back.
    const NmeaParse p = parse_nmea_sentence(nmea_with_checksum(
        c.digits == 2 ? "GPGGA,120000," + f + ",01131.000000,E,1,08,0.9,545.4,M,46.9,M,,"
                      : "GPGGA,120000,4807.038000,N," + f + ",1,08,0.9,545.4,M,46.9,M,,"));
    ASSERT_EQ(p.verdict, NmeaVerdict::parsed) << f;
    EXPECT_NEAR(c.digits == 2 ? p.record.lat_deg : p.record.lon_deg, c.deg, 1e-7);
  }
}

TEST(DriveReplay, ANaNCandumpLineIsCountedAndTheReplayEnds) {
  TempDir dir("nan_candump");
  ASSERT_TRUE(sim::write_drive_folder(simulate(sim::SimConfig{}), dir.root()).ok());
  Result<std::string> can = read_text_file(dir.path("drive.candump"));
  ASSERT_TRUE(can.ok());
  ASSERT_TRUE(write_text_file(dir.path("drive.candump"),
                              *can + "(nan) can0 1A0#0000000000000000\n(inf) can0 1A0#00\n")
                  .ok());
  Result<DriveReplay> replay = DriveReplay::open(dir.root());
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  EXPECT_EQ(replay->info().candump_bad_lines, 2u);
  const double steps_needed = (replay->end_time_s() - replay->start_time_s()) / 0.5 + 2.0;
  int steps = 0;
  for (double t = replay->start_time_s(); replay->step_until(t) && steps < 100000; t += 0.5)
    ++steps;
  EXPECT_LE(steps, steps_needed);  // it ended (a NaN time never compared as due)
  EXPECT_TRUE(std::isfinite(replay->end_time_s()));
}

TEST(DriveReplay, MissingFolderNamesTheFile) {
  Result<DriveReplay> r = DriveReplay::open("/nonexistent/drive");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/nonexistent/drive/drive.nmea"), std::string::npos)
      << r.error().message;
}

TEST(DriveReplay, BadProfileNamesTheKey) {
  sim::SimConfig c;
  const sim::SimDrive drive = simulate(c);
  TempDir dir("badprofile");
  ASSERT_TRUE(sim::write_drive_folder(drive, dir.root()).ok());
  ASSERT_TRUE(write_text_file(dir.root() + "/vehicle.json",
                              R"({"signals": {"speed": {"message": "NOPE", "signal": "X"}}})")
                  .ok());
  Result<DriveReplay> r = DriveReplay::open(dir.root());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("signals.speed: message 'NOPE' is not in the DBC"),
            std::string::npos)
      << r.error().message;
}

TEST(DriveReplay, RealGpxRouteDriveMatchesTheRoute) {
  BERANN_REQUIRE_DATA(gpx, "gpx/mtk_logger_m241.gpx");
  Result<Route> route = load_route(gpx);
  ASSERT_TRUE(route.ok());
  sim::SimConfig c;
  c.seed = 5;
  const sim::SimDrive drive = simulate(c, *route);
  TempDir dir("gpx");
  ASSERT_TRUE(sim::write_drive_folder(drive, dir.root()).ok());
  Result<DriveReplay> replay = DriveReplay::open(dir.root());
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  int matched = 0, samples = 0;
  for (double t = replay->start_time_s(); replay->step_until(t); t += 1.0) {
    if (replay->pose().status != PoseStatus::tracking) continue;
    ++samples;
    matched += replay->pose().route.matched;
  }
  const RouteProgress& end = replay->pose().route;
  EXPECT_GT(samples, 500);
  EXPECT_GT(matched, samples * 95 / 100);  // the drive follows its route
  EXPECT_NEAR(end.s_m, replay->session().matcher()->route().length_m(), 60.0);
  EXPECT_LT(end.remaining_m, 60.0);
}

}  // namespace
}  // namespace berann
