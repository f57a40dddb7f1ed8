// The fault catalogue (docs/stability.md), each fault injected while the frame loop runs: a
// small synthetic city baked once, a simulated drive along its route fed to a PoseSession as
// NMEA bytes and CAN frames on the host's clock, NavigationView::render_frame once a second. Every
// frame must draw with a finite camera; each fault shows in its counter; the pose comes back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <berann/input/dbc.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/pose/input_pump.hpp>
#include <berann/pose/reconnecting_source.hpp>
#include <berann/view/navigation_view.hpp>
#include "../bake/bake_test_support.hpp"
#include "bake/bake_pipeline.hpp"
#include "bake/synth/synth_city.hpp"
#include "render/gl_fixture.hpp"
#include "render/gl_program.hpp"
#include "serial/serial_port.hpp"
#include "sim/drive_eval.hpp"
#include "sim/drive_synth.hpp"
#include "support/pty.hpp"
#include "support/sim_drive.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDriveS = 50.0;  // of each drive
constexpr double kStepS = 0.1;    // the input pump's period
constexpr int kFrameEvery = 10;   // steps: a frame a second

// What a fault does to the inputs, by the time since the drive began.
struct Faults {
  // The bytes of one sentence (with CR LF) as they arrive; may add or cut.
  std::function<std::string(double t, std::string bytes)> nmea;
  // False drops the frame; may change it.
  std::function<bool(double t, CanFrame& frame)> can;
  // Extra CAN frames arriving at t (error frames).
  std::function<std::vector<CanFrame>(double t)> can_extra;
  // The host clock's offset from the drive's clock (a clock that jumps).
  std::function<double(double t)> clock;
  // Called before each frame with the view (setters given bad values).
  std::function<void(double t, NavigationView& view)> before_frame;
};

struct FrameRow {
  double t = 0.0;
  std::string pose_status;
  bool can_fresh = false;
  double since_fix_s = 0.0;
  double error_m = 0.0;  // displayed position against the truth
};

struct DriveRun {
  int frames = 0;
  int frames_drawn = 0;
  int cameras_finite = 0;
  std::vector<FrameRow> rows;
  PoseSessionCounts counts;
  PoseFilterCounts filter;
  ViewFaultCounts faults;
  std::size_t last_features_visible = 0;
  std::size_t last_route_px = 0;
  // The largest error of the displayed pose in [from, to) seconds of the drive.
  double max_error(double from, double to) const {
    double e = 0.0;
    for (const FrameRow& r : rows)
      if (r.t >= from && r.t < to) e = std::max(e, r.error_m);
    return e;
  }
  const FrameRow& at(double t) const {
    for (const FrameRow& r : rows)
      if (r.t >= t) return r;
    return rows.back();
  }
};

bool finite(const Camera& c) {
  return std::isfinite(c.position_enu.x) && std::isfinite(c.position_enu.y) &&
         std::isfinite(c.position_enu.z) && std::isfinite(c.compass_rad);
}

class FaultGlTest : public GlTest {
 protected:
  // The pack is baked once per build of this binary and shared by its tests (ctest runs each
  // in its own process): baked into a fresh folder, then renamed into place.
  static void SetUpTestSuite() {
    namespace fs = std::filesystem;
    const auto stamp = fs::last_write_time("/proc/self/exe").time_since_epoch().count();
    const fs::path dir = fs::temp_directory_path() / ("berann-fault-pack-" + std::to_string(stamp));
    if (!fs::exists(dir / "route.gpx")) {
      bake::SynthOptions so;
      so.target_buildings = 150;
      so.half_size_m = 900.0;
      auto files = bake::write_synth_city(fresh_temp_dir("fault_src"), so);
      ASSERT_TRUE(files.ok()) << files.error().message;
      bake::BakeInputs in = bake::synth_city_bake_inputs(*files);
      in.no_labels = true;
      in.preset_paths = bake::shipped_preset_paths(source_dir());
      in.out_dir = fresh_temp_dir("fault_pack");
      auto baked = bake::bake(in);
      ASSERT_TRUE(baked.ok()) << baked.error().message;
      fs::copy_file(files->route_path, fs::path(in.out_dir) / "route.gpx");
      std::error_code ec;
      fs::rename(in.out_dir, dir, ec);  // another process may have been first: use its pack
      fs::remove_all(in.out_dir, ec);
      fs::remove_all(fs::path(files->route_path).parent_path(), ec);
    }
    pack_ = new std::string(dir.string());
    auto route = load_route((dir / "route.gpx").string());
    ASSERT_TRUE(route.ok()) << route.error().message;
    route_ = new Route(*route);
  }
  static void TearDownTestSuite() {
    delete pack_;
    delete route_;
  }

