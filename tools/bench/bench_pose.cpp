// berann-bench pose: position/heading error against truth on simulated drives, against GNSS
// noise, against outage length and against the GNSS rate, for five displays of the pose — the
// raw GNSS fix (held between fixes), the EKF on GNSS alone, the EKF on GNSS alone with route
// matching (tunnel mode in outages), the EKF with CAN odometry, and the EKF with CAN and route
// matching — with the CPU time of each, and the floor the slow GNSS bias puts on the RMS
// (the bias the drives' fixes carry cannot be filtered out: about sqrt(2) sigma_b in 2D;
// snapped onto the route only its along-track part, about sigma_b). Writes pose_noise.csv,
// pose_outage.csv, pose_rates.csv and their charts. Every drive goes through files and DriveReplay,
// the same path as berann-nav
// --drive.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include <berann/core/angle.hpp>
#include <berann/input/gnss_fix.hpp>
#include <berann/pose/drive_replay.hpp>
#include "bench_output.hpp"
#include "sim/drive_eval.hpp"
#include "sim/drive_synth.hpp"
#include "suites.hpp"

namespace berann::bench {

namespace {

constexpr int kMethods = 5;
constexpr const char* kMethodNames[kMethods] = {
    "GNSS fix", "EKF GNSS only", "EKF GNSS only + route", "EKF + CAN", "EKF + CAN + route"};
constexpr const char* kMethodKeys[kMethods] = {"raw", "gnss_ekf", "gnss_ekf_route", "ekf",
                                               "ekf_route"};
constexpr bool kSnapped[kMethods] = {false, false, true, false, true};

// The RMS no filter can go below: the slow bias of the drives' fixes (sigma_b per axis,
// sqrt(2) sigma_b in 2D on average; a finite drive realises its own), all of it, or its part
// along the road when the pose is snapped onto the route.
struct BiasFloor {
  double sum2 = 0.0, along2 = 0.0;
  double n = 0.0;
  void add(const sim::SimDrive& d) {
    for (const auto& b : d.gnss_bias) {
      const double along =
          b.bias_m.x * std::cos(b.yaw_enu_rad) + b.bias_m.y * std::sin(b.yaw_enu_rad);
      sum2 += glm::dot(b.bias_m, b.bias_m);
      along2 += along * along;
      n += 1.0;
    }
  }
  double rms_m(bool snapped) const {
    return n > 0.0 ? std::sqrt((snapped ? along2 : sum2) / n) : 0.0;
  }
};

// Columns "<prefix><key>" for every method.
std::vector<std::string> columns(const std::string& prefix, const std::string& suffix) {
  std::vector<std::string> c;
  for (const char* k : kMethodKeys) c.push_back(prefix + k + suffix);
  return c;
}

double cpu_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Errors {
  std::vector<double> pos;
  double heading2 = 0.0;
  int heading_n = 0;
  double heading5_2 = 0.0;  // above 5 m/s
  int heading5_n = 0;
  double drive_s = 0.0;       // simulated seconds replayed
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
  double heading5_rms_deg() const {
    return heading5_n ? Radians(std::sqrt(heading5_2 / heading5_n)).degrees().value : 0.0;
  }
  double us_per_update() const { return updates > 0.0 ? cpu_s / updates * 1e6 : 0.0; }
  double us_per_drive_s() const { return drive_s > 0.0 ? cpu_s / drive_s * 1e6 : 0.0; }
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
  cost.drive_s += replay.end_time_s() - replay.start_time_s();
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
    if (truth.speed_mps > 5.0) {
      e.heading5_2 += d * d;
      ++e.heading5_n;
    }
  }
}

// One simulated drive, evaluated five ways. Returns false (with a message) on failure.
bool evaluate_drive(const sim::SimConfig& config, const std::string& dir, Errors (&out)[kMethods],
                    BiasFloor& floor) {
  Result<sim::SimDrive> drive = sim::synthesize_drive(sim::city_route(), config);
  if (!drive.ok() || !sim::write_drive_folder(*drive, dir).ok()) {
    std::fprintf(stderr, "pose: cannot simulate into %s\n", dir.c_str());
    return false;
  }
  floor.add(*drive);
  // GNSS only: the EKF without CAN, and beside it the raw fix as a naive display shows it.
  {
    DriveReplayOptions o;
    o.use_can = false;
    o.match_route = false;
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
    out[0].drive_s += drive->duration_s;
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
  // GNSS only with the route, GNSS + CAN without and with it (a replay each, so each has its
  // own CPU time).
  for (const int m : {2, 3, 4}) {
    DriveReplayOptions o;
    o.match_route = kSnapped[m];
    o.use_can = m != 2;
    o.session.filter.use_can = m != 2;
    // The truth frame must not depend on the route: anchor all at the route's first point.
    o.session.origin = drive->route.points.front();
    Result<DriveReplay> replay = DriveReplay::open(dir, o);
    if (!replay.ok()) return false;
    OutageTracker tracker;
    Errors& e = out[m];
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
    total[m].heading5_2 += one[m].heading5_2;
    total[m].heading5_n += one[m].heading5_n;
    total[m].drive_s += one[m].drive_s;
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

// `config` over `seeds` seeds (seed0 + 1 ...), summed into total. False on failure.
bool run_seeds(sim::SimConfig config, int seeds, std::uint32_t seed0, const std::string& dir,
               Errors (&total)[kMethods], BiasFloor& floor) {
  for (int seed = 1; seed <= seeds; ++seed) {
    config.seed = seed0 + static_cast<std::uint32_t>(seed);
    Errors one[kMethods];
    if (!evaluate_drive(config, dir, one, floor)) return false;
    accumulate(total, one, seeds);
  }
  return true;
}

void add_cells(std::vector<std::string>& row, const Errors (&e)[kMethods],
               double (Errors::*value)() const, int decimals) {
  for (int m = 0; m < kMethods; ++m) row.push_back(fmt((e[m].*value)(), decimals));
}

}  // namespace

int bench_pose(const BenchContext& context) {
  const int seeds = context.quick ? 1 : 3;
  const std::vector<double> sigmas =
      context.quick ? std::vector<double>{1, 3, 8} : std::vector<double>{0.5, 1, 2, 3, 5, 8};
  const std::vector<double> outages =
      context.quick ? std::vector<double>{10, 30, 60} : std::vector<double>{5, 10, 20, 30, 45, 60};
  const std::string work = context.out_dir + "/pose_drives";
  auto header = [](std::vector<std::string> first, const std::vector<std::string>& groups) {
    for (const std::string& g : groups) {
      const std::size_t at = g.find('*');
      for (const std::string& c : columns(g.substr(0, at), g.substr(at + 1))) first.push_back(c);
    }
    return first;
  };

  // Error against GNSS noise (5 Hz, bias sigma/2, 1 multipath jump a minute, no outage).
  std::vector<std::string> noise_cols =
      header({"gnss_sigma_m", "bias_sigma_m"}, {"*_rms_m", "*_p95_m", "*_heading_deg", "*_us"});
  noise_cols.push_back("floor_m");
  noise_cols.push_back("floor_route_m");
  CsvTable noise(noise_cols);
  Errors noise_all[kMethods];
  std::printf("%-8s %-22s %8s %8s %10s %10s %8s\n", "sigma_m", "method", "rms_m", "p95_m",
              "heading_deg", "us/update", "floor_m");
  for (const double sigma : sigmas) {
    Errors total[kMethods];
    sim::SimConfig c;
    c.gnss_sigma_m = sigma;
    c.gnss_bias_sigma_m = 0.5 * sigma;
    c.multipath_per_min = 1.0;
    BiasFloor floor;
    if (!run_seeds(c, seeds, 100, work + "/noise", total, floor)) return 1;
    std::vector<std::string> row{fmt(sigma, 1), fmt(c.gnss_bias_sigma_m, 2)};
    add_cells(row, total, &Errors::rms, 3);
    add_cells(row, total, &Errors::p95, 3);
    add_cells(row, total, &Errors::heading_rms_deg, 3);
    add_cells(row, total, &Errors::us_per_update, 3);
    row.push_back(fmt(floor.rms_m(false), 3));
    row.push_back(fmt(floor.rms_m(true), 3));
    noise.add_row(row);
    for (int m = 0; m < kMethods; ++m) {
      std::printf("%-8.1f %-22s %8.2f %8.2f %10.2f %10.2f %8.2f\n", sigma, kMethodNames[m],
                  total[m].rms(), total[m].p95(), total[m].heading_rms_deg(),
                  total[m].us_per_update(), floor.rms_m(kSnapped[m]));
      noise_all[m].cpu_s += total[m].cpu_s;
      noise_all[m].updates += total[m].updates;
    }
  }

  // Error against outage length (2 m noise, one outage 60 s into the drive).
  CsvTable outage(header({"outage_s", "driven_m"}, {"*_end_m", "*_pct", "*_us"}));
  Errors outage_all[kMethods];
  std::printf("%-9s %-22s %10s %10s %8s\n", "outage_s", "method", "end_err_m", "drift_pct",
              "driven_m");
  for (const double len : outages) {
    Errors total[kMethods];
    sim::SimConfig c;
    c.multipath_per_min = 0.0;
    c.outages = {{60.0, len}};
    BiasFloor floor;
    if (!run_seeds(c, seeds, 200, work + "/outage", total, floor)) return 1;
    const double driven = total[3].outage_driven_m;
    auto pct = [&](int m) { return driven > 0.0 ? 100.0 * total[m].outage_end_m / driven : 0.0; };
    std::vector<std::string> row{fmt(len, 0), fmt(driven, 1)};
    for (int m = 0; m < kMethods; ++m) row.push_back(fmt(total[m].outage_end_m, 2));
    for (int m = 0; m < kMethods; ++m) row.push_back(fmt(pct(m), 2));
    add_cells(row, total, &Errors::us_per_update, 3);
    outage.add_row(row);
    for (int m = 0; m < kMethods; ++m) {
      std::printf("%-9.0f %-22s %10.2f %10.2f %8.0f\n", len, kMethodNames[m], total[m].outage_end_m,
                  pct(m), driven);
      outage_all[m].cpu_s += total[m].cpu_s;
      outage_all[m].updates += total[m].updates;
    }
  }

  // The accuracy table against the GNSS rate: sigma 3 m, bias 1 m, 1 multipath jump a minute;
  // the CPU per second of driving at each rate.
  constexpr double kRateSigma_m = 3.0, kRateBias_m = 1.0;
  std::vector<std::string> rate_cols =
      header({"gnss_hz"}, {"*_rms_m", "*_p95_m", "*_heading5_deg", "*_cpu_us_per_s"});
  rate_cols.push_back("floor_m");
  rate_cols.push_back("floor_route_m");
  CsvTable rates(rate_cols);
  std::printf("%-7s %-22s %8s %8s %14s %14s %8s\n", "gnss_hz", "method", "rms_m", "p95_m",
              "heading>5_deg", "cpu_us_per_s", "floor_m");
  for (const double hz : {1.0, 5.0, 10.0}) {
    Errors total[kMethods];
    sim::SimConfig c;
    c.gnss_rate_hz = hz;
    c.gnss_sigma_m = kRateSigma_m;
    c.gnss_bias_sigma_m = kRateBias_m;
    c.multipath_per_min = 1.0;
    BiasFloor floor;
    if (!run_seeds(c, seeds, 300, work + "/rates", total, floor)) return 1;
    std::vector<std::string> row{fmt(hz, 0)};
    add_cells(row, total, &Errors::rms, 3);
    add_cells(row, total, &Errors::p95, 3);
    add_cells(row, total, &Errors::heading5_rms_deg, 3);
    add_cells(row, total, &Errors::us_per_drive_s, 2);
    row.push_back(fmt(floor.rms_m(false), 3));
    row.push_back(fmt(floor.rms_m(true), 3));
    rates.add_row(row);
    for (int m = 0; m < kMethods; ++m)
      std::printf("%-7.0f %-22s %8.2f %8.2f %14.2f %14.2f %8.2f\n", hz, kMethodNames[m],
                  total[m].rms(), total[m].p95(), total[m].heading5_rms_deg(),
                  total[m].us_per_drive_s(), floor.rms_m(kSnapped[m]));
  }
  std::error_code ec;
  std::filesystem::remove_all(work, ec);

  const std::string noise_csv = context.out_dir + "/pose_noise.csv";
  const std::string outage_csv = context.out_dir + "/pose_outage.csv";
  const std::string rates_csv = context.out_dir + "/pose_rates.csv";
  if (!noise.write(noise_csv) || !outage.write(outage_csv) || !rates.write(rates_csv)) return 1;
  const std::string n = std::to_string(kMethods);
  const std::string titles = method_titles(noise_all);
  run_gnuplot(
      "set datafile separator ','\n"
      "set multiplot layout 1,2 title 'Pose error on simulated drives (city loop, 5 Hz GNSS, "
      "bias = sigma/2, 1 multipath/min; " +
          std::to_string(seeds) +
          " seeds)'\n"
          "set key top left\nset grid\n"
          "set xlabel 'GNSS noise sigma per axis (m)'\nset ylabel 'position error RMS (m)'\n"
          "array T[" +
          n + "] = [" + titles +
          "]\n"
          "plot for [i=3:7] '" +
          noise_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-2], '' using 1:23 skip 1 with lines "
          "dt 2 lc 'black' title 'bias floor', '' using 1:24 skip 1 with lines dt 3 lc 'black' "
          "title 'bias floor, on the route'\n"
          "set ylabel 'heading error RMS above 3 m/s (deg)'\nset logscale y\n"
          "plot for [i=13:17] '" +
          noise_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-12]\n"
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
      "array T[" +
          n + "] = [" + outage_titles +
          "]\n"
          "plot for [i=3:7] '" +
          outage_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-2]\n"
          "set ylabel 'drift (% of the distance driven in the outage)'\n"
          "plot for [i=8:12] '" +
          outage_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-7]\n"
          "unset multiplot\n",
      context.out_dir + "/pose_outage.png");
  std::string rate_titles;
  for (int m = 0; m < kMethods; ++m)
    rate_titles += std::string(m ? "," : "") + "'" + kMethodNames[m] + "'";
  run_gnuplot(
      "set datafile separator ','\n"
      "set multiplot layout 1,3 title 'Accuracy against the GNSS rate (sigma 3 m, bias 1 m per "
      "axis, 1 multipath/min; " +
          std::to_string(seeds) +
          " seeds)'\n"
          "set key top left\nset grid\nset logscale x\nset xtics (1, 5, 10)\n"
          "set xlabel 'GNSS rate (Hz)'\nset ylabel 'position error RMS (m)'\nset yrange [0:*]\n"
          "array T[" +
          n + "] = [" + rate_titles +
          "]\n"
          "plot for [i=2:6] '" +
          rates_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-1], '' using 1:22 skip 1 with lines "
          "dt 2 lc 'black' title 'bias floor', '' using 1:23 skip 1 with lines dt 3 lc 'black' "
          "title 'bias floor, on the route'\n"
          "set ylabel 'heading error RMS above 5 m/s (deg)'\n"
          "plot for [i=12:16] '" +
          rates_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-11]\n"
          "set ylabel 'CPU per second of driving (us)'\nset logscale y\nset yrange [*:*]\n"
          "plot for [i=17:21] '" +
          rates_csv +
          "' using 1:i skip 1 with linespoints lw 2 title T[i-16]\n"
          "unset multiplot\n",
      context.out_dir + "/pose_rates.png");
  std::printf("pose: wrote %s, %s, %s and their charts\n", noise_csv.c_str(), outage_csv.c_str(),
              rates_csv.c_str());
  return 0;
}

}  // namespace berann::bench
