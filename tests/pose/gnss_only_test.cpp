// GNSS alone (the smartphone): outages without CAN, with and without the route (tunnel mode),
// and bad receiver input — sigma of zero or absurd size, a time from the future, a GNSS clock
// that drifts behind CAN's. Each through a
// simulated drive folder and DriveReplay, the path berann-nav --drive takes.
#include <berann/pose/drive_replay.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include <berann/core/text_fields.hpp>
#include <berann/input/nmea.hpp>

#include "sim/drive_eval.hpp"
#include "sim/drive_synth.hpp"
#include "support/sim_drive.hpp"
#include "support/temp_dir.hpp"

namespace berann {
namespace {

using test::simulate;
using test::TempDir;

// The sentence with field `index` (0 = the address) replaced by `value`, checksum redone.
std::string with_field(const std::string& sentence, std::size_t index, const std::string& value) {
  const std::size_t star = sentence.find('*');
  const std::string body = sentence.substr(1, star - 1);
  std::string out;
  std::size_t i = 0;
  text::for_each_field(body, ',', [&](std::string_view f) {
    out += (i ? "," : "") + (i == index ? value : std::string(f));
    ++i;
    return true;
  });
  return nmea_with_checksum(out);
}

bool is(const std::string& sentence, const char* type) {
  return sentence.compare(3, 3, type) == 0;
}

// Moves every timed sentence's UTC time by shift(utc).
void retime(sim::SimDrive& d, const std::function<double(double)>& shift) {
  for (auto& [utc, s] : d.nmea)
    if (is(s, "RMC") || is(s, "GGA") || is(s, "GST"))
      s = with_field(s, 1, sim::nmea_time_field(utc + shift(utc)));
}

Result<DriveReplay> open_gnss_only(const std::string& dir, bool route,
                                   const PoseSessionConfig& session = {}) {
  DriveReplayOptions o;
  o.use_can = false;
  o.match_route = route;
  o.session = session;
  o.session.filter.use_can = false;
  o.session.origin = sim::city_route().points.front();
  return DriveReplay::open(dir, o);
}

struct OutageEnd {
  double held_m = -1.0;  // the pose shown before the outage, held, against the truth at its end
  double pose_m = -1.0;  // the pose at the end
  double sigma_m = 0.0;  // sqrt(trace) of its covariance
  double along_m = 0.0;  // its error along the truth's heading, and that axis's sigma
  double along_sigma_m = 0.0;
  int samples = 0;
  int tunnel_samples = 0;  // in the outage, after the first 2.5 s
  int off_route_samples = 0;
  double max_after_m = 0.0;  // the worst error from 5 s after the outage to 30 s after it
};

OutageEnd replay_outage(DriveReplay& replay) {
  OutageEnd r;
  bool was_in = false;
  double start_t = 0.0, end_t = -1.0;
  glm::dvec2 shown{0.0};
  for (double t = replay.start_time_s(); replay.step_until(t); t += 0.1) {
    const std::optional<TruthSample> truth = replay.truth_at(t);
    const PoseEstimate& p = replay.pose();
    if (!truth || !p.valid()) continue;
    const glm::dvec2 pos = p.display_pos_enu();
    if (truth->in_outage && !was_in) start_t = t;
    if (!truth->in_outage && was_in) end_t = t;
    if (truth->in_outage) {
      ++r.samples;
      r.held_m = glm::distance(shown, truth->pos_enu);
      r.pose_m = glm::distance(pos, truth->pos_enu);
      r.sigma_m = std::sqrt(p.pos_cov_m2[0][0] + p.pos_cov_m2[1][1]);
      // Along the road: route distance against the truth's (the drive follows its route).
      const glm::dvec2 g(std::cos(p.yaw_enu_rad), std::sin(p.yaw_enu_rad));
      r.along_m = std::fabs(p.route.s_m - truth->s_m);
      r.along_sigma_m = std::sqrt(glm::dot(p.pos_cov_m2 * g, g));
      if (t - start_t > 2.5) r.tunnel_samples += p.tunnel;
      r.off_route_samples += p.off_route();
    } else {
      shown = pos;
    }
    if (end_t > 0.0 && t - end_t > 5.0 && t - end_t < 30.0)
      r.max_after_m = std::fmax(r.max_after_m, glm::distance(pos, truth->pos_enu));
    was_in = truth->in_outage;
  }
  return r;
}

struct OutageCase {
  const char* name;
  double outage_s;
  std::uint32_t seed;
};

void PrintTo(const OutageCase& c, std::ostream* os) {
  *os << c.name;
}

class GnssOnlyOutage : public ::testing::TestWithParam<OutageCase> {};

// The city loop with one outage 60 s in, no multipath, replayed GNSS only.
Result<DriveReplay> outage_drive(const OutageCase& oc, const TempDir& dir, bool route) {
  sim::SimConfig c;
  c.seed = oc.seed;
  c.multipath_per_min = 0.0;
  c.outages = {{60.0, oc.outage_s}};
  if (Status st = sim::write_drive_folder(simulate(c), dir.root()); !st.ok()) return st.error();
  return open_gnss_only(dir.root(), route);
}

// Without CAN and without a route the filter cannot know where the car turned: it must at
// least not do worse than freezing the last pose (the car brakes and turns where the filter
// would drive straight on at full speed), and its covariance must cover the error.
TEST_P(GnssOnlyOutage, NoRouteIsNoWorseThanHoldingTheLastPose) {
  TempDir dir(GetParam().name);
  Result<DriveReplay> replay = outage_drive(GetParam(), dir, /*route=*/false);
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  const OutageEnd e = replay_outage(*replay);
  std::printf("%s: no route: end %.1f m (held %.1f m), sigma %.1f m, after %.1f m\n",
              GetParam().name, e.pose_m, e.held_m, e.sigma_m, e.max_after_m);
  ASSERT_GT(e.samples, 0);
  EXPECT_LE(e.pose_m, e.held_m);
  EXPECT_LE(e.pose_m, 3.0 * e.sigma_m);
  EXPECT_EQ(e.tunnel_samples, 0);
  EXPECT_LT(e.max_after_m, 15.0);  // back on the fixes
  EXPECT_EQ(replay->session().counts().tunnels, 0u);
}

// With the route matched, tunnel mode carries the pose along the route at a speed that slows
// for its turns: the error is what the speed guess gets wrong along the road, and the
// along-track sigma says so.
TEST_P(GnssOnlyOutage, TunnelModeCarriesThePoseAlongTheRoute) {
  TempDir dir(GetParam().name);
  Result<DriveReplay> replay = outage_drive(GetParam(), dir, /*route=*/true);
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  const OutageEnd e = replay_outage(*replay);
  std::printf("%s: tunnel: end %.1f m (held %.1f m), along %.1f m (sigma %.1f m), after %.1f m\n",
              GetParam().name, e.pose_m, e.held_m, e.along_m, e.along_sigma_m, e.max_after_m);
  ASSERT_GT(e.samples, 0);
  EXPECT_GE(e.tunnel_samples, e.samples - 26);  // every sample after the outage threshold
  EXPECT_EQ(e.off_route_samples, 0);
  // The speed follows the route's turns and the braking the last fixes saw: never worse than
  // holding, and long outages far better.
  EXPECT_LE(e.pose_m, e.held_m);
  if (GetParam().outage_s >= 30.0) {
    EXPECT_LE(e.pose_m, 0.1 * e.held_m);
  }
  EXPECT_LE(e.along_m, 3.0 * e.along_sigma_m);
  EXPECT_LT(e.max_after_m, 10.0);  // the first fixes after it are taken
  EXPECT_EQ(replay->session().counts().tunnels, 1u);
  EXPECT_EQ(replay->session().filter().counts().constraints, 1u);
  EXPECT_EQ(replay->session().filter().counts().resets, 0u);
  EXPECT_EQ(replay->session().matcher()->off_route_events(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Cases, GnssOnlyOutage,
                         ::testing::Values(OutageCase{"outage_10s", 10.0, 201},
                                           OutageCase{"outage_30s", 30.0, 202},
                                           OutageCase{"outage_60s", 60.0, 203}),
                         [](const ::testing::TestParamInfo<OutageCase>& i) {
                           return std::string(i.param.name);
                         });

// 400 m east, a right-angle turn left, 300 m north: a street corner.
Route corner_route() {
  Route r;
  r.name = "corner";
  const LocalFrame frame(sim::city_route().points.front());
  for (int k = 0; k <= 20; ++k) r.points.push_back(frame.to_geo({20.0 * k, 0.0, 0.0}));
  for (int k = 1; k <= 15; ++k) r.points.push_back(frame.to_geo({400.0, 20.0 * k, 0.0}));
  return r;
}

// The outage begins as the car brakes for the corner: held at its speed, tunnel mode carries
// the pose round the corner at 50 km/h, well beyond where the car is; following the route's
// geometry and the braking it saw, it stays with the car.
TEST(GnssOnlyTunnel, BrakingIntoACornerTheTunnelSlowsForIt) {
  sim::SimConfig c;
  c.seed = 41;
  c.multipath_per_min = 0.0;
  const sim::SimDrive plain = simulate(c, corner_route());
  // 1.5 s after the car starts braking for the corner, 8 s long.
  double brake_t = -1.0;
  for (std::size_t i = 1; i < plain.truth.size() && brake_t < 0.0; ++i)
    if (plain.truth[i].speed_mps < plain.truth[i - 1].speed_mps - 1e-3 &&
        plain.truth[i].s_m > 200.0)
      brake_t = plain.truth[i].t_s - c.start_utc_s;
  ASSERT_GT(brake_t, 0.0);
  c.outages = {{brake_t + 1.5, 8.0}};
  TempDir dir("corner");
  ASSERT_TRUE(sim::write_drive_folder(simulate(c, corner_route()), dir.root()).ok());
  auto replay_with = [&](bool profile) {
    PoseSessionConfig session;
    session.tunnel_speed_profile = profile;
    Result<DriveReplay> replay = open_gnss_only(dir.root(), true, session);
    EXPECT_TRUE(replay.ok()) << replay.error().message;
    const OutageEnd e = replay_outage(*replay);
    EXPECT_EQ(replay->session().counts().tunnels, 1u);
    return e;
  };
  const OutageEnd held = replay_with(false);
  const OutageEnd profiled = replay_with(true);
  std::printf("corner: held speed %.1f m, profile %.1f m, last pose held %.1f m, sigma %.1f m\n",
              held.pose_m, profiled.pose_m, profiled.held_m, profiled.along_sigma_m);
  ASSERT_GT(profiled.samples, 0);
  EXPECT_GT(held.pose_m, profiled.held_m);  // the case the profile is for
  EXPECT_LE(profiled.pose_m, 0.5 * profiled.held_m);
  EXPECT_LE(profiled.pose_m, 0.25 * held.pose_m);
  EXPECT_LE(profiled.along_m, 3.0 * profiled.along_sigma_m);
  EXPECT_GE(profiled.tunnel_samples, profiled.samples - 26);
}

// The RMS of a GNSS-only replay of `drive` (no route), with its counts.
struct ReplayRun {
  sim::DriveErrors errors;
  PoseFilterCounts filter;
  PoseSessionCounts session;
  DriveReplayInfo info;
};
ReplayRun run(const sim::SimDrive& drive, const char* name, const PoseSessionConfig& session = {},
              bool use_can = false,
              const std::function<void(double, const PoseEstimate&)>& each = nullptr) {
  TempDir dir(name);
  EXPECT_TRUE(sim::write_drive_folder(drive, dir.root()).ok());
  DriveReplayOptions o;
  o.use_can = use_can;
  o.match_route = false;
  o.session = session;
  o.session.filter.use_can = use_can;
  Result<DriveReplay> replay = DriveReplay::open(dir.root(), o);
  EXPECT_TRUE(replay.ok()) << replay.error().message;
  ReplayRun r;
  r.errors = sim::evaluate(*replay, false, each);
  r.filter = replay->session().filter().counts();
  r.session = replay->session().counts();
  r.info = replay->info();
  return r;
}

sim::SimConfig bad_input_drive() {
  sim::SimConfig c;
  c.seed = 31;
  c.gnss_sigma_m = 2.0;
  c.multipath_per_min = 0.0;
  return c;
}

TEST(GnssBadInput, AZeroSigmaFallsBackToHdopAndIsCounted) {
  const sim::SimDrive clean = simulate(bad_input_drive());
  sim::SimDrive zero = clean;
  for (auto& [t, s] : zero.nmea)
    if (is(s, "GST")) s = with_field(with_field(s, 6, "0.00"), 7, "0.00");
  const ReplayRun a = run(clean, "clean");
  const ReplayRun b = run(zero, "zero");
  EXPECT_EQ(a.session.fixes_sigma_zero, 0u);
  EXPECT_EQ(b.session.fixes_sigma_zero, b.session.fixes - b.session.fixes_invalid);
  // The simulated receiver's HDOP says what its GST says: the same pose.
  EXPECT_NEAR(b.errors.pos_rms_m, a.errors.pos_rms_m, 0.02);
}

TEST(GnssBadInput, AnAbsurdSigmaDropsTheFixAndIsCounted) {
  sim::SimDrive d = simulate(bad_input_drive());
  int absurd = 0, epochs = 0;
  for (auto& [t, s] : d.nmea)
    if (is(s, "GST") && ++epochs % 10 == 0) {  // every 10th epoch: "somewhere within 5 km"
      s = with_field(with_field(s, 6, "5000.00"), 7, "5000.00");
      ++absurd;
    }
  const ReplayRun r = run(d, "absurd");
  EXPECT_EQ(r.filter.sigma_absurd, static_cast<std::uint64_t>(absurd));
  EXPECT_LT(r.errors.pos_rms_m, 3.0);  // the other nine in ten carry it
  EXPECT_EQ(r.filter.resets, 0u);
}

TEST(GnssBadInput, AnOptimisticSigmaIsScaledUpByTheInnovations) {
  // The receiver claims 5 cm where its noise is 2 m + 1 m bias: taken at its word, the gate
  // rejects nearly every fix and the filter keeps re-anchoring on a jumpy stream.
  const sim::SimDrive clean = simulate(bad_input_drive());
  sim::SimDrive optimistic = clean;
  for (auto& [t, s] : optimistic.nmea)
    if (is(s, "GST")) s = with_field(with_field(s, 6, "0.05"), 7, "0.05");
  PoseSessionConfig believe;
  believe.filter.sigma_scale_rate = 0.0;
  const ReplayRun honest = run(clean, "honest");
  const ReplayRun scaled = run(optimistic, "scaled");
  const ReplayRun believed = run(optimistic, "believed", believe);
  std::printf("rms: honest %.2f m, scaled %.2f m , believed %.2f m (%llu resets)\n",
              honest.errors.pos_rms_m, scaled.errors.pos_rms_m, believed.errors.pos_rms_m,
              static_cast<unsigned long long>(believed.filter.resets));
  EXPECT_GT(scaled.filter.sigma_inflated, 0u);
  EXPECT_EQ(honest.filter.sigma_inflated, 0u);
  EXPECT_LT(scaled.errors.pos_rms_m, 1.25 * honest.errors.pos_rms_m);
  EXPECT_LT(scaled.errors.pos_rms_m, believed.errors.pos_rms_m);
}

TEST(GnssBadInput, AFixFromTheFutureIsDroppedAndNothingElseMoves) {
  const sim::SimDrive clean = simulate(bad_input_drive());
  sim::SimDrive future = clean;
  const double glitch_utc = clean.nmea.front().first + 80.0;  // one epoch 30 s ahead
  retime(future, [&](double utc) { return std::fabs(utc - glitch_utc) < 1e-3 ? 30.0 : 0.0; });
  const ReplayRun a = run(clean, "clean");
  const ReplayRun b = run(future, "future");
  EXPECT_EQ(b.info.nmea_future_epochs, 1u);
  EXPECT_EQ(b.info.nmea_clock_jumps, 0u);
  EXPECT_EQ(b.session.fixes_future, 1u);
  EXPECT_EQ(b.session.gnss_clock_steps, 0u);
  EXPECT_EQ(b.filter.clock_jumps, 0u);
  EXPECT_EQ(b.filter.out_of_order, a.filter.out_of_order);
  EXPECT_EQ(b.filter.fixes_used + 1, a.filter.fixes_used);
  EXPECT_NEAR(b.errors.pos_rms_m, a.errors.pos_rms_m, 0.02);
}

// GNSS lagging CAN by a drift that grows from 0 to 0.8 s over the drive (the receiver's clock
// or its latency walking off). Fused as stamped, every fix pulls the pose back by lag x speed;
// with the lag estimated from the two speeds the fixes are moved on by it first.
TEST(GnssBadInput, ClocksDriftingApartTheLagIsEstimatedFromSpeed) {
  const sim::SimDrive clean = simulate(bad_input_drive());
  const double t0 = clean.nmea.front().first;
  const double span = clean.nmea.back().first - t0;
  auto lag_at = [&](double t) { return 0.8 * std::clamp((t - t0) / span, 0.0, 1.0); };
  sim::SimDrive drift = clean;
  retime(drift, lag_at);
  PoseSessionConfig ignore;
  ignore.gnss_lag.enabled = false;
  double clean_worst = 0.0, worst = 0.0, worst_all = 0.0, last = 0.0;
  const ReplayRun a = run(clean, "clean", {}, true, [&](double, const PoseEstimate& p) {
    clean_worst = std::fmax(clean_worst, std::fabs(p.gnss_lag_s));
  });
  const ReplayRun b = run(drift, "ignored", ignore, true);
  const ReplayRun c = run(drift, "estimated", {}, true, [&](double t, const PoseEstimate& p) {
    if (!p.can_fresh) return;  // applied only with CAN
    last = p.gnss_lag_s;
    worst_all = std::fmax(worst_all, std::fabs(p.gnss_lag_s - lag_at(t)));
    if (t - t0 > 60.0) worst = std::fmax(worst, std::fabs(p.gnss_lag_s - lag_at(t)));
  });
  std::printf(
      "drift 0 -> 0.8 s: rms no drift %.2f m, ignored %.2f m, estimated %.2f m; lag error "
      "after 60 s <= %.3f s (all along %.3f s), at the end %.2f s (true %.2f); no drift: |lag| <= "
      "%.3f s; "
      "%llu fits, %llu steady, %llu changes\n",
      a.errors.pos_rms_m, b.errors.pos_rms_m, c.errors.pos_rms_m, worst, worst_all, last,
      lag_at(t0 + span), clean_worst, static_cast<unsigned long long>(c.session.gnss_lag.fits),
      static_cast<unsigned long long>(c.session.gnss_lag.steady),
      static_cast<unsigned long long>(c.session.gnss_lag.changes));
  // Applying the true lag gives the no-drift RMS (1.34 m against 1.30 m, measured): what is
  // left is the estimate's error (a window's fit is ~10 s old; the first minute it catches up).
  EXPECT_LE(c.errors.pos_rms_m, 1.25 * a.errors.pos_rms_m);
  EXPECT_LE(c.errors.pos_rms_m, 0.4 * b.errors.pos_rms_m);
  EXPECT_LE(worst, 0.1);
  EXPECT_LE(clean_worst, 0.12);
  EXPECT_GE(c.session.gnss_lag.changes, 5u);  // 0 -> 0.8 s in steps of more than 0.1 s
  EXPECT_EQ(c.session.gnss_lag.out_of_bound, 0u);
  EXPECT_EQ(a.session.gnss_lag.changes, 0u);
  EXPECT_EQ(b.session.gnss_lag.fits, 0u);
}

// A lag beyond the bound (2.5 s, against 2 s) is not applied: counted, the fixes taken as
// stamped.
TEST(GnssBadInput, ALagBeyondTheBoundIsCountedAndNotApplied) {
  sim::SimDrive late = simulate(bad_input_drive());
  retime(late, [](double) { return 2.5; });
  double most = 0.0;
  const ReplayRun r = run(late, "late", {}, true, [&](double, const PoseEstimate& p) {
    most = std::fmax(most, std::fabs(p.gnss_lag_s));
  });
  EXPECT_GT(r.session.gnss_lag.out_of_bound, 10u);
  EXPECT_EQ(r.session.gnss_lag.fits, 0u);
  EXPECT_EQ(most, 0.0);
}

// Heading on GNSS alone at 1 Hz (sigma 3 m, bias 1 m): the course counts as the Doppler
// velocity's direction (sigma_vel / speed), so the filter's heading does not lag each turn as it
// did with the old 0.03 + 0.5 / speed rad; on the route, where the road is straight, the
// displayed heading follows the road's tangent.
TEST(GnssOnlyHeading, OneHertzCourseCountsAndTheRouteStraightensTheDisplay) {
  sim::SimConfig c;
  c.seed = 17;
  c.gnss_rate_hz = 1.0;
  c.gnss_sigma_m = 3.0;
  c.gnss_bias_sigma_m = 1.0;
  const sim::SimDrive drive = simulate(c);
  TempDir dir("heading1hz");
  ASSERT_TRUE(sim::write_drive_folder(drive, dir.root()).ok());
  auto heading = [&](const PoseSessionConfig& session, bool displayed) {
    Result<DriveReplay> replay = open_gnss_only(dir.root(), true, session);
    EXPECT_TRUE(replay.ok());
    return replay.ok() ? sim::evaluate(*replay, displayed).heading_rms_deg : 1e9;
  };
  PoseSessionConfig old_course;
  old_course.filter.gnss_velocity_sigma_mps = 0.5;
  old_course.filter.course_floor_sigma_rad = 0.03;
  PoseSessionConfig no_route_heading;
  no_route_heading.route_heading = false;
  const double before = heading(old_course, false);
  const double filter = heading({}, false);
  const double displayed = heading({}, true);
  const double displayed_off = heading(no_route_heading, true);
  std::printf(
      "1 Hz heading RMS > 3 m/s: old course sigma %.2f deg, filter %.2f, displayed %.2f "
      "(route heading off: %.2f)\n",
      before, filter, displayed, displayed_off);
  EXPECT_LT(filter, before - 0.1);
  EXPECT_NEAR(displayed_off, filter, 1e-9);  // off: the filter's heading, as before
  // Measured: 3.38 deg with the old course sigma, 3.02 filter, 2.69 displayed (a city loop of
  // corners; the straights are what the route helps on).
  EXPECT_LT(displayed, filter - 0.2);
}

}  // namespace
}  // namespace berann
