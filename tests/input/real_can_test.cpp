// The real candump logs decoded with their real DBCs: the Honda's wheel speeds, CAR_SPEED and
// transmission speed agree; the Camaro's yaw rate and steering decode within the DBC ranges
// and its undefined gear value is reported as unknown.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <berann/input/candump.hpp>
#include <berann/input/dbc.hpp>
#include <berann/input/vehicle_profile.hpp>
#include "support/test_data.hpp"

namespace berann {
namespace {

TEST(RealDbc, AllThreeParseWithoutWarnings) {
  // The counts of "^BO_ " lines; the GM file really has one VAL_ for an undefined signal.
  for (const auto& [file, messages, warnings] :
       {std::tuple{"gm_global_a_powertrain.dbc", 49, 1},
        std::tuple{"honda_civic_hatchback_ex_2017_can_generated.dbc", 50, 0},
        std::tuple{"toyota_2017_common.dbc", 50, 0}}) {
    BERANN_REQUIRE_DATA(path, std::string("dbc/") + file);
    Result<DbcDatabase> db = DbcDatabase::load(path);
    ASSERT_TRUE(db.ok()) << db.error().message;
    EXPECT_EQ(static_cast<int>(db->warnings().size()), warnings) << file;
    for (const auto& w : db->warnings())
      EXPECT_NE(w.find("GasRegenCmdActiveInv"), std::string::npos) << w;
    EXPECT_EQ(static_cast<int>(db->messages().size()), messages) << file;
  }
}

TEST(RealCan, HondaSpeedsAgree) {
  BERANN_REQUIRE_DATA(log_path, "can/honda_civic_typer_2019_turnonanddrive.log");
  BERANN_REQUIRE_DATA(dbc_path, "dbc/honda_civic_hatchback_ex_2017_can_generated.dbc");
  Result<CandumpLog> log = read_candump_file(log_path);
  ASSERT_TRUE(log.ok()) << log.error().message;
  EXPECT_EQ(log->frames.size(), 28835u);
  EXPECT_EQ(log->bad_lines, 0u);
  Result<DbcDatabase> dbc = DbcDatabase::load(dbc_path);
  ASSERT_TRUE(dbc.ok());
  const char* profile_json = R"({"yaw_source": "wheel_speeds", "track_width_m": 1.55, "signals": {
      "speed": {"message": "CAR_SPEED", "signal": "CAR_SPEED"},
      "wheel_speed_fl": {"message": "WHEEL_SPEEDS", "signal": "WHEEL_SPEED_FL"},
      "wheel_speed_fr": {"message": "WHEEL_SPEEDS", "signal": "WHEEL_SPEED_FR"},
      "wheel_speed_rl": {"message": "WHEEL_SPEEDS", "signal": "WHEEL_SPEED_RL"},
      "wheel_speed_rr": {"message": "WHEEL_SPEEDS", "signal": "WHEEL_SPEED_RR"}}})";
  Result<VehicleProfile> profile = parse_vehicle_profile(profile_json, "honda.json");
  ASSERT_TRUE(profile.ok()) << profile.error().message;
  Result<VehicleCodec> codec = VehicleCodec::create(*profile, *dbc);
  ASSERT_TRUE(codec.ok()) << codec.error().message;
  const DbcMessage* engine = dbc->message("ENGINE_DATA");
  ASSERT_NE(engine, nullptr);
  const DbcSignal* xmission = engine->signal("XMISSION_SPEED");
  ASSERT_NE(xmission, nullptr);
  int xm_undecoded = 0;
  // Sample the 26 Hz wheel and transmission speeds at each (3 Hz) CAR_SPEED frame while moving:
  // the sums must agree within 5 %.
  using Series = std::vector<std::pair<double, double>>;
  Series wheels, car, xm;
  VehicleSample s;
  for (const auto& e : log->frames) {
    if (e.frame.id == engine->id) {
      const std::optional<double> kph =
          decode_signal(*engine, *xmission, e.frame.data.data(), e.frame.len);
      if (kph) {
        xm.emplace_back(e.time_s, *kph / 3.6);
      } else {
        ++xm_undecoded;  // a frame too short for the signal
      }
      continue;
    }
    if (!codec->decode(e.frame, s)) continue;
    if (s.has(VehicleSignal::wheel_speed_fl))
      wheels.emplace_back(
          e.time_s,
          0.25 * (s.get(VehicleSignal::wheel_speed_fl) + s.get(VehicleSignal::wheel_speed_fr) +
                  s.get(VehicleSignal::wheel_speed_rl) + s.get(VehicleSignal::wheel_speed_rr)));
    if (s.has(VehicleSignal::speed)) car.emplace_back(e.time_s, s.get(VehicleSignal::speed));
  }
  auto at = [](const Series& series, double t) {
    const auto it = std::lower_bound(series.begin(), series.end(), std::pair{t, -1e300});
    if (it == series.begin() || it == series.end()) return std::nan("");
    const auto& [t0, v0] = *(it - 1);
    const auto& [t1, v1] = *it;
    return v0 + (t - t0) / (t1 - t0) * (v1 - v0);
  };
  double sum_car = 0.0, sum_wheels = 0.0, sum_xm = 0.0, max_speed = 0.0;
  int moving = 0;
  for (const auto& [t, v] : car) {
    max_speed = std::max(max_speed, v);
    const double w = at(wheels, t);
    const double x = at(xm, t);
    if (v < 2.0 / 3.6 || std::isnan(w) || std::isnan(x)) continue;
    sum_car += v;
    sum_wheels += w;
    sum_xm += x;
    ++moving;
  }
  EXPECT_GT(moving, 50);                   // it moved, for a while
  EXPECT_NEAR(max_speed * 3.6, 9.0, 3.0);  // "a slow drive, to about 9 km/h"
  EXPECT_NEAR(sum_wheels / sum_car, 1.0, 0.05);
  EXPECT_NEAR(sum_xm / sum_car, 1.0, 0.05);
  EXPECT_EQ(codec->counts().out_of_range, 0u);
  EXPECT_EQ(xm_undecoded, 0);
  std::printf(
      "Honda: %d moving CAR_SPEED samples, wheels/CAR_SPEED %.3f, XMISSION/CAR_SPEED %.3f\n",
      moving, sum_wheels / sum_car, sum_xm / sum_car);
}

