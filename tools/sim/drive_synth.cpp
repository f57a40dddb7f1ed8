#include "sim/drive_synth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <glm/geometric.hpp>

#include <berann/core/angle.hpp>
#include <berann/core/file_io.hpp>
#include <berann/core/text_fields.hpp>
#include <berann/input/nmea.hpp>

namespace berann::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMpsToKnots = 3600.0 / 1852.0;

// The driven path: the route resampled every metre and smoothed, with its heading,
// curvature and altitude per sample.
struct Path {
  std::vector<glm::dvec2> p;
  std::vector<double> s, heading, curvature, alt;
  double length() const { return s.back(); }

  // Linear interpolation of position, heading and altitude at distance s.
  void at(double sq, glm::dvec2& pos, double& hd, double& z) const {
    sq = std::clamp(sq, 0.0, length());
    const auto it = std::upper_bound(s.begin(), s.end(), sq);
    const std::size_t i =
        std::min<std::size_t>(static_cast<std::size_t>(it - s.begin()), s.size() - 1);
    const std::size_t a = i == 0 ? 0 : i - 1;
    const double span = s[i] - s[a];
    const double u = span > 0.0 ? (sq - s[a]) / span : 0.0;
    pos = p[a] + u * (p[i] - p[a]);
    hd = heading[a] + u * wrap_pi(heading[i] - heading[a]);
    z = alt[a] + u * (alt[i] - alt[a]);
  }
};

Path make_path(const Route& route, const LocalFrame& frame, double smooth_m) {
  // Route vertices in ENU (dropping stationary repeats) with their altitude.
  std::vector<glm::dvec3> v;
  for (const GeoPoint& g : route.points) {
    const glm::dvec3 e = frame.to_enu(g);
    if (v.empty() || std::hypot(e.x - v.back().x, e.y - v.back().y) >= 0.5) v.push_back(e);
  }
  Path path;
  // Resample every metre.
  double carry = 0.0;
  path.p.push_back({v[0].x, v[0].y});
  path.alt.push_back(v[0].z);
  for (std::size_t i = 1; i < v.size(); ++i) {
    const glm::dvec2 a(v[i - 1].x, v[i - 1].y);
    const glm::dvec2 b(v[i].x, v[i].y);
    const double len = glm::length(b - a);
    double d = 1.0 - carry;
    while (d <= len) {
      path.p.push_back(a + (d / len) * (b - a));
      path.alt.push_back(v[i - 1].z + (d / len) * (v[i].z - v[i - 1].z));
      d += 1.0;
    }
    carry = len - (d - 1.0);
  }
  if (glm::length(path.p.back() - glm::dvec2(v.back().x, v.back().y)) > 0.1) {
    path.p.emplace_back(v.back().x, v.back().y);
    path.alt.push_back(v.back().z);
  }
  // Smooth (three box passes over +-smooth_m/2; the ends stay).
  const int half = std::max(1, static_cast<int>(smooth_m / 2.0));
  const int n = static_cast<int>(path.p.size());
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<glm::dvec2> q = path.p;
    for (int i = 1; i + 1 < n; ++i) {
      const int w = std::min({half, i, n - 1 - i});
      glm::dvec2 sum(0.0);
      for (int k = -w; k <= w; ++k) sum += path.p[static_cast<std::size_t>(i + k)];
      q[static_cast<std::size_t>(i)] = sum / static_cast<double>(2 * w + 1);
    }
    path.p = std::move(q);
  }
  path.s.assign(path.p.size(), 0.0);
  for (std::size_t i = 1; i < path.p.size(); ++i)
    path.s[i] = path.s[i - 1] + glm::length(path.p[i] - path.p[i - 1]);
  path.heading.assign(path.p.size(), 0.0);
  for (std::size_t i = 0; i < path.p.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = std::min(i + 1, path.p.size() - 1);
    const glm::dvec2 d = path.p[b] - path.p[a];
    path.heading[i] = std::atan2(d.y, d.x);
  }
  path.curvature.assign(path.p.size(), 0.0);
  for (std::size_t i = 1; i + 1 < path.p.size(); ++i) {
    const double ds = path.s[i + 1] - path.s[i - 1];
    if (ds > 1e-6) path.curvature[i] = wrap_pi(path.heading[i + 1] - path.heading[i - 1]) / ds;
  }
  return path;
}