  void SetUp() override {
    GlTest::SetUp();
    // A failed set-up only makes gtest skip the tests (and ctest count them skipped).
    ASSERT_NE(route_, nullptr) << "the pack did not bake, or its route did not load";
  }

  std::unique_ptr<NavigationView> make_view(GpuDevice& device) {
    ViewOptions o;
    o.size = {256, 144};
    auto set = panorama::load_preset_set(source_dir() + "/routes/presets/view_angle_table.json");
    EXPECT_TRUE(set.ok());
    o.presets = *set;
    auto view = NavigationView::create(device, o);
    EXPECT_TRUE(view.ok()) << (view.ok() ? "" : view.error().message);
    if (!view.ok()) return nullptr;
    EXPECT_TRUE((*view)->load_scene_pack(*pack_).ok());
    EXPECT_TRUE((*view)->set_route(*route_).ok());
    return std::move(*view);
  }

  static sim::SimConfig drive_config() {
    sim::SimConfig c;
    c.multipath_per_min = 0.0;
    c.gnss_rate_hz = 5.0;
    return c;
  }

  PoseSession make_session(const sim::SimDrive& drive, const NavigationView& view) {
    PoseSessionConfig config;
    config.origin = view.origin();
    Result<DbcDatabase> dbc = DbcDatabase::parse(drive.dbc_text, "sim.dbc");
    EXPECT_TRUE(dbc.ok());
    Result<VehicleCodec> codec = VehicleCodec::create(drive.profile, *dbc);
    EXPECT_TRUE(codec.ok());
    return PoseSession(config, std::move(*codec), drive.route);
  }

  // The drive's first kDriveS through the session and the view, with the faults.
  DriveRun run(const sim::SimDrive& drive, const Faults& f) {
    auto view = make_view(*device_);
    DriveRun out;
    if (!view) return out;
    PoseSession session = make_session(drive, *view);
    const LocalFrame frame(*view->origin());
    const double t0 = drive.truth.front().t_s;
    std::size_t next_nmea = 0, next_can = 0, next_truth = 0;
    for (int step = 0; step * kStepS <= kDriveS; ++step) {
      const double t = step * kStepS;
      const double host = t0 + t + (f.clock ? f.clock(t) : 0.0);
      for (; next_nmea < drive.nmea.size() && drive.nmea[next_nmea].first <= t0 + t; ++next_nmea) {
        std::string bytes = drive.nmea[next_nmea].second + "\r\n";
        if (f.nmea) bytes = f.nmea(t, bytes);
        session.on_nmea_bytes(host, bytes);
      }
      for (; next_can < drive.can.size() && drive.can[next_can].time_s <= t0 + t; ++next_can) {
        CanFrame fr = drive.can[next_can].frame;
        if (!f.can || f.can(t, fr)) session.on_can_frame(host, fr);
      }
      if (f.can_extra)
        for (const CanFrame& fr : f.can_extra(t)) session.on_can_frame(host, fr);
      if (step % kFrameEvery != 0) continue;
      const PoseEstimate& pose = session.advance_to(host);
      view->set_pose(pose);
      if (f.before_frame) f.before_frame(t, *view);
      Result<ViewFrameStats> stats = view->render_frame(host);
      ++out.frames;
      if (!stats.ok()) continue;
      ++out.frames_drawn;
      out.cameras_finite += finite(stats->camera);
      while (next_truth + 1 < drive.truth.size() && drive.truth[next_truth].t_s < t0 + t)
        ++next_truth;
      const glm::dvec3 truth = frame.to_enu(drive.truth[next_truth].geo);
      FrameRow row;
      row.t = t;
      row.pose_status = stats->pose_status;
      row.can_fresh = pose.can_fresh;
      row.since_fix_s = pose.since_fix_s;
      row.error_m = pose.valid() ? glm::length(pose.display_pos_enu() - glm::dvec2(truth)) : 0.0;
      out.rows.push_back(row);
      out.faults = stats->faults;
      out.last_features_visible = stats->metrics.features_visible;
      out.last_route_px = stats->metrics.route_visible_px;
    }
    out.counts = session.counts();
    out.filter = session.filter().counts();
    return out;
  }

