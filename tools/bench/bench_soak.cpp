// The soak suite: one hour of simulated driving (quick: 3 minutes) through the real frame
// loop at 20x: the synthetic default city, its route driven there and back until the hour is
// full, round a turning loop at each end (sim::there_and_back; berann-sim's synthesis: 5 Hz
// GNSS with noise, bias and one 50 m multipath epoch a minute, CAN at 50 Hz), fed to a
// PoseSession as NMEA bytes and CAN frames, the pose into a NavigationView with the shipped
// presets, policy and relevance style, render_frame + present at 30 frames per second of
// display time (20 s of driving per second: 0.67 s a frame), as fast as the device draws, at
// 640x360. Per simulated minute: the frame times (median, p99, max; wall, with glFinish), the
// resident set size, the malloc heap (its size and the part in use) and the tile streamer's
// resident and decoded counts; at the end of each lap (there and back once) the RSS and the
// heap; out/bench/soak.csv, soak_laps.csv and soak.png. The checks: RSS growth after the
// warm-up below 1 %, the p99 of the last minute within 10 % of the first, and every counter
// accounted for (sentences, fixes and CAN frames fed = counted, no frame failed, no input
// refused, nothing absurd or out of order, the multipath epochs gated).
//
// The warm-up: the later of 5 simulated minutes (quick: 1) and the end of the drive's first
// lap, derived from the drive synthesised here (its length along the driven path), before a
// frame is drawn. A streaming runtime's memory is not in its steady state until the view has
// been everywhere the drive takes it: the first lap is the first pass over every street of the
// drive in both directions, the tile cache's first fill, and every later lap drives the same
// streets again. So "growth after the warm-up" is growth that a second pass over the same
// ground brings, which a steady loop must not have. The rule is fixed by the drive, not by the
// run: a measured rule (the first minute after which no tile is read for the first time) would
// move the warm-up with what it is meant to judge, and a tile that came late (a stall) would
// hide the memory it brought. The tile counts are printed beside it as the cross-check (the
// last minute a tile was read; none evicted), and so is the RSS growth after the old fixed
// 5 minutes. Where the first lap does not end inside the drive (the quick soak, 3 minutes of
// a lap of about 7) there is no steady state to judge: the fixed minute is used and said so.
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <berann/core/file_io.hpp>
#include <berann/core/stats.hpp>
#include <berann/geo/local_frame.hpp>
#include <berann/geo/route_file.hpp>
#include <berann/input/dbc.hpp>
#include <berann/view/navigation_view.hpp>
#include "bench_view_common.hpp"
#include "drive_feed.hpp"
#include "memory/heap_trim.hpp"
#include "sim/drive_synth.hpp"
#include "suites.hpp"

