// berann-bench pose: position/heading error against truth on simulated drives, against GNSS
// noise and against outage length, for four displays of the pose — the raw GNSS fix (held
// between fixes), the EKF on GNSS alone, the EKF with CAN odometry, and the EKF with route
// matching — with the CPU time per input update of each. Writes pose_noise.csv,
// pose_outage.csv and their charts. Every drive goes through files and DriveReplay, the same
// path as berann-nav --drive.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <berann/core/angle.hpp>
#include <berann/input/gnss_fix.hpp>
#include <berann/pose/drive_replay.hpp>
#include "bench_output.hpp"
#include "sim/drive_eval.hpp"
#include "sim/drive_synth.hpp"
#include "suites.hpp"

namespace berann::bench {

namespace {

constexpr int kMethods = 4;
constexpr const char* kMethodNames[kMethods] = {"GNSS fix", "EKF GNSS only", "EKF + CAN",
                                                "EKF + CAN + route"};

double cpu_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Errors {
  std::vector<double> pos;
  double heading2 = 0.0;
  int heading_n = 0;
  double outage_end_m = 0.0;  // worst error at the end of an outage
  double outage_driven_m = 0.0;
  double cpu_s = 0.0;
  double updates = 0.0;

  double rms() const {
    double s = 0.0;
    for (double e : pos) s += e * e;
    return pos.empty() ? 0.0 : std::sqrt(s / static_cast<double>(pos.size()));
  }
  double p95() const {
    if (pos.empty()) return 0.0;
    std::vector<double> v = pos;
    std::sort(v.begin(), v.end());
    return v[v.size() * 95 / 100];
  }
  double heading_rms_deg() const {
    return heading_n ? Radians(std::sqrt(heading2 / heading_n)).degrees().value : 0.0;
  }
  double us_per_update() const { return updates > 0.0 ? cpu_s / updates * 1e6 : 0.0; }
};

// Steps a replay at 10 Hz; `sample` sees each (pose, truth) pair; CPU time is the replay's.
template <typename Fn>
void run_replay(DriveReplay& replay, Errors& cost, Fn&& sample) {
  for (double t = replay.start_time_s();; t += 0.1) {
    const double c0 = cpu_now_s();
    const bool more = replay.step_until(t);
    cost.cpu_s += cpu_now_s() - c0;
    const auto truth = replay.truth_at(t);
    if (truth) sample(replay.pose(), *truth);
    if (!more) break;
  }
  cost.updates += static_cast<double>(replay.info().nmea_sentences + replay.info().can_frames);
}

// Tracks the error at the end of each outage (the worst one).
struct OutageTracker {
  bool in = false;
  double start_s_m = 0.0;
  double last_err = 0.0;
  void step(const TruthSample& t, double err, Errors& e) {
    if (t.in_outage && !in) start_s_m = t.s_m;
    if (!t.in_outage && in && last_err > e.outage_end_m) {
      e.outage_end_m = last_err;
      e.outage_driven_m = t.s_m - start_s_m;
    }
    in = t.in_outage;
    last_err = err;
  }
};

void add_sample(Errors& e, OutageTracker& o, const TruthSample& truth, glm::dvec2 pos,
                double heading, bool has_heading) {
  const double err = glm::length(pos - truth.pos_enu);
  e.pos.push_back(err);
  o.step(truth, err, e);
  if (has_heading && truth.speed_mps > 3.0) {
    const double d = wrap_pi(heading - truth.yaw_enu_rad);
    e.heading2 += d * d;
    ++e.heading_n;
  }
}

// One simulated drive, evaluated four ways. Returns false (with a message) on failure.
bool evaluate_drive(const sim::SimConfig& config, const std::string& dir, Errors (&out)[kMethods]) {
  Result<sim::SimDrive> drive = sim::synthesize_drive(sim::city_route(), config);
  if (!drive.ok() || !sim::write_drive_folder(*drive, dir).ok()) {
    std::fprintf(stderr, "pose: cannot simulate into %s\n", dir.c_str());
    return false;
  }
  // GNSS only: the EKF without CAN, and beside it the raw fix as a naive display shows it.
  {
    DriveReplayOptions o;
    o.use_can = false;
    o.session.filter.use_can = false;
    o.session.origin = drive->route.points.front();
    Result<DriveReplay> replay = DriveReplay::open(dir, o);
    if (!replay.ok()) {
      std::fprintf(stderr, "pose: %s\n", replay.error().message.c_str());
      return false;
    }
    // Raw fixes, in the same frame, held until the next one (a void fix keeps the last).
    std::vector<std::pair<double, glm::dvec2>> fixes;
    std::vector<double> courses;
    GnssFixAssembler as;
    const LocalFrame& frame = *replay->session().frame();
    double raw_cpu = 0.0;
    const double c0 = cpu_now_s();
    for (const auto& [t, s] : drive->nmea) {
      const NmeaParse p = parse_nmea_sentence(s);
      if (p.verdict != NmeaVerdict::parsed) continue;
      as.add(p.record, [&](const GnssFix& f) {
        if (!f.valid()) return;
        const glm::dvec3 e = frame.to_enu(f.position);
        fixes.emplace_back(t, glm::dvec2(e.x, e.y));
        courses.push_back(std::isnan(f.course_deg)
                              ? std::nan("")
                              : yaw_enu_from_compass(Degrees(f.course_deg).radians().value));
      });
    }
    raw_cpu = cpu_now_s() - c0;
    out[0].cpu_s += raw_cpu;
    out[0].updates += static_cast<double>(drive->nmea.size());
    OutageTracker o_raw, o_ekf;
    std::size_t k = 0;
    run_replay(*replay, out[1], [&](const PoseEstimate& p, const TruthSample& truth) {
      while (k + 1 < fixes.size() && fixes[k + 1].first <= truth.t_s) ++k;
      if (!fixes.empty() && fixes[k].first <= truth.t_s)
        add_sample(out[0], o_raw, truth, fixes[k].second, courses[k], !std::isnan(courses[k]));
      if (p.status == PoseStatus::tracking || p.status == PoseStatus::dead_reckoning)
        add_sample(out[1], o_ekf, truth, p.pos_enu, p.yaw_enu_rad, true);
    });
  }
  // GNSS + CAN, without and with route matching (two replays, so each has its own CPU time).
  for (const bool match : {false, true}) {
    DriveReplayOptions o;
    o.match_route = match;
    // The truth frame must not depend on the route: anchor both at the route's first point.
    o.session.origin = drive->route.points.front();
    Result<DriveReplay> replay = DriveReplay::open(dir, o);
    if (!replay.ok()) return false;
    OutageTracker tracker;
    Errors& e = out[match ? 3 : 2];
    run_replay(*replay, e, [&](const PoseEstimate& p, const TruthSample& truth) {
      if (p.status != PoseStatus::tracking && p.status != PoseStatus::dead_reckoning) return;
      add_sample(e, tracker, truth, p.display_pos_enu(), p.display_yaw_enu_rad(), true);
    });
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return true;
}

// Sums over seeds (positions pooled; the outage error averaged).
void accumulate(Errors (&total)[kMethods], const Errors (&one)[kMethods], int seeds) {
  for (int m = 0; m < kMethods; ++m) {
    total[m].pos.insert(total[m].pos.end(), one[m].pos.begin(), one[m].pos.end());
    total[m].heading2 += one[m].heading2;
    total[m].heading_n += one[m].heading_n;
    total[m].outage_end_m += one[m].outage_end_m / seeds;
    total[m].outage_driven_m += one[m].outage_driven_m / seeds;
    total[m].cpu_s += one[m].cpu_s;
    total[m].updates += one[m].updates;
  }
}

std::string method_titles(const Errors (&e)[kMethods]) {
  std::string s;
  for (int m = 0; m < kMethods; ++m)
    s += std::string(m ? "," : "") + "'" + kMethodNames[m] + " (" + fmt(e[m].us_per_update(), 2) +
         " us/update)'";
  return s;
}

}  // namespace

int bench_pose(const BenchContext& context) {
  const int seeds = context.quick ? 1 : 3;
  const std::vector<double> sigmas =
      context.quick ? std::vector<double>{1, 3, 8} : std::vector<double>{0.5, 1, 2, 3, 5, 8};
  const std::vector<double> outages =
      context.quick ? std::vector<double>{10, 30, 60} : std::vector<double>{5, 10, 20, 30, 45, 60};
  const std::string work = context.out_dir + "/pose_drives";

  // Error against GNSS noise (5 Hz, 1 multipath jump a minute, no outage).
  CsvTable noise({"gnss_sigma_m", "raw_rms_m", "gnss_ekf_rms_m", "ekf_rms_m", "ekf_route_rms_m",
                  "raw_p95_m", "gnss_ekf_p95_m", "ekf_p95_m", "ekf_route_p95_m", "raw_heading_deg",
                  "gnss_ekf_heading_deg", "ekf_heading_deg", "ekf_route_heading_deg", "raw_us",
                  "gnss_ekf_us", "ekf_us", "ekf_route_us"});
  Errors noise_all[kMethods];
  std::printf("%-8s %-20s %8s %8s %10s %10s\n", "sigma_m", "method", "rms_m", "p95_m",
              "heading_deg", "us/update");
  for (const double sigma : sigmas) {
    Errors total[kMethods];
    for (int seed = 1; seed <= seeds; ++seed) {
      sim::SimConfig c;
      c.seed = static_cast<std::uint32_t>(100 + seed);
      c.gnss_sigma_m = sigma;
      c.gnss_bias_sigma_m = 0.5 * sigma;
      c.multipath_per_min = 1.0;
      Errors one[kMethods];
      if (!evaluate_drive(c, work + "/noise", one)) return 1;
      accumulate(total, one, seeds);
    }
    std::vector<std::string> row{fmt(sigma, 1)};
    for (int m = 0; m < kMethods; ++m) row.push_back(fmt(total[m].rms(), 3));
    for (int m = 0; m < kMethods; ++m) row.push_back(fmt(total[m].p95(), 3));
    for (int m = 0; m < kMethods; ++m) row.push_back(fmt(total[m].heading_rms_deg(), 3));
    for (int m = 0; m < kMethods; ++m) row.push_back(fmt(total[m].us_per_update(), 3));
    noise.add_row(row);
    for (int m = 0; m < kMethods; ++m) {
      std::printf("%-8.1f %-20s %8.2f %8.2f %10.2f %10.2f\n", sigma, kMethodNames[m],
                  total[m].rms(), total[m].p95(), total[m].heading_rms_deg(),
                  total[m].us_per_update());
      noise_all[m].cpu_s += total[m].cpu_s;
      noise_all[m].updates += total[m].updates;
    }
  }

  // Error against outage length (2 m noise, one outage 60 s into the drive).
  CsvTable outage({"outage_s", "driven_m", "raw_end_m", "gnss_ekf_end_m", "ekf_end_m",
                   "ekf_route_end_m", "raw_pct", "gnss_ekf_pct", "ekf_pct", "ekf_route_pct",
                   "raw_us", "gnss_ekf_us", "ekf_us", "ekf_route_us"});
  Errors outage_all[kMethods];
  std::printf("%-9s %-20s %10s %10s %8s\n", "outage_s", "method", "end_err_m", "drift_pct",
              "driven_m");
  for (const double len : outages) {
    Errors total[kMethods];
    for (int seed = 1; seed <= seeds; ++seed) {
      sim::SimConfig c;
      c.seed = static_cast<std::uint32_t>(200 + seed);
      c.multipath_per_min = 0.0;
      c.outages = {{60.0, len}};
      Errors one[kMethods];
      if (!evaluate_drive(c, work + "/outage", one)) return 1;
      accumulate(total, one, seeds);
    }
    const double driven = total[2].outage_driven_m;
    std::vector<std::string> row{fmt(len, 0), fmt(driven, 1)};
    for (int m = 0; m < kMethods; ++m) row.push_back(fmt(total[m].outage_end_m, 2));
    for (int m = 0; m < kMethods; ++m)
      row.push_back(fmt(driven > 0.0 ? 100.0 * total[m].outage_end_m / driven : 0.0, 2));
    for (int m = 0; m < kMethods; ++m) row.push_back(fmt(total[m].us_per_update(), 3));
    outage.add_row(row);
    for (int m = 0; m < kMethods; ++m) {
      std::printf("%-9.0f %-20s %10.2f %10.2f %8.0f\n", len, kMethodNames[m], total[m].outage_end_m,
                  driven > 0.0 ? 100.0 * total[m].outage_end_m / driven : 0.0, driven);
      outage_all[m].cpu_s += total[m].cpu_s;
      outage_all[m].updates += total[m].updates;
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(work, ec);

  const std::string noise_csv = context.out_dir + "/pose_noise.csv";
  const std::string outage_csv = context.out_dir + "/pose_outage.csv";
  if (!noise.write(noise_csv) || !outage.write(outage_csv)) return 1;
  const std::string titles = method_titles(noise_all);
  run_gnuplot(
      "set datafile separator ','\n"
      "set multiplot layout 1,2 title 'Pose error on simulated drives (city loop, 5 Hz GNSS, "
      "bias = sigma/2, 1 multipath/min; " +
          std::to_string(seeds) +
          " seeds)'\n"
          "set key top left\nset grid\n"
          "set xlabel 'GNSS noise sigma per axis (m)'\nset ylabel 'position error RMS (m)'\n"
          "array T[4] = [" +
          titles +
          "]\n"
          "plot for [i=2:5] '" +
          noise_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-1]\n"
          "set ylabel 'heading error RMS above 3 m/s (deg)'\nset logscale y\n"
          "plot for [i=10:13] '" +
          noise_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-9]\n"
          "unset multiplot\n",
      context.out_dir + "/pose_noise.png");
  const std::string outage_titles = method_titles(outage_all);
  run_gnuplot(
      "set datafile separator ','\n"
      "set multiplot layout 1,2 title 'Dead reckoning through a GNSS outage (2 m noise; error at "
      "the outage end)'\n"
      "set key top left\nset grid\n"
      "set xlabel 'outage length (s)'\nset ylabel 'position error at the end (m)'\n"
      "set logscale y\n"
      "array T[4] = [" +
          outage_titles +
          "]\n"
          "plot for [i=3:6] '" +
          outage_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-2]\n"
          "set ylabel 'drift (% of the distance driven in the outage)'\n"
          "plot for [i=7:10] '" +
          outage_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-6]\n"
          "unset multiplot\n",
      context.out_dir + "/pose_outage.png");
  std::printf("pose: wrote %s, %s and their charts\n", noise_csv.c_str(), outage_csv.c_str());
  return 0;
}

}  // namespace berann::bench