  // Every frame drew, with a finite camera, and the drive ended tracking on the route.
  static void expect_survived(const DriveRun& r) {
    EXPECT_EQ(r.frames, int(kDriveS / (kStepS * kFrameEvery)) + 1);
    EXPECT_EQ(r.frames_drawn, r.frames);
    EXPECT_EQ(r.cameras_finite, r.frames_drawn);
    ASSERT_FALSE(r.rows.empty());
    EXPECT_EQ(r.rows.back().pose_status.rfind("tracking", 0), 0u) << r.rows.back().pose_status;
    EXPECT_GT(r.last_features_visible, 0u);
    EXPECT_GT(r.last_route_px, 0u);
  }

  static std::string* pack_;
  static Route* route_;
};
std::string* FaultGlTest::pack_ = nullptr;
Route* FaultGlTest::route_ = nullptr;

// No fault: what the others are measured against.
TEST_F(FaultGlTest, CleanDriveTracksTheRoute) {
  const sim::SimDrive drive = simulate(drive_config(), *route_);
  const DriveRun r = run(drive, {});
  expect_survived(r);
  EXPECT_LT(r.max_error(5.0, kDriveS), 8.0);
  EXPECT_EQ(r.faults.non_finite + r.faults.clock_back + r.faults.clock_jumps, 0u);
}

// 15 s without GNSS: dead reckoning on CAN, the position error bounded, then tracking again.
TEST_F(FaultGlTest, GnssOutageDeadReckonsAndComesBack) {
  sim::SimConfig c = drive_config();
  c.outages = {{20.0, 15.0}};
  const DriveRun r = run(simulate(c, *route_), {});
  expect_survived(r);
  EXPECT_EQ(r.at(33.0).pose_status.rfind("dead_reckoning", 0), 0u) << r.at(33.0).pose_status;
  EXPECT_GT(r.at(33.0).since_fix_s, 10.0);
  EXPECT_LT(r.max_error(20.0, 40.0), 15.0);
}

// Fixes 50 m off (multipath): gated, the displayed pose does not jump.
TEST_F(FaultGlTest, A50mJumpIsGatedAndTheViewDoesNotJump) {
  sim::SimConfig c = drive_config();
  c.multipath_per_min = 6.0;
  c.multipath_jump_m = 50.0;
  const sim::SimDrive drive = simulate(c, *route_);
  ASSERT_GT(drive.multipath_epochs, 2);
  const DriveRun r = run(drive, {});
  expect_survived(r);
  EXPECT_GT(r.filter.fixes_gated, 0u);
  EXPECT_LT(r.max_error(5.0, kDriveS), 15.0);
}

// Binary garbage between sentences and sentences cut short by the next one: counted, and the
// good sentences around them still make fixes.
TEST_F(FaultGlTest, NmeaGarbageAndSplicedSentencesAreCounted) {
  int n = 0;
  Faults f;
  f.nmea = [&n](double t, std::string bytes) {
    if (t < 10.0 || t > 40.0) return bytes;
    ++n;
    if (n % 7 == 0) return std::string("\x01\xff\x7e garbage \x00\x13", 16) + bytes;
    if (n % 11 == 0) return bytes.substr(0, bytes.size() / 2);  // the next '$' splices it
    if (n % 13 == 0) return bytes.erase(8, 5);  // bytes lost inside: the checksum disagrees
    return bytes;
  };
  const DriveRun r = run(simulate(drive_config(), *route_), f);
  expect_survived(r);
  EXPECT_GT(r.counts.nmea.garbage_bytes, 100u);
  EXPECT_GT(r.counts.nmea.no_checksum, 5u);   // cut short, spliced
  EXPECT_GT(r.counts.nmea.bad_checksum, 5u);  // bytes lost inside
  EXPECT_GT(r.counts.fixes, 200u);
  EXPECT_LT(r.max_error(5.0, kDriveS), 8.0);
}

