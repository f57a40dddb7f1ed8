/// @file
/// Day or night: which palette the view draws with, and the fade between the two. The target
/// comes from the first source that applies:
///   1. the host's override (an HMI setting: always day, always night);
///   2. the light sensor (a GPIO line), once it has reported;
///   3. the sun: night while its elevation at the scene is below night_below, day again above
///      day_above (hysteresis), once the host has given a UTC time and the scene has a
///      geographic origin;
///   4. else day.
/// The blend (0 day .. 1 night) moves towards the target at 1 / fade_s per second of display
/// time, so a switch takes fade_s and is never a single frame; the first update starts at the
/// target (a display switched on at night starts dark). A non-finite time holds the blend; time
/// running backwards holds it for that update and fades on from the new time. Host time only:
/// nothing sleeps, nothing reads a clock.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>

#include <berann/core/angle.hpp>
#include <berann/geo/local_frame.hpp>

namespace berann {

struct DayNightConfig {
  double fade_s = 3.0;
  Degrees night_below{-4.0};  ///< the sun this far below the horizon: night (civil twilight)
  Degrees day_above{-2.0};
};

enum class DayNightSource : std::uint8_t { none, override_, light_sensor, sun };
const char* day_night_source_name(DayNightSource s);

/// The sun's elevation above the horizon at a place and time (seconds since 1970-01-01 UTC),
/// from the low-precision solar coordinates of the Astronomical Almanac (~0.05 deg over
/// 1950..2050, refraction ignored). NaN for a non-finite input.
Degrees sun_elevation(double utc_s, double lat_deg, double lon_deg);

class DayNight {
 public:
  explicit DayNight(const DayNightConfig& config = {});

  void set_override(std::optional<bool> night) { override_ = night; }
  void set_light_sensor(bool night) { sensor_ = night; }
  /// The UTC time at the display time of the next update (seconds since 1970; NaN: unknown).
  void set_utc(double utc_s) { utc_s_ = utc_s; }

  /// Advances to display time t_s; `place` is where the sun is seen from (none: no sun).
  /// Returns the blend.
  double update(double t_s, const std::optional<GeoPoint>& place);

  double blend() const { return blend_; }
  bool night() const { return target_night_; }
  DayNightSource source() const { return source_; }
  std::uint64_t switches() const { return switches_; }  ///< target changes after the first

 private:
  DayNightConfig config_;
  std::optional<bool> override_, sensor_;
  double utc_s_ = std::numeric_limits<double>::quiet_NaN();
  std::optional<double> last_t_s_;
  bool target_night_ = false;
  bool sun_night_ = false;
  DayNightSource source_ = DayNightSource::none;
  double blend_ = 0.0;
  std::uint64_t switches_ = 0;
};

}  // namespace berann
