#include <berann/input/vehicle_profile.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <ostream>

namespace berann {
namespace {

constexpr const char* kDbc = R"(BO_ 256 DYN: 8 ECU
 SG_ SPEED : 7|16@0+ (0.01,0) [0|250] "kph" ECU
 SG_ YAW : 16|16@1- (0.01,0) [-100|100] "deg/s" ECU
 SG_ GEAR : 32|4@1+ (1,0) [0|15] "" ECU
VAL_ 256 GEAR 0 "P" 1 "R" 2 "N" 3 "D";
)";

constexpr const char* kProfile = R"({
  "name": "test car", "wheelbase_m": 2.6, "yaw_source": "yaw_rate",
  "signals": {
    "speed": {"message": "DYN", "signal": "SPEED"},
    "yaw_rate": {"message": "DYN", "signal": "YAW", "unit": "deg/s"},
    "gear": {"message": "DYN", "signal": "GEAR",
             "values": {"P": "park", "R": "reverse", "N": "neutral", "D": "drive"}}
  }
})";

TEST(VehicleProfile, ParsesAndRoundTripsThroughJson) {
  Result<VehicleProfile> p = parse_vehicle_profile(kProfile, "v.json");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->name, "test car");
  EXPECT_DOUBLE_EQ(p->wheelbase_m, 2.6);
  EXPECT_EQ(p->yaw_source, YawSource::yaw_rate);
  EXPECT_TRUE(p->binding(VehicleSignal::gear).bound);
  EXPECT_EQ(p->binding(VehicleSignal::gear).gear_values.size(), 4u);
  Result<VehicleProfile> again = parse_vehicle_profile(vehicle_profile_to_json(*p), "again.json");
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->binding(VehicleSignal::yaw_rate).unit, "deg/s");
  EXPECT_EQ(again->binding(VehicleSignal::gear).gear_values.size(), 4u);
}

TEST(VehicleCodec, DecodesToSiAndEncodesBack) {
  Result<DbcDatabase> dbc = DbcDatabase::parse(kDbc, "v.dbc");
  ASSERT_TRUE(dbc.ok());
  Result<VehicleCodec> codec =
      VehicleCodec::create(*parse_vehicle_profile(kProfile, "v.json"), *dbc);
  ASSERT_TRUE(codec.ok()) << codec.error().message;
  CanFrame f;
  f.id = codec->message_of(VehicleSignal::speed)->id;
  f.len = 8;
  ASSERT_TRUE(codec->encode(VehicleSignal::speed, 13.5, f));
  ASSERT_TRUE(codec->encode(VehicleSignal::yaw_rate, -0.2, f));
  ASSERT_TRUE(codec->encode_gear(Gear::reverse, f));
  VehicleSample s;
  ASSERT_TRUE(codec->decode(f, s));
  EXPECT_NEAR(s.get(VehicleSignal::speed), 13.5, 0.01 / 3.6);
  EXPECT_NEAR(s.get(VehicleSignal::yaw_rate), -0.2, 0.01 * std::numbers::pi / 180.0);
  EXPECT_EQ(s.gear, Gear::reverse);
  f.data[4] = 9;  // a gear the value table does not name
  ASSERT_TRUE(codec->decode(f, s));
  EXPECT_EQ(s.gear, Gear::unknown);
  EXPECT_EQ(s.gear_raw, 9);
  EXPECT_EQ(codec->counts().unknown_gear, 1u);
  CanFrame other;
  other.id = 0x7FF;
  EXPECT_FALSE(codec->decode(other, s));
}

TEST(VehicleCodec, OutOfRangeValuesAreDroppedAndCounted) {
  Result<DbcDatabase> dbc = DbcDatabase::parse(kDbc, "v.dbc");
  Result<VehicleCodec> codec =
      VehicleCodec::create(*parse_vehicle_profile(kProfile, "v.json"), *dbc);
  ASSERT_TRUE(codec.ok());
  CanFrame f;
  f.id = 256;
  f.len = 8;
  f.data[0] = 0xFF;  // 655 kph, above the DBC's 250
  f.data[1] = 0xFF;
  VehicleSample s;
  (void)codec->decode(f, s);
  EXPECT_FALSE(s.has(VehicleSignal::speed));
  EXPECT_EQ(codec->counts().out_of_range, 1u);
}

struct BadProfile {
  const char* json;
  const char* message;  // exactly
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const BadProfile& c, std::ostream* os) {
  *os << c.json;
}

class VehicleProfileBad : public ::testing::TestWithParam<BadProfile> {};

