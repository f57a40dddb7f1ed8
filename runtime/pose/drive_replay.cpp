#include <berann/core/angle.hpp>
#include <berann/pose/drive_replay.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <berann/core/file_io.hpp>
#include <berann/core/text_fields.hpp>
#include <berann/input/gnss_fix.hpp>

namespace berann {

namespace {

bool exists(const std::string& p) {
  std::error_code ec;
  return std::filesystem::exists(p, ec);
}

// truth.csv: t_s,lat_deg,lon_deg,alt_m,yaw_enu_rad,speed_mps,yaw_rate_rps,s_m,outage
Result<std::vector<TruthSample>> read_truth(const std::string& path) {
  Result<std::string> text = read_text_file(path);
  if (!text.ok()) return text.error();
  std::vector<TruthSample> out;
  int line_no = 0;
  std::string problem;
  text::for_each_field(*text, '\n', [&](std::string_view line) {
    ++line_no;
    line = text::trim(line);
    if (line.empty() || line_no == 1) return true;
    double v[9] = {};
    int n = 0;
    text::for_each_field(line, ',', [&](std::string_view f) {
      if (n < 9) {
        const auto d = text::to_double(text::trim(f));
        v[n] = d.value_or(std::nan(""));
      }
      ++n;
      return true;
    });
    if (n < 9 || std::isnan(v[0]) || std::isnan(v[1]) || std::isnan(v[2])) {
      if (problem.empty())
        problem = path + ":" + std::to_string(line_no) +
                  ": expected 9 numbers t_s,lat_deg,lon_deg,alt_m,yaw_enu_rad,speed_mps,"
                  "yaw_rate_rps,s_m,outage";
      return true;
    }
    TruthSample s;
    s.t_s = v[0];
    s.geo = {v[1], v[2], v[3]};
    s.yaw_enu_rad = v[4];
    s.speed_mps = v[5];
    s.s_m = v[7];
    s.in_outage = v[8] != 0.0;
    out.push_back(s);
    return true;
  });
  if (out.empty()) return Error{problem.empty() ? path + ": no truth rows" : problem};
  return out;
}

}  // namespace

TimedNmeaLog time_nmea_log(std::string_view text, const NmeaLogTiming& timing) {
  std::vector<std::string> sentences;
  NmeaSplitter splitter;
  auto keep = [&](std::string_view s) { sentences.emplace_back(s); };
  splitter.feed(text, keep);
  splitter.finish(keep);
  std::vector<NmeaParse> parsed;
  parsed.reserve(sentences.size());
  UtcDayClock day;
  for (const std::string& s : sentences) {
    parsed.push_back(parse_nmea_sentence(s));
    const NmeaRecord& r = parsed.back().record;
    if (parsed.back().verdict == NmeaVerdict::parsed && r.date_days >= 0) {
      day.set_date(r.date_days);  // sentences before the first date take the first date
      break;
    }
  }
  for (std::size_t i = parsed.size(); i < sentences.size(); ++i)
    parsed.push_back(parse_nmea_sentence(sentences[i]));

  TimedNmeaLog out;
  out.sentences.reserve(sentences.size());
  double last_raw_s = std::nan("");  // the receiver's time of the previous timed sentence
  double shift_s = 0.0;              // added to the receiver's time since the last jump
  double step_s = 1.0;               // the last regular epoch step
  double t = std::nan("");
  // An epoch far ahead of the cadence is suspect until the next one: when that one is back on
  // the clock from before, the suspect was a time from the future: its sentences take the time
  // of the epoch before it (the session drops its fix) and nothing after it moves.
  struct Before {
    bool suspect = false;
    std::size_t first = 0;  // the suspect epoch's first sentence
    double raw_s = 0.0, suspect_raw_s = 0.0, shift_s = 0.0, step_s = 1.0, t = 0.0;
    std::uint64_t clock_jumps = 0;
  } before;
  for (std::size_t i = 0; i < sentences.size(); ++i) {
    const NmeaRecord& r = parsed[i].record;
    if (parsed[i].verdict == NmeaVerdict::parsed) {
      if (r.date_days >= 0) day.set_date(r.date_days);
      if (!std::isnan(r.time_of_day_s)) {
        double raw_s = day.utc_s(r.time_of_day_s);
        if (std::isnan(raw_s)) raw_s = r.time_of_day_s;  // no date anywhere: day 0
        if (before.suspect && raw_s != before.suspect_raw_s) {
          const double back_s = raw_s - before.raw_s;
          if (back_s > -timing.max_backward_s && back_s <= 3.0 * before.step_s) {
            ++out.future_epochs;
            for (std::size_t k = before.first; k < i; ++k) out.sentences[k].first = before.t;
            last_raw_s = before.raw_s;
            shift_s = before.shift_s;
            step_s = before.step_s;
            out.clock_jumps = before.clock_jumps;
          }
          before.suspect = false;
        }
        const double dt = raw_s - last_raw_s;
        const bool suspect = dt > std::max(3.0 * step_s, 2.0) && dt <= timing.max_forward_s;
        if (suspect) before = {true, i, last_raw_s, raw_s, shift_s, step_s, t, out.clock_jumps};
        if (dt < -timing.max_backward_s || dt > timing.max_forward_s) {
          // A clock jump: carry on one regular step after the last good epoch.
          ++out.clock_jumps;
          shift_s = (last_raw_s + shift_s + step_s) - raw_s;
        } else if (dt > 0.0 && !suspect) {
          step_s = dt;
        }
        last_raw_s = raw_s;
        t = raw_s + shift_s + timing.offset_s;
      }
    }
    out.sentences.emplace_back(t, std::move(sentences[i]));
  }
  // Sentences before the first timed one take its time (0 when nothing is timed).
  const auto first_timed = std::find_if(out.sentences.begin(), out.sentences.end(),
                                        [](const auto& e) { return !std::isnan(e.first); });
  const double first_t = first_timed == out.sentences.end() ? 0.0 : first_timed->first;
  for (auto it = out.sentences.begin(); it != first_timed; ++it) it->first = first_t;
  return out;
}

Result<DriveReplay> DriveReplay::open(const std::string& dir, const DriveReplayOptions& options) {
  const std::string nmea_path = dir + "/drive.nmea";
  Result<std::string> nmea_text = read_text_file(nmea_path);
  if (!nmea_text.ok()) return Error{"drive folder " + dir + ": " + nmea_text.error().message};

  DriveReplayInfo info;
  std::optional<VehicleCodec> codec;
  std::vector<CandumpLog::Entry> can;
  const std::string can_path = dir + "/drive.candump";
  if (options.use_can && exists(can_path)) {
    Result<DbcDatabase> dbc = DbcDatabase::load(dir + "/vehicle.dbc");
    if (!dbc.ok()) return Error{"drive folder " + dir + ": " + dbc.error().message};
    Result<VehicleProfile> profile = load_vehicle_profile(dir + "/vehicle.json");
    if (!profile.ok()) return Error{"drive folder " + dir + ": " + profile.error().message};
    Result<VehicleCodec> c = VehicleCodec::create(*profile, *dbc);
    if (!c.ok()) return Error{dir + "/vehicle.json: " + c.error().message};
    codec.emplace(std::move(*c));
    Result<CandumpLog> log = read_candump_file(can_path);
    if (!log.ok()) return Error{"drive folder " + dir + ": " + log.error().message};
    info.candump_bad_lines = log->bad_lines;
    for (auto& w : log->first_errors) info.warnings.push_back(std::move(w));
    for (auto& w : dbc->warnings()) info.warnings.push_back(w);
    can = std::move(log->frames);
  }

  std::optional<Route> route;
  const std::string route_path =
      options.route_path.empty() ? dir + "/route.gpx" : options.route_path;
  if (options.match_route && (!options.route_path.empty() || exists(route_path))) {
    Result<Route> r = load_route(route_path);
    if (!r.ok()) return r.error();
    route.emplace(std::move(*r));
  }

  PoseSessionConfig config = options.session;
  std::vector<TruthSample> truth;
  if (exists(dir + "/truth.csv")) {
    Result<std::vector<TruthSample>> t = read_truth(dir + "/truth.csv");
    if (!t.ok()) return t.error();
    truth = std::move(*t);
    // Without a scene or route origin, use the truth's first point so frames agree.
    if (!config.origin && !route) config.origin = truth.front().geo;
  }
  DriveReplay replay(PoseSession(config, std::move(codec), route));
  replay.route_ = std::move(route);
  NmeaLogTiming timing;
  timing.offset_s = options.gnss_time_offset_s;
  timing.max_backward_s = config.filter.out_of_order_tolerance_s;
  TimedNmeaLog timed = time_nmea_log(*nmea_text, timing);
  info.nmea_clock_jumps = timed.clock_jumps;
  info.nmea_future_epochs = timed.future_epochs;
  for (auto& [t, s] : timed.sentences) replay.nmea_.push_back({t, std::move(s)});
  replay.can_ = std::move(can);
  replay.truth_ = std::move(truth);
  info.nmea_sentences = replay.nmea_.size();
  info.can_frames = replay.can_.size();
  replay.info_ = std::move(info);
  // Over every event: a log's times need not be sorted (a backward step, a logger's clock).
  double lo = 1e300;
  double hi = -1e300;
  for (const Sentence& s : replay.nmea_) {
    lo = std::min(lo, s.t_s);
    hi = std::max(hi, s.t_s);
  }
  for (const CandumpLog::Entry& e : replay.can_) {
    lo = std::min(lo, e.time_s);
    hi = std::max(hi, e.time_s);
  }
  if (lo > hi) return Error{"drive folder " + dir + ": no NMEA sentence and no CAN frame"};
  replay.start_s_ = lo;
  replay.end_s_ = hi;
  return replay;
}

bool DriveReplay::step_until(double t_s) {
  // Two sorted-as-recorded streams merged by time; ties go to CAN (odometry before the fix).
  while (true) {
    const bool has_nmea = next_nmea_ < nmea_.size() && nmea_[next_nmea_].t_s <= t_s;
    const bool has_can = next_can_ < can_.size() && can_[next_can_].time_s <= t_s;
    if (!has_nmea && !has_can) break;
    if (has_can && (!has_nmea || can_[next_can_].time_s <= nmea_[next_nmea_].t_s)) {
      session_.on_can_frame(can_[next_can_].time_s, can_[next_can_].frame);
      ++next_can_;
    } else {
      session_.on_nmea_sentence(nmea_[next_nmea_].t_s, nmea_[next_nmea_].text);
      ++next_nmea_;
    }
  }
  const bool more = next_nmea_ < nmea_.size() || next_can_ < can_.size();
  if (!more && !finished_nmea_) {
    finished_nmea_ = true;
    session_.finish_nmea(end_s_);
  }
  session_.advance_to(t_s);
  return more;
}

std::optional<TruthSample> DriveReplay::truth_at(double t_s) const {
  if (truth_.empty() || t_s < truth_.front().t_s || t_s > truth_.back().t_s) return std::nullopt;
  const auto it = std::lower_bound(truth_.begin(), truth_.end(), t_s,
                                   [](const TruthSample& s, double t) { return s.t_s < t; });
  const std::size_t i1 = static_cast<std::size_t>(it - truth_.begin());
  const std::size_t i0 = i1 == 0 ? 0 : i1 - 1;
  const TruthSample& a = truth_[i0];
  const TruthSample& b = truth_[std::min(i1, truth_.size() - 1)];
  const double u = b.t_s > a.t_s ? (t_s - a.t_s) / (b.t_s - a.t_s) : 0.0;
  TruthSample s = a;
  s.t_s = t_s;
  s.geo.lat_deg = a.geo.lat_deg + u * (b.geo.lat_deg - a.geo.lat_deg);
  s.geo.lon_deg = a.geo.lon_deg + u * (b.geo.lon_deg - a.geo.lon_deg);
  s.geo.alt_m = a.geo.alt_m + u * (b.geo.alt_m - a.geo.alt_m);
  s.yaw_enu_rad = a.yaw_enu_rad + u * wrap_pi(b.yaw_enu_rad - a.yaw_enu_rad);
  s.speed_mps = a.speed_mps + u * (b.speed_mps - a.speed_mps);
  s.s_m = a.s_m + u * (b.s_m - a.s_m);
  if (session_.frame()) {
    const glm::dvec3 e = session_.frame()->to_enu(s.geo);
    s.pos_enu = {e.x, e.y};
  }
  return s;
}

}  // namespace berann