// Time -> distance along the path, from the speed profile.
struct Schedule {
  std::vector<double> t, s;  // monotone; dwells repeat s
  double at(double tq) const {
    if (tq <= t.front()) return s.front();
    if (tq >= t.back()) return s.back();
    const auto it = std::upper_bound(t.begin(), t.end(), tq);
    const std::size_t i = static_cast<std::size_t>(it - t.begin());
    const double u = (tq - t[i - 1]) / std::max(t[i] - t[i - 1], 1e-12);
    return s[i - 1] + u * (s[i] - s[i - 1]);
  }
};

Schedule make_schedule(const Path& path, const SimConfig& c) {
  const std::size_t n = path.s.size();
  std::vector<double> v(n);
  std::vector<bool> stop(n, false);
  stop.front() = stop.back() = true;
  for (double at : c.stops_at_m) {
    const auto it = std::lower_bound(path.s.begin(), path.s.end(), at);
    if (it != path.s.end()) stop[static_cast<std::size_t>(it - path.s.begin())] = true;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double k = std::fabs(path.curvature[i]);
    v[i] = stop[i]
               ? 0.0
               : std::min(c.max_speed_mps, k > 1e-6 ? std::sqrt(c.lateral_accel_mps2 / k) : 1e9);
  }
  for (std::size_t i = 1; i < n; ++i)
    v[i] = std::min(
        v[i], std::sqrt(v[i - 1] * v[i - 1] + 2.0 * c.accel_mps2 * (path.s[i] - path.s[i - 1])));
  for (std::size_t i = n - 1; i-- > 0;)
    v[i] = std::min(
        v[i], std::sqrt(v[i + 1] * v[i + 1] + 2.0 * c.decel_mps2 * (path.s[i + 1] - path.s[i])));
  Schedule sc;
  double t = 0.0;
  sc.t.push_back(t);
  sc.s.push_back(0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (stop[i]) {
      t += c.dwell_s;
      sc.t.push_back(t);
      sc.s.push_back(path.s[i]);
    }
    const double vm = 0.5 * (v[i] + v[i + 1]);
    t += (path.s[i + 1] - path.s[i]) / std::max(vm, 0.05);
    sc.t.push_back(t);
    sc.s.push_back(path.s[i + 1]);
  }
  t += c.dwell_s;
  sc.t.push_back(t);
  sc.s.push_back(path.length());
  return sc;
}

struct State {
  glm::dvec2 pos;
  double alt, heading, speed, yaw_rate, s;
};

State state_at(const Path& path, const Schedule& sc, double t) {
  constexpr double h = 0.02;
  State st{};
  const double s0 = sc.at(t - h);
  const double s1 = sc.at(t + h);
  st.s = sc.at(t);
  glm::dvec2 p0, p1;
  double h0, h1, z0, z1;
  path.at(st.s, st.pos, st.heading, st.alt);
  path.at(s0, p0, h0, z0);
  path.at(s1, p1, h1, z1);
  st.speed = (s1 - s0) / (2.0 * h);
  st.yaw_rate = wrap_pi(h1 - h0) / (2.0 * h);
  return st;
}

