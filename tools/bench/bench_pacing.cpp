// The pacing suite: frames drawn per minute with the phone profile's frame skipping
// (ViewOptions::skip_unchanged_frames), parked against driving. A drive on the synthetic
// default city (berann-sim's synthesis: 5 Hz GNSS with its noise, bias and multipath, CAN at
// 50 Hz) that stands still for a minute (quick: 10 s) at its start, at a stop halfway and at
// its end, and drives 600 m of the city's route (quick: 200 m) between, is fed through a
// PoseSession into a NavigationView with the phone profile at 30 frames per second of display
// time: every frame is offered, the view draws those that show something new. At 360x780
// (portrait). The truth says per frame whether the vehicle stands (speed 0), goes slow (below
// 5 m/s, starting and stopping: at 360x780 half a pixel at the vehicle's distance is ~15 cm, so
// a 30 Hz frame may move it less, and such frames are skipped too) or drives. out/bench/pacing.csv:
// per stretch of the drive, its state, its length, frames offered, drawn and skipped, drawn per
// minute and the view's CPU per frame; pacing_seconds.csv and pacing.png: frames drawn per second
// over the drive, with the speed. The checks: parked draws at most a tenth of what driving draws
// per minute, and driving draws at least 95 % of its frames.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <glm/geometric.hpp>

#include <berann/core/file_io.hpp>
#include <berann/geo/local_frame.hpp>
#include <berann/input/dbc.hpp>
#include <berann/view/display_profile.hpp>
#include <berann/view/navigation_view.hpp>
#include "bench_view_common.hpp"
#include "drive_feed.hpp"
#include "sim/drive_synth.hpp"
#include "suites.hpp"