// The CAN bus goes silent for 15 s: the signals age past the profile's timeout (can_fresh
// false, shown in the pose), GNSS carries on alone, CAN is taken again when it returns.
TEST_F(FaultGlTest, CanSilenceAgesTheSignalsAndGnssCarriesOn) {
  Faults f;
  f.can = [](double t, CanFrame&) { return t < 15.0 || t > 30.0; };
  const DriveRun r = run(simulate(drive_config(), *route_), f);
  expect_survived(r);
  EXPECT_TRUE(r.at(12.0).can_fresh);
  EXPECT_FALSE(r.at(25.0).can_fresh);
  EXPECT_TRUE(r.at(40.0).can_fresh);
  EXPECT_LT(r.max_error(5.0, kDriveS), 8.0);
}

// A burst of error frames, then bus-off (the controller's error frame with CAN_ERR_BUSOFF,
// 0x40, then nothing) for 10 s and the bus back: counted, never decoded.
TEST_F(FaultGlTest, CanErrorBurstAndBusOffAreCountedAndTheBusComesBack) {
  Faults f;
  f.can_extra = [](double t) {
    std::vector<CanFrame> out;
    if (t >= 15.0 && t < 17.0) out.resize(20);  // 200 error frames a second
    if (std::abs(t - 25.0) < 1e-6) out.resize(1);
    for (CanFrame& e : out) {
      e.error = true;
      e.id = std::abs(t - 25.0) < 1e-6 ? 0x40 : 0x04;  // bus-off, controller problems
    }
    return out;
  };
  f.can = [](double t, CanFrame&) { return t < 25.0 || t > 35.0; };
  const DriveRun r = run(simulate(drive_config(), *route_), f);
  expect_survived(r);
  EXPECT_EQ(r.counts.can_error_frames, 401u);
  EXPECT_FALSE(r.at(32.0).can_fresh);
  EXPECT_TRUE(r.at(45.0).can_fresh);
}

// The host clock jumps an hour ahead at 15 s and 30 s back at 30 s: the filter re-anchors,
// the view counts both and snaps its camera; every frame draws and the pose comes back.
TEST_F(FaultGlTest, ClockJumpsForwardAndBackAreCountedAndSurvived) {
  Faults f;
  f.clock = [](double t) { return t < 15.0 ? 0.0 : t < 30.0 ? 3600.0 : 3570.0; };
  const DriveRun r = run(simulate(drive_config(), *route_), f);
  expect_survived(r);
  EXPECT_EQ(r.faults.clock_jumps, 1u);
  EXPECT_EQ(r.faults.clock_back, 1u);
  EXPECT_GE(r.counts.gnss_clock_steps + r.filter.clock_jumps, 1u);
  EXPECT_LT(r.max_error(40.0, kDriveS), 8.0);
}

// NaN and infinity in every numeric input of the view, each refused and counted, the last
// good value kept: the frames go on drawing the city and the route.
TEST_F(FaultGlTest, NonFiniteInputsAreRefusedAndCounted) {
  std::uint64_t given = 0;
  Faults f;
  f.before_frame = [&given](double t, NavigationView& view) {
    if (t < 20.0 || t > 30.0) return;
    PoseEstimate bad;
    bad.status = PoseStatus::tracking;
    bad.pos_enu = {kNaN, 0.0};
    view.set_pose(bad);
    bad.pos_enu = {0.0, 0.0};
    bad.speed_mps = kInf;
    view.set_pose(bad);
    bad.speed_mps = 0.0;
    bad.route.s_m = -kInf;
    view.set_pose(bad);
    view.set_view_angle_override(Degrees(kNaN));
    view.set_utc_time(kInf);
    given += 5;
    if (t == 25.0) {
      view.set_target({kNaN, 0.0, 0.0}, 0.0, 10.0);
      view.set_target({0.0, 0.0, 0.0}, kInf, 10.0);
      given += 2;
      EXPECT_TRUE(view.render_frame(kNaN).ok());
      ++given;
    }
  };
  const DriveRun r = run(simulate(drive_config(), *route_), f);
  expect_survived(r);
  EXPECT_EQ(r.faults.non_finite, given);
  EXPECT_LT(r.max_error(5.0, kDriveS), 8.0);
}

