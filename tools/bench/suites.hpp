// The benchmark suites of berann-bench: one declaration list. Each suite is a function
// `int bench_<name>(const BenchContext&)` in its own bench_<name>.cpp that writes
// out/bench/<name>*.csv and a gnuplot chart beside it.
#pragma once

#include "bench_output.hpp"

//  X(name, what it measures)
#define BERANN_BENCH_SUITES(X)                                                             \
  X(render, "plain vs bent frame time; LUT resolution vs deformation error vs frame time") \
  X(pose,                                                                                  \
    "pose error vs GNSS noise and outage length: GNSS fix, EKF, EKF + route; CPU per "     \
    "update")                                                                              \
  BERANN_BENCH_VIEW_SUITE(X)

// The view, soak, labels, carto, pacing, scale and bake suites bake their scenes in-process: only
// where berann_bake is built.
#ifdef BERANN_BENCH_WITH_VIEW
#define BERANN_BENCH_VIEW_SUITE(X)                                                               \
  X(view, "panorama vs plain perspective on real drives: route visible, sky; view cost; policy") \
  X(soak, "one hour of simulated driving at 20x through the frame loop: RSS, p99 per minute")    \
  X(labels, "street label placement error (px) vs CPU time (Monaco 2016); labels' frame share")  \
  X(carto, "the cartographic frame feature by feature vs bare; LoA blend width vs popping")      \
  X(pacing, "phone profile: frames drawn per minute parked vs driving (frames skipped)")         \
  X(scale, "start-up, peak RSS and frame time against pack size; the tile-streaming hitch")      \
  X(bake,                                                                                        \
    "berann-bake time and peak RSS against input size: one core, all cores, 4 tile jobs, by jobs")
#else
#define BERANN_BENCH_VIEW_SUITE(X)
#endif

namespace berann::bench {
#define BERANN_X(name, text) int bench_##name(const BenchContext& context);
BERANN_BENCH_SUITES(BERANN_X)
#undef BERANN_X
}  // namespace berann::bench
