// A steady-state frame allocates nothing on the heap, so the in-car loop cannot fragment
// memory: this binary replaces the global operator new with one that counts the calls made on
// the counting thread while counting is on. After warm-up frames, set_pose + render_frame +
// present over a simulated drive (the full view: route, relevance, metrics, day/night) must
// count zero. BERANN_ALLOC_TRACE=1 prints a backtrace of each counted allocation.
#include <execinfo.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <new>

#include <berann/input/dbc.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/view/navigation_view.hpp>
#include "../bake/bake_test_support.hpp"
#include "bake/bake_pipeline.hpp"
#include "bake/synth/synth_city.hpp"
#include "render/gl_fixture.hpp"
#include "sim/drive_eval.hpp"
#include "sim/drive_synth.hpp"
#include "support/sim_drive.hpp"
#include "support/test_data.hpp"

namespace {

thread_local bool t_counting = false;
thread_local bool t_in_trace = false;
thread_local std::uint64_t t_allocations = 0;
bool g_trace = false;

void count_allocation() {
  if (!t_counting || t_in_trace) return;
  ++t_allocations;
  if (!g_trace) return;
  t_in_trace = true;
  void* frames[24];
  const int n = ::backtrace(frames, 24);
  ::backtrace_symbols_fd(frames, n, STDERR_FILENO);
  (void)!::write(STDERR_FILENO, "----\n", 5);
  t_in_trace = false;
}

void* allocate(std::size_t n) {
  count_allocation();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}

void* allocate_aligned(std::size_t n, std::align_val_t a) {
  count_allocation();
  const std::size_t align = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(align, (n + align - 1) / align * align)) return p;
  throw std::bad_alloc();
}

}  // namespace

// Under AddressSanitizer its own operator new stays (the test skips).
#if !defined(__SANITIZE_ADDRESS__)
void* operator new(std::size_t n) {
  return allocate(n);
}
void* operator new[](std::size_t n) {
  return allocate(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return allocate_aligned(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return allocate_aligned(n, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
#endif

namespace berann::test {
namespace {

class FrameAllocGlTest : public GlTest {};

// The counter itself counts (else a zero below would prove nothing).
TEST_F(FrameAllocGlTest, TheCounterCountsOnItsThreadOnly) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer keeps its own operator new";
#endif
  t_allocations = 0;
  t_counting = true;
  auto* v = new std::vector<int>(100);
  t_counting = false;
  delete v;
  EXPECT_EQ(t_allocations, 2u);  // the vector and its storage
}

TEST_F(FrameAllocGlTest, SteadyStateFramesAllocateNothing) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer keeps its own operator new";
#endif
  g_trace = std::getenv("BERANN_ALLOC_TRACE") != nullptr;
  bake::SynthOptions so;
  so.target_buildings = 150;
  so.half_size_m = 900.0;
  auto files = bake::write_synth_city(fresh_temp_dir("alloc_src"), so);
  ASSERT_TRUE(files.ok());
  bake::BakeInputs in = bake::synth_city_bake_inputs(*files);
  in.no_labels = true;
  in.preset_paths = bake::shipped_preset_paths(source_dir());
  in.out_dir = fresh_temp_dir("alloc_pack");
  ASSERT_TRUE(bake::bake(in).ok());
  auto route = load_route(files->route_path);
  ASSERT_TRUE(route.ok());

  ViewOptions o;
  o.size = {320, 180};
  o.presets = *panorama::load_preset_set(source_dir() + "/routes/presets/view_angle_table.json");
  o.policy = *load_view_policy(source_dir() + "/routes/presets/view_policy.json");
  o.relevance = *load_relevance_style(source_dir() + "/routes/styles/relevance.json");
  auto created = NavigationView::create(*device_, o);
  ASSERT_TRUE(created.ok());
  NavigationView& view = **created;
  ASSERT_TRUE(view.load_scene_pack(in.out_dir).ok());
  ASSERT_TRUE(view.set_route(*route).ok());

  sim::SimConfig c;
  c.multipath_per_min = 2.0;
  const sim::SimDrive drive = simulate(c, *route);
  auto dbc = DbcDatabase::parse(drive.dbc_text, "sim.dbc");
  ASSERT_TRUE(dbc.ok());
  auto codec = VehicleCodec::create(drive.profile, *dbc);
  ASSERT_TRUE(codec.ok());
  PoseSessionConfig pc;
  pc.origin = view.origin();
  PoseSession session(pc, std::move(*codec), drive.route);

  const double t0 = drive.truth.front().t_s;
  std::size_t next_nmea = 0, next_can = 0;
  std::uint64_t counted = 0;
  int frames_counted = 0;
  int frames_streaming = 0;  // measured frames that took a new tile
  std::size_t decoded_before = 0;
  for (int frame = 0; frame < 80; ++frame) {
    const double t = t0 + 0.5 * frame;  // 2 frames a second of driving: 40 s
    for (; next_nmea < drive.nmea.size() && drive.nmea[next_nmea].first <= t; ++next_nmea)
      session.on_nmea_bytes(t, drive.nmea[next_nmea].second + "\r\n");
    for (; next_can < drive.can.size() && drive.can[next_can].time_s <= t; ++next_can)
      session.on_can_frame(drive.can[next_can].time_s, drive.can[next_can].frame);
    const PoseEstimate& pose = session.advance_to(t);
    const bool measured = frame >= 40;  // after 20 s: moving, matched, every pass warm
    t_allocations = 0;
    t_counting = measured;
    view.set_pose(pose);
    view.set_utc_time(t);
    Result<ViewFrameStats> stats = view.render_frame(t);
    const bool presented = view.present().ok();
    t_counting = false;
    ASSERT_TRUE(stats.ok());
    ASSERT_TRUE(presented);
    // A tile that arrives allocates (its decoded mesh, its GPU slot): streamed packs count
    // the frames that bring none.
    const bool tiles_arrived = stats->tiles.uploaded > 0 || stats->tiles.decoded != decoded_before;
    decoded_before = stats->tiles.decoded;
    if (!measured) continue;
    EXPECT_EQ(stats->pose_status, "tracking+matched") << "frame " << frame;
    if (tiles_arrived) {
      ++frames_streaming;
      continue;
    }
    counted += t_allocations;
    ++frames_counted;
  }
  std::error_code ec;
  std::filesystem::remove_all(in.out_dir, ec);
  std::filesystem::remove_all(std::filesystem::path(files->osm_path).parent_path(), ec);
  EXPECT_EQ(frames_counted + frames_streaming, 40);
  EXPECT_GE(frames_counted, 20) << frames_streaming << " frames took a tile";
  EXPECT_EQ(counted, 0u) << "heap allocations in " << frames_counted
                         << " steady-state frames (BERANN_ALLOC_TRACE=1 shows where)";
}

}  // namespace
}  // namespace berann::test