TEST_P(VehicleProfileBad, SaysWhichKeyAndWhy) {
  Result<DbcDatabase> dbc = DbcDatabase::parse(kDbc, "v.dbc");
  Result<VehicleProfile> p = parse_vehicle_profile(GetParam().json, "v.json");
  std::string message;
  if (!p.ok()) {
    message = p.error().message;
  } else {
    Result<VehicleCodec> c = VehicleCodec::create(*p, *dbc);
    ASSERT_FALSE(c.ok());
    message = c.error().message;
  }
  EXPECT_EQ(message, GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, VehicleProfileBad,
    ::testing::Values(
        BadProfile{"{",
                   "v.json: not valid JSON (parse error at line 1, column 2: syntax error while "
                   "parsing object key - unexpected end of input; expected string literal)"},
        BadProfile{"[]", "v.json: expected an object, found an array"},
        BadProfile{"{}",
                   "v.json: signals: missing (an object naming the DBC message and signal of each "
                   "vehicle signal: speed, yaw_rate, ...)"},
        BadProfile{R"({"signals": []})", "v.json: signals: expected an object, found an array"},
        BadProfile{R"({"signals": {"speeed": {"message": "DYN", "signal": "SPEED"}}})",
                   "v.json: signals.speeed: unknown vehicle signal (expected one of speed, "
                   "yaw_rate, steering_angle, wheel_speed_fl, wheel_speed_fr, wheel_speed_rl, "
                   "wheel_speed_rr, gear)"},
        BadProfile{R"({"signals": {"speed": "DYN.SPEED"}})",
                   "v.json: signals.speed: expected an object, found a string"},
        BadProfile{R"({"signals": {"speed": {"message": "DYN"}}})",
                   "v.json: signals.speed.signal: missing"},
        BadProfile{R"({"signals": {"speed": {"message": 256, "signal": "SPEED"}}})",
                   "v.json: signals.speed.message: expected a string, found a number"},
        BadProfile{
            R"({"signals": {"speed": {"message": "DYN", "signal": "SPEED", "unit": "furlong"}}})",
            "v.json: signals.speed.unit: expected one of m/s, km/h, kph, mph, rad, deg, rad/s, "
            "deg/s, found \"furlong\""},
        BadProfile{R"({"signals": {"speed": {"message": "DYN", "signal": "SPEED", "unit": 3}}})",
                   "v.json: signals.speed.unit: expected a string, found a number"},
        BadProfile{R"({"wheelbase_m": 100, "signals": {}})",
                   "v.json: wheelbase_m: must be in [0.5, 20], found 100"},
        BadProfile{R"({"yaw_rate_sigma_rps": "0.01", "signals": {}})",
                   "v.json: yaw_rate_sigma_rps: expected a number, found a string"},
        BadProfile{R"({"signals": {"speed": {"message": "DYN", "signal": "SPEED", "scale": 0}}})",
                   "v.json: signals.speed.scale: expected a non-zero number (|scale| >= 1e-9; "
                   "encoding divides by it), found 0"},
        BadProfile{
            R"({"signals": {"speed": {"message": "DYN", "signal": "SPEED", "scale": -1e-12}}})",
            "v.json: signals.speed.scale: expected a non-zero number (|scale| >= 1e-9; encoding "
            "divides by it), found -1e-12"},
        BadProfile{R"({"signals": {"speed": {"message": "DYN", "signal": "SPEED", "scale": 2e6}}})",
                   "v.json: signals.speed.scale: must be in [-1000000, 1000000], found 2000000"},
        BadProfile{R"({"yaw_source": "steering", "signals": {}})",
                   "v.json: yaw_source: \"steering\" needs its signal(s) bound in signals"},
        BadProfile{R"({"yaw_source": "magic", "signals": {}})",
                   "v.json: yaw_source: expected one of yaw_rate, steering, wheel_speeds, none, "
                   "found \"magic\""},
        BadProfile{
            R"({"signals": {"gear": {"message": "DYN", "signal": "GEAR", "values": {"P": "parked"}}}})",
            "v.json: signals.gear.values.P: expected one of park, reverse, neutral, drive, "
            "unknown, found \"parked\""},
        BadProfile{
            R"({"signals": {"gear": {"message": "DYN", "signal": "GEAR", "values": ["park"]}}})",
            "v.json: signals.gear.values: expected an object, found an array"},
        BadProfile{R"({"signals": {"speed": {"message": "NOPE", "signal": "SPEED"}}})",
                   "vehicle profile: signals.speed: message 'NOPE' is not in the DBC"},
        BadProfile{R"({"signals": {"speed": {"message": "DYN", "signal": "NOPE"}}})",
                   "vehicle profile: signals.speed: message 'DYN' has no signal 'NOPE'"}));

// Members that were always optional and ignored unless a string stay so.
TEST(VehicleProfile, NameAndYawSourceOfAnotherKindAreIgnored) {
  Result<VehicleProfile> p = parse_vehicle_profile(
      R"({"name": 7, "yaw_source": 1, "signals": {"yaw_rate": {"message": "DYN", "signal": "YAW"}}})",
      "v.json");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->name, "");
  EXPECT_EQ(p->yaw_source, YawSource::yaw_rate);
}

}  // namespace
}  // namespace berann