namespace berann::bench {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kSpeedup = 20.0;
constexpr double kDisplayHz = 30.0;
constexpr double kFrameS = kSpeedup / kDisplayHz;  // driving per frame
constexpr double kMaxRssGrowth = 0.01;
constexpr double kMaxP99Ratio = 1.10;
constexpr int kWarmupFrames = 30;  // shader and driver warm-up, out of the first minute

double rss_mb() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0.0, resident = 0.0;
  statm >> pages >> resident;
  return resident * double(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// The malloc heap (glibc: berann-bench keeps freed memory in it, M_TRIM_THRESHOLD): its size
// and the part in use. A heap that grows while its use does not is fragmentation.
struct Heap {
  double size_mb = 0.0;
  double used_mb = 0.0;
};
Heap heap_now() {
  const struct mallinfo2 m = mallinfo2();
  constexpr double kMb = 1024.0 * 1024.0;
  return {double(m.arena + m.hblkhd) / kMb, double(m.uordblks + m.hblkhd) / kMb};
}

struct Minute {
  std::vector<double> frame_ms;
  double rss_mb = 0.0;
  Heap heap;
  TileStats tiles;  // at the end of the minute's last frame
};

// Where each lap (there and back once: two legs) ends, in seconds from the start of the drive. The
// lap's length along `route` (there_and_back's first 2k legs are the first part of the whole)
// scaled to the driven path, which the smoothing of the corners makes a little shorter, and looked
// up in the drive's truth.
std::vector<double> lap_ends_s(const Route& route, int legs, const sim::SimDrive& drive) {
  std::vector<double> ends;
  const LocalFrame frame(route.points.front());
  const double route_m = to_enu_polyline(sim::there_and_back(route, legs), frame).length_m();
  if (route_m <= 0.0 || drive.truth.empty()) return ends;
  const double t0 = drive.truth.front().t_s;
  for (int lap = 1; 2 * lap <= legs; ++lap) {
    const double s = to_enu_polyline(sim::there_and_back(route, 2 * lap), frame).length_m() *
                     drive.length_m / route_m;
    const auto row = std::lower_bound(drive.truth.begin(), drive.truth.end(), s,
                                      [](const sim::TruthRow& r, double at) { return r.s_m < at; });
    if (row == drive.truth.end()) break;
    ends.push_back(row->t_s - t0);
  }
  return ends;
}

struct LapEnd {
  double t_s = 0.0;
  double rss_mb = 0.0;
  Heap heap;
  TileStats tiles;
};

}  // namespace

int bench_soak(const BenchContext& context) {
  const double drive_s = context.quick ? 180.0 : 3600.0;
  const int fixed_warmup_min = context.quick ? 1 : 5;  // the warm-up before the first lap's rule
  const std::string work = context.out_dir + "/soak_work";
  auto fail = [](const std::string& what) {
    std::fprintf(stderr, "soak: %s\n", what.c_str());
    return 1;
  };
  auto setup = frame_loop_setup(work, false);
  if (!setup) return fail(setup.error().message);
  const ViewCity* city = &setup->city;

  // The drive: enough legs for the hour at the route's mean speed (about 9 m/s with its
  // curves and the turns at each end), cut at drive_s.
  const ViewDrive& leg = city->drives.front();
  const int legs = int(std::ceil(drive_s * 12.0 / leg.length_m)) + 1;
  sim::SimConfig config;
  config.multipath_per_min = 1.0;
  auto drive = sim::synthesize_drive(sim::there_and_back(leg.route, legs), config);
  if (!drive) return fail(drive.error().message);
  if (drive->duration_s < drive_s)
    return fail("the drive is " + fmt(drive->duration_s, 0) + " s, shorter than the soak");
  const std::size_t minute_count = std::size_t(std::ceil(drive_s / 60.0));

  // The warm-up (the header): the later of the fixed minutes and the end of the first lap.
  std::vector<LapEnd> laps;
  for (double t : lap_ends_s(leg.route, legs, *drive)) laps.push_back({t, 0.0, {}, {}});
  const double first_lap_s = laps.empty() ? 0.0 : laps.front().t_s;
  const int lap_warmup_min = int(std::ceil(first_lap_s / 60.0));
  // A warm-up that leaves no whole minute after it judges nothing.
  const bool lap_in_drive = !laps.empty() && std::size_t(lap_warmup_min) < minute_count;
  const int warmup_min =
      lap_in_drive ? std::max(fixed_warmup_min, lap_warmup_min) : fixed_warmup_min;

  ViewOptions o = setup->options;
  // At most 640x360: what the soak watches is the loop (memory, counters, the frame time's
  // drift), not the fill rate, and an hour of frames must fit in minutes on llvmpipe.
  o.size = {std::min(context.width, 640), std::min(context.height, 360)};
  o.measure_gpu_time = true;  // glFinish: the frame's wall time includes the GPU
  auto loop = start_frame_loop(*setup, o, *drive);
  if (!loop) return fail(loop.error().message);
  NavigationView* view = loop->view.get();
  PoseSession& session = *loop->session;

  const double t0 = drive->truth.front().t_s;
  DriveFeed feed(*drive, session);
  std::uint64_t frames_failed = 0, multipath_fed = 0;
  std::vector<Minute> minutes(minute_count);
  for (Minute& m : minutes) m.frame_ms.reserve(std::size_t(60.0 / kFrameS) + 2);  // not in the loop
  ViewFaultCounts faults;
  TileStats tiles;
  double rss_last = 0.0;
  Heap heap_last;
  // As berann-nav: the heap trimmed where it has grown (heap_trim.hpp), timed with the frame,
  // on the drive's clock (in the car berann-nav's steady clock is the drive's: an hour of
  // driving looks at the heap six times however fast the soak runs it).
  HeapTrimmer heap_trimmer;
  const auto wall0 = Clock::now();
  int frame = 0;
  std::size_t next_lap = 0;
  std::printf("  %.0f min of driving (%d legs of %.0f m) at %.0fx, %dx%d, frames of %.2f s\n",
              drive_s / 60.0, legs, leg.length_m, kSpeedup, o.size.x, o.size.y, kFrameS);
  // What the frames start from: the city is baked and the drive synthesised in this process,
  // and the heap keeps what they freed (keep_freed_heap_for_frames): the frames fill that
  // before the RSS has to grow, so the heap in use shows what the RSS cannot.
  const Heap heap_start = heap_now();
  const double rss_start = rss_mb();
  std::printf(
      "  before the first frame (the city baked and loaded): RSS %.1f MB, heap %.1f MB, in use "
      "%.1f MB\n",
      rss_start, heap_start.size_mb, heap_start.used_mb);
  if (lap_in_drive)
    std::printf(
        "  warm-up: %d min, the later of %d min and the end of the first lap (there and back "
        "once: %.1f min of driving; the tile cache's first fill)\n",
        warmup_min, fixed_warmup_min, first_lap_s / 60.0);
  else
    std::printf(
        "  warm-up: the fixed %d min (the first lap, the tile cache's first fill, ends at %.1f "
        "min of driving, not within the drive: no steady state to judge)\n",
        warmup_min, first_lap_s / 60.0);
  for (double t = 0.0; t < drive_s; t += kFrameS, ++frame) {
    const double now = t0 + t;
    feed.feed_until(now);  // what arrived since the last frame
    while (multipath_fed < drive->multipath_utc_s.size() &&
           drive->multipath_utc_s[multipath_fed] <= now)
      ++multipath_fed;
    const auto f0 = Clock::now();
    view->set_pose(session.advance_to(now));
    view->set_utc_time(now);
    Result<ViewFrameStats> stats = view->render_frame(now);
    if (stats.ok()) {
      faults = stats->faults;
      tiles = stats->tiles;
      if (!view->present().ok()) ++frames_failed;
    } else {
      ++frames_failed;
    }
    heap_trimmer.after_frame(t);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - f0).count();
    Minute& m = minutes[std::size_t(t / 60.0)];
    if (frame >= kWarmupFrames) m.frame_ms.push_back(ms);
    // Where the resident set steps up (by 1 MB in a frame): the heap's growth and its use then
    // tell fragmentation from what is kept.
    m.rss_mb = rss_mb();
    m.heap = heap_now();
    m.tiles = tiles;
    if (next_lap < laps.size() && t >= laps[next_lap].t_s) {
      LapEnd& lap = laps[next_lap++];
      lap.rss_mb = m.rss_mb;
      lap.heap = m.heap;
      lap.tiles = tiles;
    }
    if (frame > 0 && m.rss_mb - rss_last >= 1.0)
      std::printf(
          "  minute %.0f (frame %d, %.0f ms): RSS %+.1f MB, heap %+.1f MB, in use %+.1f MB\n",
          std::floor(t / 60.0) + 1.0, frame, ms, m.rss_mb - rss_last,
          m.heap.size_mb - heap_last.size_mb, m.heap.used_mb - heap_last.used_mb);
    rss_last = m.rss_mb;
    heap_last = m.heap;
  }
  session.finish_nmea(t0 + drive_s);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();