// A route with NaN and out-of-range points: those are dropped and counted, the rest shown.
TEST_F(FaultGlTest, NonFiniteRoutePointsAreDroppedAndTheRestIsShown) {
  auto view = make_view(*device_);
  ASSERT_NE(view, nullptr);
  Route bad = *route_;
  ASSERT_GT(bad.points.size(), 4u);
  bad.points.insert(bad.points.begin() + 1, GeoPoint{kNaN, 6.55, 0.0});
  bad.points.insert(bad.points.begin() + 3, GeoPoint{43.55, kInf, 0.0});
  bad.points.push_back(GeoPoint{91.0, 6.55, 0.0});
  ASSERT_TRUE(view->set_route(bad).ok());
  EXPECT_EQ(view->route()->pos_enu.size(), route_->points.size());
  const sim::SimDrive drive = simulate(drive_config(), *route_);
  PoseSession session = make_session(drive, *view);
  for (const auto& [t, s] : drive.nmea) {
    session.on_nmea_sentence(t, s);
    if (t > drive.nmea.front().first + 20.0) break;
  }
  view->set_pose(session.advance_to(drive.nmea.front().first + 20.0));
  auto stats = view->render_frame(0.0);
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->faults.route_points_dropped, 3u);
  EXPECT_GT(stats->metrics.route_visible_px, 0u);
}

// Tiles corrupt or gone when the pack is opened again mid-drive (a resume): the streamer reads
// each when the view wants it, fails, retries once, names it in a warning and draws the rest;
// the frames go on and the failures are counted.
TEST_F(FaultGlTest, ACorruptOrMissingTileIsReportedAndTheRestDraws) {
  const std::string pack = fresh_temp_dir("fault_pack_copy");
  std::filesystem::copy(*pack_, pack, std::filesystem::copy_options::recursive);
  auto view = make_view(*device_);
  ASSERT_NE(view, nullptr);
  ASSERT_TRUE(view->load_scene_pack(pack).ok());
  const glm::dvec3 start = view->suggested_start_enu();
  view->set_target(start, 0.0, 10.0);
  ASSERT_TRUE(view->render_frame(0.0).ok());
  // Mid-drive the card corrupts one tile under the car and loses another (two layers of the
  // cell there: the view wants both at once).
  std::vector<std::string> broken;
  for (const SceneTile& t : view->scene().tiles)
    if (broken.size() < 2 && start.x >= t.bounds_enu.min.x && start.x <= t.bounds_enu.max.x &&
        start.y >= t.bounds_enu.min.y && start.y <= t.bounds_enu.max.y)
      broken.push_back(t.file);
  ASSERT_EQ(broken.size(), 2u);
  {
    std::ofstream corrupt(pack + "/" + broken[0], std::ios::binary | std::ios::trunc);
    corrupt << "DRACO garbage";
  }
  std::filesystem::remove(pack + "/" + broken[1]);
  testing::internal::CaptureStderr();
  ASSERT_TRUE(view->load_scene_pack(pack).ok());
  ViewFrameStats last;
  for (int i = 1; i <= 6; ++i) {
    view->set_target(start, 0.0, 10.0);
    auto stats = view->render_frame(0.5 * i);
    ASSERT_TRUE(stats.ok());
    EXPECT_GT(stats->metrics.features_visible, 0u);
    last = *stats;
  }
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_EQ(last.tiles.failed, 2u);
  EXPECT_EQ(last.tiles.retried, 2u);
  for (const std::string& f : broken) {
    const std::string name = std::filesystem::path(f).filename().string();
    EXPECT_NE(log.find(name), std::string::npos) << name << " in: " << log;
  }
  EXPECT_NE(log.find("drawn without it"), std::string::npos) << log;
}