std::string ddmmyy(double utc_s) {
  // Civil date from days since the epoch (Howard Hinnant's algorithm).
  long z = static_cast<long>(std::floor(utc_s / 86400.0)) + 719468;
  const long era = (z >= 0 ? z : z - 146096) / 146097;
  const long doe = z - era * 146097;
  const long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const long mp = (5 * doy + 2) / 153;
  const long d = doy - (153 * mp + 2) / 5 + 1;
  const long m = mp < 10 ? mp + 3 : mp - 9;
  const long y = yoe + era * 400 + (m <= 2);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%02d%02d%02d", static_cast<int>(d % 100),
                static_cast<int>(m % 100), static_cast<int>(y % 100));
  return buf;
}

std::string lat_field(double lat) {
  return nmea_angle_field(lat, 2, 'N', 'S');
}
std::string lon_field(double lon) {
  return nmea_angle_field(lon, 3, 'E', 'W');
}

// `v` with `decimals` digits after the point, at any magnitude (no fixed-size buffer to cut it).
std::string fixed(double v, int decimals) {
  std::string s;
  text::append_fixed(s, v, decimals);
  return s;
}

bool in_outage(const SimConfig& c, double tau) {
  for (const Outage& o : c.outages)
    if (tau >= o.start_s && tau < o.start_s + o.duration_s) return true;
  return false;
}

// A turning loop for a car at `end` heading `heading_rad` (ENU): three arcs of radius r, right
// 60 deg, left 300 deg, right 60 deg (at 60 deg the middle arc's centre lies on the road's
// axis, so the loop closes at `end`, heading the other way). Points every 2 m or less, `end`
// itself left out.
std::vector<glm::dvec2> turning_loop(glm::dvec2 end, double heading_rad, double r) {
  std::vector<glm::dvec2> out;
  glm::dvec2 pos = end;
  double heading = heading_rad;
  auto arc = [&](double turn_rad) {  // positive: to the left
    const double side = turn_rad > 0.0 ? 1.0 : -1.0;
    const glm::dvec2 centre = pos + side * r * glm::dvec2(-std::sin(heading), std::cos(heading));
    const double from = heading - side * 0.5 * kPi;  // the direction of pos seen from the centre
    const int n = std::max(2, static_cast<int>(std::ceil(std::fabs(turn_rad) * r / 2.0)));
    for (int i = 1; i <= n; ++i) {
      const double a = from + turn_rad * i / n;
      out.push_back(centre + r * glm::dvec2(std::cos(a), std::sin(a)));
    }
    pos = out.back();
    heading += turn_rad;
  };
  arc(-kPi / 3.0);
  arc(5.0 * kPi / 3.0);
  arc(-kPi / 3.0);
  out.pop_back();  // `end` again
  return out;
}

}  // namespace

Route there_and_back(const Route& route, int legs, double turn_radius_m) {
  Route out{route.name + " (there and back)", {}, 0, {}};
  for (int leg = 0; leg < legs; ++leg) {
    std::vector<GeoPoint> pts = route.points;
    if (leg % 2 == 1) std::reverse(pts.begin(), pts.end());
    if (leg > 0 && !out.points.empty()) {
      // The arrival direction: from the last point at least 5 m before the end.
      const GeoPoint end = out.points.back();
      const LocalFrame frame(end);
      glm::dvec2 back(0.0);
      for (std::size_t i = out.points.size(); i-- > 0;) {
        const glm::dvec3 e = frame.to_enu(out.points[i]);
        if (std::hypot(e.x, e.y) >= 5.0) {
          back = {e.x, e.y};
          break;
        }
      }
      if (back != glm::dvec2(0.0))
        for (const glm::dvec2& p :
             turning_loop({0.0, 0.0}, std::atan2(-back.y, -back.x), turn_radius_m))
          out.points.push_back(frame.to_geo({p.x, p.y, 0.0}));
    }
    out.points.insert(out.points.end(), pts.begin() + (leg == 0 ? 0 : 1), pts.end());
  }
  return out;
}