TEST(RealCan, CamaroYawSteeringInRangeAndGearUnknown) {
  BERANN_REQUIRE_DATA(log_path, "can/gm_camaro_turnwheel.log");
  BERANN_REQUIRE_DATA(dbc_path, "dbc/gm_global_a_powertrain.dbc");
  Result<CandumpLog> log = read_candump_file(log_path);
  ASSERT_TRUE(log.ok());
  Result<DbcDatabase> dbc = DbcDatabase::load(dbc_path);
  ASSERT_TRUE(dbc.ok());
  const char* profile_json = R"({"yaw_source": "yaw_rate", "signals": {
      "yaw_rate": {"message": "EBCMVehicleDynamic", "signal": "YawRate2"},
      "steering_angle": {"message": "PSCMSteeringAngle", "signal": "SteeringWheelAngle"},
      "gear": {"message": "ECMPRDNL2", "signal": "PRNDL2",
               "values": {"P": "park", "R": "reverse", "N": "neutral", "D": "drive", "L": "drive"}}}})";
  Result<VehicleProfile> profile = parse_vehicle_profile(profile_json, "gm.json");
  ASSERT_TRUE(profile.ok()) << profile.error().message;
  Result<VehicleCodec> codec = VehicleCodec::create(*profile, *dbc);
  ASSERT_TRUE(codec.ok()) << codec.error().message;
  double steer_min = 1e9, steer_max = -1e9, yaw_abs_max = 0.0;
  int gears = 0, unknown = 0, yaws = 0;
  std::int64_t raw_gear = -1;
  VehicleSample s;
  for (const auto& e : log->frames) {
    if (!codec->decode(e.frame, s)) continue;
    if (s.has(VehicleSignal::steering_angle)) {
      const double deg = s.get(VehicleSignal::steering_angle) * 180.0 / M_PI;
      steer_min = std::min(steer_min, deg);
      steer_max = std::max(steer_max, deg);
    }
    if (s.has(VehicleSignal::yaw_rate)) {
      yaw_abs_max = std::max(yaw_abs_max, std::fabs(s.get(VehicleSignal::yaw_rate)));
      ++yaws;
    }
    if (s.has(VehicleSignal::gear)) {
      ++gears;
      unknown += s.gear == Gear::unknown;
      raw_gear = s.gear_raw;
    }
  }
  EXPECT_EQ(codec->counts().out_of_range, 0u);  // everything within the DBC's ranges
  EXPECT_GT(yaws, 100);
  EXPECT_LT(yaw_abs_max, 0.1);          // stationary: no yaw to speak of
  EXPECT_NEAR(steer_min, -90.0, 15.0);  // swept -90..+190 deg
  EXPECT_NEAR(steer_max, 190.0, 15.0);
  EXPECT_GT(gears, 100);
  EXPECT_EQ(unknown, gears);  // PRNDL2 = 15: not in the table
  EXPECT_EQ(raw_gear, 15);
  std::printf("Camaro: steering %.1f..%.1f deg, |yaw| <= %.4f rad/s, gear raw %lld -> unknown\n",
              steer_min, steer_max, yaw_abs_max, static_cast<long long>(raw_gear));
}

}  // namespace
}  // namespace berann