namespace berann::bench {
namespace {

constexpr double kDisplayHz = 30.0;
constexpr double kMaxParkedShare = 0.10;  // parked frames drawn per minute / driving's
constexpr double kMinDrivingDrawn = 0.95;
constexpr double kDrivingMps = 5.0;  // below: slow (starting, stopping)

enum State { kParked, kCreeping, kDriving };
const char* state_name(int s) {
  return s == kParked ? "parked" : s == kCreeping ? "slow" : "driving";
}

// The first `length_m` of a route (its points up to there, the last one cut to length).
Route route_prefix(const Route& route, double length_m) {
  Route out{route.name + " (first " + fmt(length_m, 0) + " m)", {}, 0, {}};
  if (route.points.empty()) return out;
  const LocalFrame frame(route.points.front());
  out.points.push_back(route.points.front());
  double s = 0.0;
  for (std::size_t i = 1; i < route.points.size() && s < length_m; ++i) {
    const glm::dvec3 a = frame.to_enu(route.points[i - 1]), b = frame.to_enu(route.points[i]);
    const double d = glm::length(glm::dvec2(b - a));
    if (s + d > length_m && d > 0.0) {
      out.points.push_back(frame.to_geo(glm::mix(a, b, (length_m - s) / d)));
      break;
    }
    s += d;
    out.points.push_back(route.points[i]);
  }
  return out;
}

// A stretch of the drive, parked or driving.
struct Stretch {
  int state = kParked;
  double start_s = 0.0, end_s = 0.0;
  std::uint64_t frames = 0, drawn = 0;
  double view_ms = 0.0;  // the view's CPU over its frames (render_frame's own work)
  double minutes() const { return (end_s - start_s) / 60.0; }
  double drawn_per_min() const { return minutes() > 0.0 ? double(drawn) / minutes() : 0.0; }
};

}  // namespace

int bench_pacing(const BenchContext& context) {
  const double dwell_s = context.quick ? 10.0 : 60.0;
  const double drive_m = context.quick ? 200.0 : 600.0;
  const std::string work = context.out_dir + "/pacing_work";
  auto fail = [](const std::string& what) {
    std::fprintf(stderr, "pacing: %s\n", what.c_str());
    return 1;
  };
  auto setup = frame_loop_setup(work, true);
  if (!setup) return fail(setup.error().message);
  const ViewCity* city = &setup->city;

  sim::SimConfig config;
  config.dwell_s = dwell_s;
  config.stops_at_m = {0.5 * drive_m};
  auto drive = sim::synthesize_drive(route_prefix(city->drives.front().route, drive_m), config);
  if (!drive) return fail(drive.error().message);

  ViewOptions o = setup->options;
  auto profile = display_profile("phone", glm::ivec2(360, 780));
  if (!profile) return fail(profile.error().message);
  apply_display_profile(*profile, o);
  auto loop = start_frame_loop(*setup, o, *drive);
  if (!loop) return fail(loop.error().message);
  NavigationView* view = loop->view.get();
  PoseSession& session = *loop->session;
  DriveFeed feed(*drive, session);

  const double t0 = drive->truth.front().t_s;
  const double duration_s = drive->truth.back().t_s - t0;
  std::vector<Stretch> stretches;
  std::vector<std::pair<std::uint64_t, double>> per_second;  // frames drawn, max speed
  std::size_t truth_i = 0;
  std::uint64_t frames_failed = 0;
  std::printf(
      "  %.0f m in %.0f s (parked %.0f s at the start, halfway and the end), %dx%d, "
      "%.0f frames/s offered\n",
      drive->length_m, duration_s, dwell_s, o.size.x, o.size.y, kDisplayHz);
  for (int frame = 0;; ++frame) {
    const double t = frame / kDisplayHz;
    if (t > duration_s) break;
    const double now = t0 + t;
    feed.feed_until(now);
    while (truth_i + 1 < drive->truth.size() && drive->truth[truth_i + 1].t_s <= now) ++truth_i;
    const double speed = drive->truth[truth_i].speed_mps;
    const int state = speed <= 0.0 ? kParked : speed < kDrivingMps ? kCreeping : kDriving;
    view->set_pose(session.advance_to(now));
    Result<ViewFrameStats> stats = view->render_frame(now);
    if (!stats.ok() || !view->present().ok()) {
      ++frames_failed;
      continue;
    }
    if (stretches.empty() || stretches.back().state != state)
      stretches.push_back({state, t, t, 0, 0, 0.0});
    Stretch& st = stretches.back();
    st.end_s = t + 1.0 / kDisplayHz;
    ++st.frames;
    st.drawn += stats->drawn;
    st.view_ms += stats->view_cpu_ms + stats->render.cpu_ms;
    const std::size_t second = std::size_t(t);
    if (per_second.size() <= second) per_second.resize(second + 1, {0, 0.0});
    per_second[second].first += stats->drawn;
    per_second[second].second = std::max(per_second[second].second, speed);
  }

  CsvTable table({"stretch", "state", "start_s", "duration_s", "frames", "drawn", "skipped",
                  "drawn_per_min", "cpu_ms_per_frame"});
  Stretch totals[3];  // by state
  for (std::size_t i = 0; i < stretches.size(); ++i) {
    const Stretch& s = stretches[i];
    table.add_row({std::to_string(i + 1), state_name(s.state), fmt(s.start_s, 2),
                   fmt(s.end_s - s.start_s, 2), std::to_string(s.frames), std::to_string(s.drawn),
                   std::to_string(s.frames - s.drawn), fmt(s.drawn_per_min(), 1),
                   fmt(s.view_ms / double(std::max<std::uint64_t>(1, s.frames)), 3)});
    Stretch& t = totals[s.state];
    t.state = s.state;
    t.end_s += s.end_s - s.start_s;
    t.frames += s.frames;
    t.drawn += s.drawn;
    t.view_ms += s.view_ms;
  }
  for (const Stretch& t : totals)
    table.add_row({"all", state_name(t.state), "", fmt(t.end_s, 2), std::to_string(t.frames),
                   std::to_string(t.drawn), std::to_string(t.frames - t.drawn),
                   fmt(t.drawn_per_min(), 1),
                   fmt(t.view_ms / double(std::max<std::uint64_t>(1, t.frames)), 3)});
  const std::string csv = context.out_dir + "/pacing.csv";
  if (!table.write(csv)) return 1;
  CsvTable seconds({"second", "frames_drawn", "speed_mps"});
  for (std::size_t i = 0; i < per_second.size(); ++i)
    seconds.add_row(
        {std::to_string(i), std::to_string(per_second[i].first), fmt(per_second[i].second, 2)});
  const std::string seconds_csv = context.out_dir + "/pacing_seconds.csv";
  if (!seconds.write(seconds_csv)) return 1;
  const Stretch& parked = totals[kParked];
  const Stretch& creeping = totals[kCreeping];
  const Stretch& driving = totals[kDriving];
  run_gnuplot(
      "set datafile separator ','\n"
      "set title 'Frame pacing, phone profile: frames drawn per second of a drive with "
      "three stops (parked " +
          fmt(parked.drawn_per_min(), 0) + "/min, driving " + fmt(driving.drawn_per_min(), 0) +
          "/min of 1800 offered)'\n"
          "set grid\nset key top right\nset xlabel 'drive time (s)'\n"
          "set ylabel 'frames drawn per second'\nset yrange [0:35]\n"
          "set y2label 'speed (m/s)'\nset y2range [0:*]\nset y2tics\n"
          "plot '" +
          seconds_csv +
          "' using 1:2 skip 1 with steps lw 2 title 'frames drawn (of 30 offered)', "
          "'' using 1:3 skip 1 axes x1y2 with lines lw 1 dt 2 title 'speed'\n",
      context.out_dir + "/pacing.png");

  const double parked_share =
      driving.drawn_per_min() > 0.0 ? parked.drawn_per_min() / driving.drawn_per_min() : 1.0;
  const double driving_drawn =
      double(driving.drawn) / double(std::max<std::uint64_t>(1, driving.frames));
  auto verdict = [](bool ok) { return ok ? "[met]" : "[missed]"; };
  std::printf("  parked: %.1f min, %llu frames offered, %llu drawn: %.1f drawn/min\n",
              parked.minutes(), (unsigned long long)parked.frames, (unsigned long long)parked.drawn,
              parked.drawn_per_min());
  std::printf("  slow (< 5 m/s): %.1f min, %llu frames offered, %llu drawn: %.1f drawn/min\n",
              creeping.minutes(), (unsigned long long)creeping.frames,
              (unsigned long long)creeping.drawn, creeping.drawn_per_min());
  std::printf("  driving: %.1f min, %llu frames offered, %llu drawn: %.1f drawn/min\n",
              driving.minutes(), (unsigned long long)driving.frames,
              (unsigned long long)driving.drawn, driving.drawn_per_min());
  std::printf("  parked draws %.1f %% of driving's rate (<= %.0f %%) %s\n", 100.0 * parked_share,
              100.0 * kMaxParkedShare, verdict(parked_share <= kMaxParkedShare));
  std::printf("  driving draws %.1f %% of its frames (>= %.0f %%) %s; frames failed %llu %s\n",
              100.0 * driving_drawn, 100.0 * kMinDrivingDrawn,
              verdict(driving_drawn >= kMinDrivingDrawn), (unsigned long long)frames_failed,
              verdict(frames_failed == 0));
  std::error_code ec;
  std::filesystem::remove_all(work, ec);
  return parked_share <= kMaxParkedShare && driving_drawn >= kMinDrivingDrawn && frames_failed == 0
             ? 0
             : 1;
}

}  // namespace berann::bench