std::string nmea_time_field(double utc_s) {
  const double tod = std::fmod(utc_s, 86400.0);
  const int hh = static_cast<int>(tod / 3600.0);
  const int mm = static_cast<int>((tod - hh * 3600) / 60.0);
  const double ss = tod - hh * 3600 - mm * 60;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d%02d%05.2f", hh, mm, std::floor(ss * 100.0 + 0.5) / 100.0);
  return buf;
}

std::string nmea_angle_field(double value_deg, int deg_digits, char positive, char negative) {
  // Round to the written 1e-6 minute first, then split: 48.9999999999 deg is 4900.000000,
  // never 4859.999999... printed as 4860.000000 (60 minutes is rejected by a parser).
  const long long micro_min = std::llround(std::fabs(value_deg) * 60.0e6);
  const long long deg = micro_min / 60000000;
  const long long rest = micro_min % 60000000;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%0*lld%02lld.%06lld,%c", deg_digits, deg, rest / 1000000,
                rest % 1000000, value_deg >= 0 ? positive : negative);
  return buf;
}

std::string sim_dbc_text() {
  return R"dbc(VERSION "berann-sim 1"

NS_ :
    CM_
    VAL_

BS_:

BU_: SIM NAV

BO_ 416 VEHICLE_DYNAMICS: 8 SIM
 SG_ SPEED : 7|16@0+ (0.01,0) [0|300] "kph" NAV
 SG_ YAW_RATE : 16|16@1- (0.01,0) [-300|300] "deg/s" NAV
 SG_ STEER_ANGLE : 39|16@0- (0.1,0) [-800|800] "deg" NAV
 SG_ GEAR : 48|4@1+ (1,0) [0|15] "" NAV
 SG_ COUNTER : 60|4@1+ (1,0) [0|15] "" NAV

BO_ 432 WHEEL_SPEEDS: 8 SIM
 SG_ WHEEL_FL : 0|16@1+ (0.01,0) [0|300] "kph" NAV
 SG_ WHEEL_FR : 16|16@1+ (0.01,0) [0|300] "kph" NAV
 SG_ WHEEL_RL : 32|16@1+ (0.01,0) [0|300] "kph" NAV
 SG_ WHEEL_RR : 48|16@1+ (0.01,0) [0|300] "kph" NAV

BO_ 1792 DIAG: 8 SIM
 SG_ PAGE M : 0|8@1+ (1,0) [0|255] "" NAV
 SG_ BATTERY_V m0 : 8|16@1+ (0.001,0) [0|20] "V" NAV
 SG_ COOLANT_C m1 : 8|8@1+ (1,-40) [-40|215] "degC" NAV

CM_ SG_ 416 YAW_RATE "positive counter-clockwise (turning left)";
CM_ SG_ 416 STEER_ANGLE "steering wheel angle, positive to the left";
VAL_ 416 GEAR 0 "P" 1 "R" 2 "N" 3 "D" 15 "SNA" ;
)dbc";
}

VehicleProfile sim_vehicle_profile(YawSource yaw_source) {
  VehicleProfile p;
  p.name = "berann-sim hatchback";
  p.wheelbase_m = 2.65;
  p.steering_ratio = 15.5;
  p.track_width_m = 1.55;
  p.yaw_source = yaw_source;
  p.speed_sigma_mps = 0.1;
  p.yaw_rate_sigma_rps = 0.01;
  auto bind = [&p](VehicleSignal s, const char* msg, const char* sig) {
    SignalBinding& b = p.binding(s);
    b.bound = true;
    b.message = msg;
    b.signal = sig;
  };
  bind(VehicleSignal::speed, "VEHICLE_DYNAMICS", "SPEED");
  bind(VehicleSignal::yaw_rate, "VEHICLE_DYNAMICS", "YAW_RATE");
  bind(VehicleSignal::steering_angle, "VEHICLE_DYNAMICS", "STEER_ANGLE");
  bind(VehicleSignal::wheel_speed_fl, "WHEEL_SPEEDS", "WHEEL_FL");
  bind(VehicleSignal::wheel_speed_fr, "WHEEL_SPEEDS", "WHEEL_FR");
  bind(VehicleSignal::wheel_speed_rl, "WHEEL_SPEEDS", "WHEEL_RL");
  bind(VehicleSignal::wheel_speed_rr, "WHEEL_SPEEDS", "WHEEL_RR");
  bind(VehicleSignal::gear, "VEHICLE_DYNAMICS", "GEAR");
  p.binding(VehicleSignal::gear).gear_values = {
      {"P", Gear::park}, {"R", Gear::reverse}, {"N", Gear::neutral}, {"D", Gear::drive}};
  return p;
}

