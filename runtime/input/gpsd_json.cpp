#include <berann/input/gpsd_json.hpp>

#include <cmath>
#include <cstdio>
#include <ctime>

#include <berann/core/json_reader.hpp>

namespace berann {
namespace {

// gpsd's TPV status (gpsd_json(5)) as the NMEA GGA quality GnssFix carries.
int quality_from_status(int status) {
  switch (status) {
    case 2:
      return 2;  // DGPS
    case 3:
      return 4;  // RTK fixed
    case 4:
      return 5;  // RTK float
    case 5:      // dead reckoning
    case 6:
      return 6;  // GNSS + dead reckoning: estimated, not a measurement
    default:
      return 1;
  }
}

// A TPV report; a bad field fails the reader. No fix (mode 0 or 1): a GnssFix without a
// position, which the pose session counts as an invalid epoch.
void read_tpv(const JsonValue& tpv, double t_s, GnssFix& fix) {
  fix.received_s = t_s;
  const int mode = tpv["mode"].optional_integer<int>(0, 0, 3);
  if (const JsonValue time = tpv["time"]; time.present()) {
    const std::string text = time.string();
    fix.utc_s = parse_iso8601_utc(text);
    if (std::isnan(fix.utc_s))
      tpv["time"].fail("expected an ISO 8601 UTC time");
    else
      fix.time_of_day_s = std::fmod(fix.utc_s, 86400.0);
  }
  fix.fix_dim = mode >= 2 ? mode : 0;
  if (mode >= 2) {
    fix.position.lat_deg = tpv["lat"].number(-90.0, 90.0);
    fix.position.lon_deg = tpv["lon"].number(-180.0, 180.0);
    const JsonValue hae = tpv["altHAE"];
    fix.position.alt_m =
        hae.present() ? hae.number(-1e5, 1e6) : tpv["alt"].optional_number(0.0, -1e5, 1e6);
    fix.has_position = true;
    fix.quality = quality_from_status(tpv["status"].optional_integer<int>(1, 0, 8));
  }
  fix.speed_mps = tpv["speed"].optional_number(kNmeaUnset, -1e3, 1e4);
  fix.course_deg = tpv["track"].optional_number(kNmeaUnset, 0.0, 360.0);
  const double epx = tpv["epx"].optional_number(kNmeaUnset, 0.0, 1e6);
  const double epy = tpv["epy"].optional_number(kNmeaUnset, 0.0, 1e6);
  fix.sigma_lon_m = epx;  // absent: NaN, and the filter takes HDOP or its default
  fix.sigma_lat_m = epy;
}

}  // namespace

double parse_iso8601_utc(std::string_view text) {
  std::tm tm{};
  double seconds = 0.0;
  int consumed = 0;
  const std::string s(text.substr(0, 40));
  if (std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &seconds, &consumed) != 6 ||
      s.c_str()[consumed] != 'Z' || s.c_str()[consumed + 1] != '\0' || tm.tm_mon < 1 ||
      tm.tm_mon > 12 || tm.tm_mday < 1 || tm.tm_mday > 31 || tm.tm_hour > 23 || tm.tm_min > 59 ||
      !(seconds >= 0.0 && seconds < 61.0))
    return kNmeaUnset;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  tm.tm_sec = 0;
  return double(timegm(&tm)) + seconds;
}

void GpsdReader::reset() {
  if (!line_.empty() || overlong_) {
    ++counts_.bad;
    last_problem_ = "gpsd: a partial line at the end of the connection";
  }
  line_.clear();
  overlong_ = false;
}

bool GpsdReader::take_line(double t_s, GnssFix& fix) {
  ++counts_.lines;
  const bool overlong = overlong_;
  overlong_ = false;
  if (!line_.empty() && line_.back() == '\r') line_.pop_back();
  if (overlong) {
    line_.clear();
    ++counts_.bad;
    last_problem_ = "gpsd: a line longer than " + std::to_string(kMaxLineBytes) + " bytes";
    return false;
  }
  JsonReader reader("gpsd line " + std::to_string(counts_.lines));
  const nlohmann::json doc = reader.parse(line_);
  line_.clear();
  const JsonValue root = reader.root(doc);
  const std::string cls = reader.failed() ? std::string() : root["class"].string();
  bool tpv = false;
  if (reader.failed()) {
    // not JSON, or no class: below
  } else if (cls == "TPV") {
    ++counts_.tpv;
    read_tpv(root, t_s, fix);
    tpv = !reader.failed();
    if (tpv && fix.has_position) ++counts_.fixes;
  } else if (cls == "ERROR") {
    ++counts_.errors;
    last_problem_ = "gpsd: " + root["message"].optional_string("ERROR without a message");
  } else if (cls == "DEVICE") {
    ++counts_.other;
    // gpsd reports a receiver it lost as a DEVICE whose "activated" is 0 (not a time string).
    const JsonValue activated = root["activated"];
    if (activated.is_number()) {
      ++counts_.devices_lost;
      last_problem_ = "gpsd: device " + root["path"].optional_string("?") + " deactivated";
    }
  } else {
    ++counts_.other;
  }
  if (reader.failed()) {
    ++counts_.bad;
    last_problem_ = reader.error().message;
    return false;
  }
  return tpv;
}

}  // namespace berann
