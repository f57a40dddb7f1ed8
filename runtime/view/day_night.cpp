#include <berann/view/day_night.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <numbers>

namespace berann {
namespace {

double sin_deg(double d) {
  return std::sin(d * std::numbers::pi / 180.0);
}
double cos_deg(double d) {
  return std::cos(d * std::numbers::pi / 180.0);
}
double deg(double rad) {
  return rad * 180.0 / std::numbers::pi;
}

}  // namespace

const char* day_night_source_name(DayNightSource s) {
  constexpr const char* kNames[] = {"none", "override", "light_sensor", "sun"};
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "none";
}

Degrees sun_elevation(double utc_s, double lat_deg, double lon_deg) {
  if (!std::isfinite(utc_s) || !std::isfinite(lat_deg) || !std::isfinite(lon_deg))
    return Degrees(std::nan(""));
  const double n = utc_s / 86400.0 + 2440587.5 - 2451545.0;  // days since J2000.0
  const double mean_longitude = 280.460 + 0.9856474 * n;
  const double anomaly = 357.528 + 0.9856003 * n;
  const double ecliptic_longitude =
      mean_longitude + 1.915 * sin_deg(anomaly) + 0.020 * sin_deg(2.0 * anomaly);
  const double obliquity = 23.439 - 0.0000004 * n;
  const double right_ascension = deg(
      std::atan2(cos_deg(obliquity) * sin_deg(ecliptic_longitude), cos_deg(ecliptic_longitude)));
  const double declination = deg(std::asin(sin_deg(obliquity) * sin_deg(ecliptic_longitude)));
  const double gmst = 280.46061837 + 360.98564736629 * n;  // degrees
  const double hour_angle = gmst + lon_deg - right_ascension;
  const double s = sin_deg(lat_deg) * sin_deg(declination) +
                   cos_deg(lat_deg) * cos_deg(declination) * cos_deg(hour_angle);
  return Degrees(deg(std::asin(std::clamp(s, -1.0, 1.0))));
}

DayNight::DayNight(const DayNightConfig& config) : config_(config) {}

double DayNight::update(double t_s, const std::optional<GeoPoint>& place) {
  // The sun's state keeps its hysteresis whichever source wins, so it is current when the
  // sources above it go away.
  bool sun_known = false;
  if (place) {
    const Degrees e = sun_elevation(utc_s_, place->lat_deg, place->lon_deg);
    if (std::isfinite(e.value)) {
      sun_known = true;
      if (e.value < config_.night_below.value) sun_night_ = true;
      if (e.value > config_.day_above.value) sun_night_ = false;
    }
  }
  bool target = false;
  DayNightSource source = DayNightSource::none;
  if (override_) {
    target = *override_, source = DayNightSource::override_;
  } else if (sensor_) {
    target = *sensor_, source = DayNightSource::light_sensor;
  } else if (sun_known) {
    target = sun_night_, source = DayNightSource::sun;
  }
  const bool first = !last_t_s_.has_value();
  if (!first && target != target_night_) ++switches_;
  target_night_ = target;
  source_ = source;
  const double goal = target ? 1.0 : 0.0;
  if (first) {
    if (std::isfinite(t_s)) last_t_s_ = t_s;
    blend_ = goal;
    return blend_;
  }
  if (!std::isfinite(t_s)) return blend_;
  if (t_s < *last_t_s_) {  // the clock stepped back: hold this frame, fade on from here
    last_t_s_ = t_s;
    return blend_;
  }
  const double dt = t_s - *last_t_s_;
  last_t_s_ = t_s;
  const double step = config_.fade_s > 0.0 ? dt / config_.fade_s : 1.0;
  blend_ = goal > blend_ ? std::min(goal, blend_ + step) : std::max(goal, blend_ - step);
  return blend_;
}

}  // namespace berann