  CsvTable table({"minute", "frames", "median_ms", "p99_ms", "max_ms", "rss_mb", "heap_mb",
                  "heap_used_mb", "tiles_resident", "tiles_decoded"});
  for (std::size_t i = 0; i < minutes.size(); ++i) {
    const Minute& m = minutes[i];
    if (m.frame_ms.empty()) continue;
    table.add_row({std::to_string(i + 1), std::to_string(m.frame_ms.size()),
                   fmt(median(m.frame_ms)), fmt(percentile(m.frame_ms, 99.0)),
                   fmt(percentile(m.frame_ms, 100.0)), fmt(m.rss_mb, 2), fmt(m.heap.size_mb, 2),
                   fmt(m.heap.used_mb, 2), std::to_string(m.tiles.resident),
                   std::to_string(m.tiles.decoded)});
  }
  const std::string csv = context.out_dir + "/soak.csv";
  if (!table.write(csv)) return 1;
  CsvTable lap_table(
      {"lap", "end_min", "rss_mb", "heap_mb", "heap_used_mb", "tiles_resident", "tiles_decoded"});
  for (std::size_t i = 0; i < next_lap; ++i)
    lap_table.add_row({std::to_string(i + 1), fmt(laps[i].t_s / 60.0, 2), fmt(laps[i].rss_mb, 2),
                       fmt(laps[i].heap.size_mb, 2), fmt(laps[i].heap.used_mb, 2),
                       std::to_string(laps[i].tiles.resident),
                       std::to_string(laps[i].tiles.decoded)});
  if (!lap_table.write(context.out_dir + "/soak_laps.csv")) return 1;
  run_gnuplot(
      "set datafile separator ','\n"
      "set multiplot layout 2,1 title 'Soak: " +
          fmt(drive_s / 60.0, 0) +
          " min of simulated driving at 20x through NavigationView (default city, " +
          std::to_string(o.size.x) + "x" + std::to_string(o.size.y) +
          ")'\n"
          "set grid\nset key top left\nset xlabel 'simulated minute'\n"
          "set arrow from " +
          std::to_string(warmup_min) + ", graph 0 to " + std::to_string(warmup_min) +
          ", graph 1 nohead dt 2\nset label 'warm-up end' at " + std::to_string(warmup_min) +
          ", graph 0.06 offset 0.5,0\n"
          "set ylabel 'memory (MB)'\n"
          "plot '" +
          csv +
          "' using 1:6 skip 1 with linespoints lw 2 title 'RSS at the end of the minute', '' "
          "using 1:7 skip 1 with lines title 'malloc heap', '' using 1:8 skip 1 with lines title "
          "'heap in use'\n"
          "set ylabel 'frame time (ms)'\nset yrange [0:*]\n"
          "plot '' using 1:4 skip 1 with linespoints lw 2 title 'p99', '' using 1:3 skip 1 with "
          "linespoints lw 2 title 'median', '' using 1:5 skip 1 with points title 'max'\n"
          "unset multiplot\n",
      context.out_dir + "/soak.png");