Result<SimDrive> synthesize_drive(const Route& route, const SimConfig& c) {
  if (route.points.size() < 2) return Error{"berann-sim: the route needs at least 2 points"};
  if (!(c.gnss_rate_hz > 0.0 && c.gnss_rate_hz <= 20.0))
    return Error{"berann-sim: GNSS rate must be in (0, 20] Hz"};
  if (!(c.can_rate_hz >= 1.0 && c.can_rate_hz <= 1000.0))
    return Error{"berann-sim: CAN rate must be in [1, 1000] Hz"};
  SimDrive drive;
  drive.route = route;
  const LocalFrame frame(route.points.front());
  const Path path = make_path(route, frame, c.smooth_m);
  if (path.length() < 10.0) return Error{"berann-sim: the route is shorter than 10 m"};
  const Schedule sched = make_schedule(path, c);
  drive.length_m = path.length();
  drive.duration_s = sched.t.back();
  drive.dbc_text = sim_dbc_text();
  drive.profile = sim_vehicle_profile(c.yaw_source);
  Result<DbcDatabase> dbc = DbcDatabase::parse(drive.dbc_text, "vehicle.dbc");
  if (!dbc.ok()) return dbc.error();
  Result<VehicleCodec> codec = VehicleCodec::create(drive.profile, *dbc);
  if (!codec.ok()) return codec.error();

  std::mt19937_64 rng(c.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double t0 = c.start_utc_s;

  // CAN and truth at the CAN rate.
  const DbcMessage* dyn = codec->message_of(VehicleSignal::speed);
  const DbcMessage* wheels = codec->message_of(VehicleSignal::wheel_speed_rl);
  const int ticks = static_cast<int>(drive.duration_s * c.can_rate_hz) + 1;
  drive.truth.reserve(static_cast<std::size_t>(ticks));
  std::uint8_t counter = 0;
  for (int i = 0; i < ticks; ++i) {
    const double tau = i / c.can_rate_hz;
    const State st = state_at(path, sched, tau);
    TruthRow row;
    row.t_s = t0 + tau;
    const glm::dvec3 g{st.pos.x, st.pos.y, st.alt};
    row.geo = frame.to_geo(g);
    row.yaw_enu_rad = st.heading;
    row.speed_mps = st.speed;
    row.yaw_rate_rps = st.yaw_rate;
    row.s_m = st.s;
    row.outage = in_outage(c, tau);
    drive.truth.push_back(row);
    if (c.can_stop_after_s >= 0.0 && tau > c.can_stop_after_s) continue;
    EncodedSample e;
    e.t_s = row.t_s;
    e.gear = (st.s <= 0.0 || st.s >= path.length()) && st.speed < 0.01 ? Gear::park : Gear::drive;
    const double scale = 1.0 + c.speed_scale_error;
    e.speed_mps = std::max(0.0, st.speed * scale + c.speed_noise_mps * normal(rng));
    e.yaw_rate_rps = st.yaw_rate + c.yaw_rate_bias_rps + c.yaw_rate_noise_rps * normal(rng);
    const double kappa = st.speed > 0.3 ? st.yaw_rate / st.speed : 0.0;
    e.steering_rad = std::atan(drive.profile.wheelbase_m * kappa) * drive.profile.steering_ratio +
                     0.005 * normal(rng);
    const double half_track_yaw = 0.5 * drive.profile.track_width_m * st.yaw_rate;
    e.wheel_rl_mps =
        std::max(0.0, (st.speed - half_track_yaw) * scale + c.speed_noise_mps * normal(rng));
    e.wheel_rr_mps =
        std::max(0.0, (st.speed + half_track_yaw) * scale + c.speed_noise_mps * normal(rng));
    CanFrame f1;
    f1.id = dyn->id;
    f1.len = static_cast<std::uint8_t>(dyn->dlc);
    (void)codec->encode(VehicleSignal::speed, e.speed_mps, f1);
    (void)codec->encode(VehicleSignal::yaw_rate, e.yaw_rate_rps, f1);
    (void)codec->encode(VehicleSignal::steering_angle, e.steering_rad, f1);
    (void)codec->encode_gear(e.gear, f1);
    (void)encode_signal(*dyn->signal("COUNTER"), counter++ & 0xF, f1.data.data(), f1.len);
    CanFrame f2;
    f2.id = wheels->id;
    f2.len = static_cast<std::uint8_t>(wheels->dlc);
    (void)codec->encode(VehicleSignal::wheel_speed_fl, e.wheel_rl_mps, f2);
    (void)codec->encode(VehicleSignal::wheel_speed_fr, e.wheel_rr_mps, f2);
    (void)codec->encode(VehicleSignal::wheel_speed_rl, e.wheel_rl_mps, f2);
    (void)codec->encode(VehicleSignal::wheel_speed_rr, e.wheel_rr_mps, f2);
    drive.can.push_back({row.t_s, f1});
    drive.can.push_back({row.t_s + 0.0002, f2});
    drive.encoded.push_back(e);
  }

  // GNSS epochs.
  const double dt = 1.0 / c.gnss_rate_hz;
  const double decay = std::exp(-dt / c.gnss_bias_tau_s);
  const double drive_noise = c.gnss_bias_sigma_m * std::sqrt(1.0 - decay * decay);
  glm::dvec2 bias(c.gnss_bias_sigma_m * normal(rng), c.gnss_bias_sigma_m * normal(rng));
  const double p_multipath = c.multipath_per_min / 60.0 * dt;
  const double claimed_sigma =
      std::sqrt(c.gnss_sigma_m * c.gnss_sigma_m + c.gnss_bias_sigma_m * c.gnss_bias_sigma_m);
  const int epochs = static_cast<int>(drive.duration_s * c.gnss_rate_hz) + 1;
  for (int k = 0; k < epochs; ++k) {
    const double tau = k * dt;
    const double utc = t0 + tau;
    const std::string time = nmea_time_field(utc);
    const std::string date = ddmmyy(utc);
    bias = decay * bias + glm::dvec2(drive_noise * normal(rng), drive_noise * normal(rng));
    const double u = uniform(rng);
    const double dir = 2.0 * kPi * uniform(rng);
    auto emit = [&](const std::string& body) {
      drive.nmea.emplace_back(utc, nmea_with_checksum(body));
    };
    if (in_outage(c, tau)) {
      ++drive.outage_epochs;
      emit("GNRMC," + time + ",V,,,,,,," + date + ",,,N,V");
      emit("GNGGA," + time + ",,,,,0,00,99.9,,M,,M,,");
      emit("GNGSA,A,1,,,,,,,,,,,,,99.9,99.9,99.9,1");
      continue;
    }
    const State st = state_at(path, sched, tau);
    drive.gnss_bias.push_back({bias, st.heading});
    glm::dvec2 meas =
        st.pos + bias + glm::dvec2(c.gnss_sigma_m * normal(rng), c.gnss_sigma_m * normal(rng));
    if (u < p_multipath) {
      ++drive.multipath_epochs;
      drive.multipath_utc_s.push_back(utc);
      meas += c.multipath_jump_m * glm::dvec2(std::cos(dir), std::sin(dir));
    }
    const GeoPoint g = frame.to_geo({meas.x, meas.y, st.alt});
    const double speed = std::max(0.0, st.speed + 0.1 * normal(rng));
    const double course_deg = std::fmod(
        360.0 + 90.0 - (st.heading + 0.1 / std::max(st.speed, 0.5) * normal(rng)) * 180.0 / kPi,
        360.0);
    const bool moving = speed > 0.3;
    const double geoid = 47.0;
    const double hdop = std::clamp(claimed_sigma / 2.5, 0.5, 20.0);
    const std::string rmc_speed =
        fixed(speed * kMpsToKnots, 3) + "," + (moving ? fixed(course_deg, 2) : std::string());
    emit("GNRMC," + time + ",A," + lat_field(g.lat_deg) + "," + lon_field(g.lon_deg) + "," +
         rmc_speed + "," + date + ",,,A,V");
    emit("GNGGA," + time + "," + lat_field(g.lat_deg) + "," + lon_field(g.lon_deg) + ",1,12," +
         fixed(hdop, 1) + "," + fixed(g.alt_m - geoid, 1) + ",M," + fixed(geoid, 1) + ",M,,");
    emit("GNGSA,A,3,01,03,07,08,11,14,17,19,22,28,,," + fixed(hdop * 1.6, 1) + "," +
         fixed(hdop, 1) + "," + fixed(hdop * 1.3, 1) + ",1");
    const std::string sigma = fixed(claimed_sigma, 1);
    emit("GNGST," + time + "," + sigma + "," + sigma + "," + sigma + ",0.0," +
         fixed(claimed_sigma, 2) + "," + fixed(claimed_sigma, 2) + "," +
         fixed(1.5 * claimed_sigma, 2));
  }
  return drive;
}

Status write_drive_folder(const SimDrive& drive, const std::string& dir) {
  if (Status st = make_directories(dir); !st.ok()) return st;
  std::string nmea;
  nmea.reserve(drive.nmea.size() * 80);
  for (const auto& [t, s] : drive.nmea) {
    nmea += s;
    nmea += "\r\n";
  }
  std::string can;
  can.reserve(drive.can.size() * 48);
  for (const auto& e : drive.can) {
    can += format_candump_line(e.time_s, "can0", e.frame);
    can += '\n';
  }
  std::string truth = "t_s,lat_deg,lon_deg,alt_m,yaw_enu_rad,speed_mps,yaw_rate_rps,s_m,outage\n";
  double next_t = -1e300;
  for (const TruthRow& r : drive.truth) {
    if (r.t_s + 1e-9 < next_t) continue;  // 10 Hz is plenty for the truth file
    next_t = r.t_s + 0.1;
    const std::pair<double, int> fields[] = {
        {r.t_s, 3},         {r.geo.lat_deg, 9}, {r.geo.lon_deg, 9},  {r.geo.alt_m, 2},
        {r.yaw_enu_rad, 6}, {r.speed_mps, 4},   {r.yaw_rate_rps, 6}, {r.s_m, 3}};
    for (const auto& [value, decimals] : fields) {
      text::append_fixed(truth, value, decimals);
      truth += ',';
    }
    truth += r.outage ? "1\n" : "0\n";
  }
  for (const auto& [name, text] : {std::pair<std::string, const std::string*>{"drive.nmea", &nmea},
                                   {"drive.candump", &can},
                                   {"vehicle.dbc", &drive.dbc_text},
                                   {"truth.csv", &truth}}) {
    if (Status st = write_text_file(dir + "/" + name, *text); !st.ok()) return st;
  }
  if (Status st = write_text_file(dir + "/vehicle.json", vehicle_profile_to_json(drive.profile));
      !st.ok())
    return st;
  return write_text_file(dir + "/route.gpx", route_to_gpx(drive.route));
}

}  // namespace berann::sim
