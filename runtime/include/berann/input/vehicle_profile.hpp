/// @file
/// The vehicle profile (JSON): which DBC message/signal gives speed, yaw rate, steering angle,
/// wheel speeds and gear, in which unit, plus the geometry the filter needs (wheelbase,
/// steering ratio, track width) and where yaw comes from. VehicleCodec binds a profile to a
/// DBC and turns CAN frames into SI vehicle samples (and back, for the simulator). No CAN id
/// is hard-coded anywhere: they all come from the DBC through the profile.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/input/can_frame.hpp>
#include <berann/input/dbc.hpp>

namespace berann {

// X(name, what): the vehicle signals a profile may bind. One list, expanded for the enum,
// the JSON keys and the names.
#define BERANN_VEHICLE_SIGNALS(X)                                    \
  X(speed, "vehicle speed over ground")                              \
  X(yaw_rate, "yaw rate, positive turning left (counter-clockwise)") \
  X(steering_angle, "steering wheel angle, positive to the left")    \
  X(wheel_speed_fl, "front-left wheel speed")                        \
  X(wheel_speed_fr, "front-right wheel speed")                       \
  X(wheel_speed_rl, "rear-left wheel speed")                         \
  X(wheel_speed_rr, "rear-right wheel speed")                        \
  X(gear, "selected gear (through the signal's VAL_ names)")

enum class VehicleSignal : std::uint8_t {
#define BERANN_X(name, what) name,
  BERANN_VEHICLE_SIGNALS(BERANN_X)
#undef BERANN_X
};
constexpr std::size_t kVehicleSignalCount = 0
#define BERANN_X(name, what) +1
    BERANN_VEHICLE_SIGNALS(BERANN_X)
#undef BERANN_X
    ;
const char* to_string(VehicleSignal s);

enum class Gear : std::uint8_t { unknown, park, reverse, neutral, drive };
const char* to_string(Gear g);

enum class YawSource : std::uint8_t { yaw_rate, steering, wheel_speeds, none };
const char* to_string(YawSource s);

struct SignalBinding {
  bool bound = false;
  std::string message;
  std::string signal;
  std::string unit;    ///< empty: the DBC signal's unit
  double scale = 1.0;  ///< extra factor after the unit conversion (-1 flips a sign convention)
  std::vector<std::pair<std::string, Gear>> gear_values;  ///< VAL_ name or raw integer -> gear
};

struct VehicleProfile {
  std::string name;
  double wheelbase_m = 2.7;
  double steering_ratio = 15.0;  ///< steering wheel angle / road wheel angle
  double track_width_m = 1.6;
  YawSource yaw_source = YawSource::yaw_rate;
  double signal_timeout_s = 0.5;  ///< a bound signal older than this counts as stopped
  double speed_sigma_mps = 0.1;
  double yaw_rate_sigma_rps = 0.01;
  std::array<SignalBinding, kVehicleSignalCount> signals{};

  const SignalBinding& binding(VehicleSignal s) const {
    return signals[static_cast<std::size_t>(s)];
  }
  SignalBinding& binding(VehicleSignal s) { return signals[static_cast<std::size_t>(s)]; }
};

Result<VehicleProfile> parse_vehicle_profile(std::string_view json_text,
                                             const std::string& name_for_errors);
Result<VehicleProfile> load_vehicle_profile(const std::string& path);
std::string vehicle_profile_to_json(const VehicleProfile& p);

/// SI factor of a unit name ("km/h", "kph", "mph", "m/s", "deg", "rad", "deg/s", "rad/s",
/// "grad/s" as GM DBCs write degrees per second, ""),
/// or nullopt for a unit we do not know.
std::optional<double> unit_to_si(std::string_view unit);

/// One decoded frame's worth of vehicle signals, in SI units (m/s, rad/s, rad).
struct VehicleSample {
  unsigned present = 0;  ///< bit per VehicleSignal
  std::array<double, kVehicleSignalCount> value{};
  Gear gear = Gear::unknown;
  std::int64_t gear_raw = -1;
  bool has(VehicleSignal s) const { return (present >> static_cast<unsigned>(s)) & 1u; }
  double get(VehicleSignal s) const { return value[static_cast<std::size_t>(s)]; }
};

struct VehicleCodecCounts {
  std::uint64_t frames_used = 0;
  std::uint64_t out_of_range = 0;  ///< decoded outside the DBC's [min|max]: dropped
  std::uint64_t unknown_gear = 0;  ///< a gear raw value the DBC/profile does not name
  std::uint64_t short_frames = 0;  ///< payload too short for a bound signal
};

class VehicleCodec {
 public:
  /// Errors name the profile key and the missing message/signal.
  static Result<VehicleCodec> create(const VehicleProfile& profile, const DbcDatabase& dbc);

  /// Decodes a frame; returns false when it carries none of the profile's signals.
  /// Does not allocate.
  bool decode(const CanFrame& frame, VehicleSample& out);
  const VehicleCodecCounts& counts() const { return counts_; }

  /// For the simulator: the message a signal lives in, and encoding an SI value into a frame.
  const DbcMessage* message_of(VehicleSignal s) const;
  bool encode(VehicleSignal s, double value_si, CanFrame& frame) const;
  /// Gear encoding picks the raw value whose mapping gives `g`.
  bool encode_gear(Gear g, CanFrame& frame) const;
  const VehicleProfile& profile() const { return profile_; }

 private:
  struct Bound {
    bool bound = false;
    std::size_t message = 0;  ///< index into messages_
    std::size_t signal = 0;   ///< index into that message's signals
    double to_si = 1.0;
  };
  Gear gear_of(std::int64_t raw) const;

  VehicleProfile profile_;
  std::vector<DbcMessage> messages_;  ///< copies of the bound messages
  std::array<Bound, kVehicleSignalCount> bound_{};
  std::unordered_map<std::uint64_t, std::vector<std::uint8_t>> by_frame_;  ///< id -> signals
  VehicleCodecCounts counts_;
};

}  // namespace berann