  // The checks.
  const Minute& first = minutes.front();
  const Minute& last = minutes.back();
  // The RSS at the end of minute `after` and its most in the minutes after it.
  struct Growth {
    double warm_mb = 0.0, max_mb = 0.0, growth = 0.0;
  };
  auto growth_after = [&](int after) {
    Growth g;
    g.warm_mb = g.max_mb = minutes[std::size_t(after - 1)].rss_mb;
    for (std::size_t i = std::size_t(after); i < minutes.size(); ++i)
      g.max_mb = std::max(g.max_mb, minutes[i].rss_mb);
    g.growth = g.max_mb / g.warm_mb - 1.0;
    return g;
  };
  const Growth rss = growth_after(warmup_min);
  const double growth = rss.growth;
  const double p99_first = percentile(first.frame_ms, 99.0);
  const double p99_last = percentile(last.frame_ms, 99.0);
  const PoseSessionCounts& c = session.counts();
  const PoseFilterCounts& fc = session.filter().counts();
  const bool sentences_ok =
      c.nmea.parsed == feed.sentences_fed && c.nmea.sentences() == feed.sentences_fed;
  const bool fixes_ok = c.fixes == feed.epochs_fed && c.fixes_invalid == 0;
  const bool can_ok =
      c.can_frames == feed.can_fed && session.codec()->counts().frames_used == feed.can_fed;
  const bool faults_ok = frames_failed == 0 && faults.non_finite == 0 && faults.clock_back == 0 &&
                         faults.clock_jumps == 0 && faults.present_failed == 0;
  const bool gated_ok =
      fc.absurd == 0 && fc.out_of_order == 0 && fc.fixes_gated >= multipath_fed / 2;
  auto verdict = [](bool ok) { return ok ? "[met]" : "[missed]"; };
  std::printf("  %d frames in %.0f s wall (%.1f fps; %.1fx real time)\n", frame, wall_s,
              frame / wall_s, drive_s / wall_s);
  const HeapTrimCounts& trims = heap_trimmer.counts();
  std::printf(
      "  heap trimmed %llu times (looked at every %.0f s of driving), %.2f ms each, at most %.2f "
      "ms\n",
      (unsigned long long)trims.trims, HeapTrimmer::kDefaultIntervalS,
      trims.trims ? trims.total_ms / double(trims.trims) : 0.0, trims.max_ms);
  std::vector<double> all_ms;
  for (const Minute& m : minutes) all_ms.insert(all_ms.end(), m.frame_ms.begin(), m.frame_ms.end());
  std::printf("  frame time over the drive: median %.2f ms, p99 %.2f ms\n", median(all_ms),
              percentile(all_ms, 99.0));
  // The tile cache's fill, the cross-check of the warm-up: the last minute in which a tile was
  // decoded (with none evicted or failed, every decode is a tile's first).
  int last_read_min = 0;
  for (std::size_t i = 0; i < minutes.size(); ++i)
    if (minutes[i].tiles.decoded > (i > 0 ? minutes[i - 1].tiles.decoded : 0))
      last_read_min = int(i) + 1;
  std::printf(
      "  tiles: %zu of %zu resident at the end, %zu decoded (evicted %zu, failed %zu); the last "
      "read in minute %d\n",
      tiles.resident, tiles.tiles, tiles.decoded, tiles.evicted, tiles.failed, last_read_min);
  for (std::size_t i = 0; i < next_lap; ++i)
    std::printf(
        "  lap %zu ends in minute %.1f: RSS %.1f MB (%+.1f MB on %s), heap %.1f MB, in use %.1f "
        "MB (%+.1f MB), tiles resident %zu\n",
        i + 1, laps[i].t_s / 60.0, laps[i].rss_mb,
        laps[i].rss_mb - (i > 0 ? laps[i - 1].rss_mb : rss_start),
        i > 0 ? "the lap before" : "the first frame", laps[i].heap.size_mb, laps[i].heap.used_mb,
        laps[i].heap.used_mb - (i > 0 ? laps[i - 1].heap.used_mb : heap_start.used_mb),
        laps[i].tiles.resident);
  if (warmup_min != fixed_warmup_min) {
    const Growth fixed = growth_after(fixed_warmup_min);
    std::printf(
        "  (after the fixed %d min: RSS %.1f MB, at most %.1f MB later: growth %+.2f %%, not the "
        "check: the first lap is not over)\n",
        fixed_warmup_min, fixed.warm_mb, fixed.max_mb, 100.0 * fixed.growth);
  }
  std::printf(
      "  RSS %.1f MB after minute %d (the warm-up), at most %.1f MB later: growth %+.2f %% (< 1 "
      "%%) %s\n",
      rss.warm_mb, warmup_min, rss.max_mb, 100.0 * growth, verdict(growth < kMaxRssGrowth));
  std::printf("  p99 frame time: first minute %.2f ms, last %.2f ms: x%.3f (<= 1.10) %s\n",
              p99_first, p99_last, p99_last / p99_first,
              verdict(p99_last <= kMaxP99Ratio * p99_first));
  std::printf("  sentences fed %llu = parsed %llu (bad %llu) %s\n",
              (unsigned long long)feed.sentences_fed, (unsigned long long)c.nmea.parsed,
              (unsigned long long)(c.nmea.sentences() - c.nmea.parsed), verdict(sentences_ok));
  std::printf("  GNSS epochs fed %llu = fixes %llu (invalid %llu) %s\n",
              (unsigned long long)feed.epochs_fed, (unsigned long long)c.fixes,
              (unsigned long long)c.fixes_invalid, verdict(fixes_ok));
  std::printf(
      "  fixes used %llu, gated %llu (multipath epochs fed %llu), duplicate %llu, out of "
      "order %llu, absurd %llu %s\n",
      (unsigned long long)fc.fixes_used, (unsigned long long)fc.fixes_gated,
      (unsigned long long)multipath_fed, (unsigned long long)fc.fixes_duplicate,
      (unsigned long long)fc.out_of_order, (unsigned long long)fc.absurd, verdict(gated_ok));
  std::printf("  CAN frames fed %llu = counted %llu = decoded %llu (error frames %llu) %s\n",
              (unsigned long long)feed.can_fed, (unsigned long long)c.can_frames,
              (unsigned long long)session.codec()->counts().frames_used,
              (unsigned long long)c.can_error_frames, verdict(can_ok));
  std::printf(
      "  frames failed %llu, view inputs refused %llu, clock back/jumps %llu/%llu, "
      "present failed %llu %s\n",
      (unsigned long long)frames_failed, (unsigned long long)faults.non_finite,
      (unsigned long long)faults.clock_back, (unsigned long long)faults.clock_jumps,
      (unsigned long long)faults.present_failed, verdict(faults_ok));
  std::error_code ec;
  std::filesystem::remove_all(work, ec);
  const bool ok = growth < kMaxRssGrowth && p99_last <= kMaxP99Ratio * p99_first && sentences_ok &&
                  fixes_ok && can_ok && faults_ok && gated_ok;
  return ok ? 0 : 1;
}

}  // namespace berann::bench