// A shader that does not compile: create() fails with the shader's name and the driver's log
// (the host shows its own fallback); the view made before it goes on drawing.
TEST_F(FaultGlTest, AShaderThatFailsToCompileIsAnErrorNamingIt) {
  auto working = make_view(*device_);
  ASSERT_NE(working, nullptr);
  {
    ShaderSourceOverride broken("geometry.frag", "#version 300 es\nvoid main() { oops }\n");
    ViewOptions o;
    o.size = {64, 64};
    o.presets = *panorama::load_preset_set(source_dir() + "/routes/presets/view_angle_table.json");
    auto view = NavigationView::create(*device_, o);
    ASSERT_FALSE(view.ok());
    EXPECT_NE(view.error().message.find("glCompileShader(geometry.frag): "), std::string::npos)
        << view.error().message;
  }
  working->set_target(working->suggested_start_enu(), 0.0, 0.0);
  auto stats = working->render_frame(0.0);
  ASSERT_TRUE(stats.ok());
  EXPECT_GT(stats->metrics.features_visible, 0u);
}

// A pbuffer device whose surface goes away after some frames (a display unplugged): present()
// fails with the call and the code, counted; render_frame goes on, and presents again once
// the surface is back.
class LosingSurface final : public GpuDevice {
 public:
  explicit LosingSurface(std::unique_ptr<GpuDevice> inner) : inner_(std::move(inner)) {}
  bool lost = false;
  Status make_current() override { return inner_->make_current(); }
  glm::ivec2 surface_size() const override { return inner_->surface_size(); }
  Status present() override {
    if (lost) return Error{"eglSwapBuffers: EGL_BAD_SURFACE"};
    return inner_->present();
  }
  std::string description() const override { return inner_->description(); }

 private:
  std::unique_ptr<GpuDevice> inner_;
};

TEST_F(FaultGlTest, ALostSurfaceFailsPresentAndTheFramesGoOn) {
  auto inner = create_pbuffer_device(256, 144);
  if (!inner) GTEST_SKIP() << "pbuffer not offered here: " << inner.error().message;
  LosingSurface device(std::move(*inner));
  auto view = make_view(device);
  ASSERT_NE(view, nullptr);
  const glm::dvec3 start = view->suggested_start_enu();
  for (int i = 0; i < 12; ++i) {
    device.lost = i >= 4 && i < 8;
    view->set_target(start, 0.0, 0.0);
    auto stats = view->render_frame(0.5 * i);
    ASSERT_TRUE(stats.ok()) << i;
    EXPECT_EQ(stats->faults.present_failed, std::uint64_t(std::clamp(i - 4, 0, 4)));
    Status presented = view->present();
    EXPECT_EQ(presented.ok(), !device.lost)
        << i << ": " << (presented.ok() ? "" : presented.error().message);
    if (!presented.ok()) {
      EXPECT_EQ(presented.error().message, "eglSwapBuffers: EGL_BAD_SURFACE");
    }
  }
  ASSERT_TRUE(device_->make_current().ok());  // the fixture's device for its teardown
}

// The GNSS receiver unplugged mid-drive (its tty hangs up) and plugged in again under the
// same name (a udev link to a new tty): the source is closed, tried again every second,
// reopened; the fixes resume. Counted in ReconnectCounts.
TEST_F(FaultGlTest, ASerialDeviceThatFailsAndComesBackIsReopened) {
  auto view = make_view(*device_);
  ASSERT_NE(view, nullptr);
  const sim::SimDrive drive = simulate(drive_config(), *route_);
  PoseSession session = make_session(drive, *view);
  const std::string link = fresh_temp_dir("fault_tty") + "/gnss";
  auto pty = std::make_unique<Pty>();
  std::filesystem::create_symlink(pty->name, link);
  auto first = SerialPort::open(link, 115200);
  ASSERT_TRUE(first.ok()) << first.error().message;
  ReconnectingSource<ByteStream> gnss(std::unique_ptr<ByteStream>(std::move(*first)), [&link] {
    Result<std::unique_ptr<SerialPort>> p = SerialPort::open(link, 115200);
    if (!p.ok()) return Result<std::unique_ptr<ByteStream>>(p.error());
    return Result<std::unique_ptr<ByteStream>>(std::unique_ptr<ByteStream>(std::move(*p)));
  });
  const double t0 = drive.nmea.front().first;
  std::size_t next = 0;
  std::uint64_t fixes_before_unplug = 0;
  for (int step = 0; step * kStepS <= 40.0; ++step) {
    const double t = step * kStepS, host = t0 + t;
    if (std::abs(t - 15.0) < 1e-6) {  // unplugged
      fixes_before_unplug = session.counts().fixes;
      pty.reset();
      std::filesystem::remove(link);
    }
    if (std::abs(t - 22.0) < 1e-6) {  // plugged in again
      pty = std::make_unique<Pty>();
      std::filesystem::create_symlink(pty->name, link);
    }
    for (; next < drive.nmea.size() && drive.nmea[next].first <= host; ++next) {
      if (!pty) continue;  // nobody listens while it is unplugged
      const std::string line = drive.nmea[next].second + "\r\n";
      ASSERT_EQ(::write(pty->master, line.data(), line.size()), ssize_t(line.size()));
    }
    if (ByteStream* s = gnss.get(host)) {
      const Result<std::size_t> n = pump_nmea(*s, session, host);
      if (!n.ok()) {
        gnss.failed(n.error(), host);
        session.finish_nmea(host);
      }
    }
    if (step % kFrameEvery == 0) {
      view->set_pose(session.advance_to(host));
      ASSERT_TRUE(view->render_frame(host).ok());
    }
  }
  EXPECT_EQ(gnss.counts().failures, 1u);
  EXPECT_EQ(gnss.counts().reopens, 1u);
  EXPECT_GE(gnss.counts().open_errors, 5u);  // a try a second while it was away
  EXPECT_NE(gnss.last_error().find("No such file or directory"), std::string::npos)
      << gnss.last_error();
  EXPECT_GT(fixes_before_unplug, 50u);
  EXPECT_GT(session.counts().fixes, fixes_before_unplug + 50u);
  EXPECT_EQ(session.pose().status, PoseStatus::tracking);
}

// A GPIO chip that vanishes (its USB hub reset): the read fails, the source is closed and
// tried again; while it is away the last day/night level holds; the pose and the frames go on.
struct VanishingGpio final : GpioEventSource {
  bool* gone;
  explicit VanishingGpio(bool* g) : gone(g) {}
  Result<std::size_t> read_events(std::span<GpioEvent>) override {
    if (*gone) return Error{"gpiod_line_event_read(gpiochip1:4): No such device"};
    return std::size_t{0};
  }
};

TEST_F(FaultGlTest, AGpioChipThatVanishesIsRetriedAndTheLastLevelHolds) {
  auto view = make_view(*device_);
  ASSERT_NE(view, nullptr);
  const sim::SimDrive drive = simulate(drive_config(), *route_);
  PoseSession session = make_session(drive, *view);
  bool gone = false;
  ReconnectingSource<GpioEventSource> gpio(std::make_unique<VanishingGpio>(&gone), [&gone] {
    if (gone)
      return Result<std::unique_ptr<GpioEventSource>>(
          Error{"gpiod_chip_open_lookup(gpiochip1): No such file or directory"});
    return Result<std::unique_ptr<GpioEventSource>>(
        std::unique_ptr<GpioEventSource>(std::make_unique<VanishingGpio>(&gone)));
  });
  const double t0 = drive.nmea.front().first;
  session.on_gpio({t0, GpioLine::day_night, true});
  std::size_t next = 0;
  for (int step = 0; step * kStepS <= 30.0; ++step) {
    const double t = step * kStepS, host = t0 + t;
    gone = t >= 10.0 && t < 20.0;
    for (; next < drive.nmea.size() && drive.nmea[next].first <= host; ++next)
      session.on_nmea_sentence(host, drive.nmea[next].second);
    if (GpioEventSource* g = gpio.get(host))
      if (const Result<std::size_t> n = pump_gpio(*g, session); !n.ok())
        gpio.failed(n.error(), host);
    if (step % kFrameEvery == 0) {
      const PoseEstimate& pose = session.advance_to(host);
      EXPECT_TRUE(pose.night) << t;
      view->set_pose(pose);
      view->set_light_sensor(pose.night);
      auto stats = view->render_frame(host);
      ASSERT_TRUE(stats.ok());
      EXPECT_EQ(stats->night, 1.0);
    }
  }
  EXPECT_EQ(gpio.counts().failures, 1u);
  EXPECT_EQ(gpio.counts().reopens, 1u);
  EXPECT_GE(gpio.counts().open_errors, 8u);
  EXPECT_EQ(session.pose().status, PoseStatus::tracking);
}

}  // namespace
}  // namespace berann::test
