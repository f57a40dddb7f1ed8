#include "bake/cells/cell_batches.hpp"

#include <malloc.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <tuple>

#include <berann/core/file_io.hpp>
#include "bake/parallel.hpp"

namespace berann::bake {

namespace {

// The heap in use (MiB): what malloc handed out and has not had back (glibc's main arena and
// its mmapped blocks). Unlike the resident size it grows with a batch's meshes even where
// they reuse pages an earlier step freed.
double heap_in_use_mb() {
  const struct mallinfo2 m = mallinfo2();
  return double(m.uordblks + m.hblkhd) / (1024.0 * 1024.0);
}

struct BatchOut {
  std::vector<std::tuple<std::string, int, int>> keys;  // per entry: layer, ix, iy
  PackTiles tiles;
  std::vector<std::pair<std::uint32_t, float>> areas;  // what its meshing measured
  ImportReport report;
  TessellationStats tessellation;
  double held_mb = 0.0;  // resident memory above the base while its meshes were held
};

// The cells [first, end) of `grid` meshed and their tiles written into in.out_dir.
Result<BatchOut> mesh_batch(const BakeInputs& in, const CityModel& model,
                            const SceneBuildOptions& options, const BakedScene& table,
                            const CellGrid& grid, std::size_t first, std::size_t end,
                            PackOptions pack, double base_mb) {
  const double heap_before = heap_in_use_mb();
  SceneBuildOptions o = options;
  // A tile job's batch: the job's cells of the range.
  o.owns = [&grid, first, end, job = options.owns](int ix, int iy) {
    const std::size_t i = grid.index_of(ix, iy);
    return i >= first && i < end && (!job || job(ix, iy));
  };
  o.count_features = false;
  o.meshes_only = true;  // the table is built: rows only for what the batch meshes
  o.progress = nullptr;
  BatchOut out;
  auto scene = build_scene(model, o, out.report);
  if (!scene.ok()) return scene.error();
    // What its meshes hold: the heap's growth (on the main thread, where the probe runs, it is
    // the whole of it, even where the meshes reuse pages an earlier step freed), else the
    // resident size's. Under AddressSanitizer neither is the bake's own (its allocator keeps
    // freed blocks in quarantine): nothing is measured, and the batches are four a thread.
#if defined(__SANITIZE_ADDRESS__)
  (void)heap_before;
  (void)base_mb;
  out.held_mb = 0.0;
#else
  const double heap = heap_in_use_mb() - heap_before;
  out.held_mb = std::max(0.0, heap > 0.0 ? heap : resident_mb() - base_mb);
#endif
  if (in.renumber) {
    if (Status s = in.renumber(*scene, table); !s.ok()) return s.error();
  }
  auto tiles = write_scene_tiles(*scene, in.out_dir, pack);
  if (!tiles.ok()) return tiles.error();
  out.tiles = std::move(tiles).value();
  for (const BakedTile& t : scene->tiles) out.keys.emplace_back(t.layer, t.ix, t.iy);
  for (std::size_t i = 1; i < scene->features.size(); ++i)
    if (scene->features[i].area_m2 != 0.0f)
      out.areas.emplace_back(static_cast<std::uint32_t>(i), scene->features[i].area_m2);
  out.tessellation = scene->tessellation;
  return out;
}

}  // namespace

Result<PackTiles> mesh_in_batches(const BakeInputs& in, const CityModel& model,
                                  const SceneBuildOptions& options, BakedScene& table,
                                  ImportReport& report, BakeResult& result,
                                  const PackOptions& pack) {
  CellGrid grid = weigh_cells(table, in.tile_size_m);
  if (options.owns) {
    // A tile job's batches: the cells of other jobs weigh nothing (and mesh nothing).
    double sum = 0.0;
    for (std::size_t c = 0; c < grid.cells(); ++c) {
      const double w = grid.weight(c, c + 1);
      const int ix = grid.ix0 + int(c % std::size_t(grid.columns));
      const int iy = grid.iy0 + int(c / std::size_t(grid.columns));
      grid.prefix[c] = sum;
      if (options.owns(ix, iy)) sum += w;
    }
    grid.prefix.back() = sum;
  }
  const double total = grid.prefix.back();
  const int threads = bake_threads(in.threads);
  result.base_mb = resident_mb();
  const double budget = in.memory_budget_mb;
  if (in.batch_weight <= 0.0 && result.base_mb > 0.0 && result.base_mb >= 0.9 * budget) {
    char text[384];
    std::snprintf(text, sizeof text,
                  "memory budget %.0f MiB: the import and the feature table alone take %.0f MiB "
                  "(the bake holds all its corridor reaches; give --memory-mb more, a narrower "
                  "--corridor-m, or split the bake into tile jobs with berann-bake plan, each "
                  "holding its cells)",
                  budget, result.base_mb);
    return Error{text};
  }
  // Batches [starts[k], starts[k + 1]) of about `weight` each; the first, small, measures
  // what a unit of weight holds.
  auto cut = [&](std::size_t from, double weight) {
    std::vector<std::size_t> starts;
    for (std::size_t c = from; c < grid.cells();) {
      starts.push_back(c);
      std::size_t e = c + 1;
      // (A job's batch takes in the other jobs' cells, which weigh nothing, up to its own.)
      while (e < grid.cells() && (grid.weight(c, e) == 0.0 || grid.weight(c, e + 1) <= weight)) ++e;
      c = e;
    }
    starts.push_back(grid.cells());
    return starts;
  };
  std::vector<std::size_t> starts;
  std::vector<Result<BatchOut>> outs;
  if (in.batch_weight > 0.0) {
    starts = cut(0, in.batch_weight);
  } else {
    std::vector<std::size_t> first = cut(0, total / 32.0);
    auto probe = mesh_batch(in, model, options, table, grid, 0, first[1], pack, result.base_mb);
    if (!probe.ok()) return probe.error();
    const double per_weight = std::max(probe->held_mb, 1.0) / grid.weight(0, first[1]);
    const double room = 0.85 * budget - result.base_mb;
    // The heaviest cell alone must fit.
    std::size_t heaviest = 0;
    for (std::size_t c = 0; c < grid.cells(); ++c)
      if (grid.weight(c, c + 1) > grid.weight(heaviest, heaviest + 1)) heaviest = c;
    if (per_weight * grid.weight(heaviest, heaviest + 1) > room) {
      char text[320];
      std::snprintf(text, sizeof text,
                    "memory budget %.0f MiB: cell %d,%d (%.0f features) needs about %.0f MiB, "
                    "the import leaves %.0f MiB; give --memory-mb more, or smaller tiles "
                    "(--tile-m)",
                    budget, grid.ix0 + int(heaviest % std::size_t(grid.columns)),
                    grid.iy0 + int(heaviest / std::size_t(grid.columns)),
                    grid.weight(heaviest, heaviest + 1) - 1.0,
                    per_weight * grid.weight(heaviest, heaviest + 1), std::max(room, 0.0));
      return Error{text};
    }
    // Batches that fit the budget, threads of them at once; on several threads at least four
    // a thread, so that no thread waits long for the last one.
    double weight = room / per_weight / threads;
    if (threads > 1)
      weight = std::min(weight, grid.weight(first[1], grid.cells()) / (4.0 * threads));
    starts = cut(first[1], std::max(1.0, weight));
    outs.push_back(std::move(probe));
  }
  const std::size_t probed = outs.size();
  const std::size_t batches = starts.size() - 1;
  outs.resize(probed + batches, Error{"not meshed"});
  if (in.progress) in.progress("tiles", 0.0);
  if (Status s = make_directories(in.out_dir + "/tiles"); !s.ok()) return s.error();
  parallel_for(batches, threads, [&](std::size_t k) {
    PackOptions one = pack;
    one.threads = 1;  // the batches themselves are the threads
    outs[probed + k] =
        mesh_batch(in, model, options, table, grid, starts[k], starts[k + 1], one, result.base_mb);
  });
  if (in.progress) in.progress("tiles", 1.0);
  result.batches = outs.size();
  // The tiles in the single bake's order (layer, ix, iy), the areas into the table.
  std::map<std::tuple<std::string, int, int>, std::pair<const BatchOut*, std::size_t>> order;
  for (const Result<BatchOut>& o : outs) {
    if (!o.ok()) return o.error();
    for (std::size_t i = 0; i < o->keys.size(); ++i) order.try_emplace(o->keys[i], &*o, i);
    for (const auto& [id, area] : o->areas) table.features[id].area_m2 = area;
    report.merge(o->report);
    table.tessellation.merge(o->tessellation);
  }
  PackTiles all;
  for (const auto& [key, at] : order) {
    const PackTiles& t = at.first->tiles;
    all.entries.push_back(t.entries[at.second]);
    all.cells.emplace_back(std::get<1>(key), std::get<2>(key));
  }
  for (const Result<BatchOut>& o : outs) {
    const PackSummary& s = o->tiles.summary;
    all.summary.tiles += s.tiles;
    all.summary.vertices += s.vertices;
    all.summary.triangles += s.triangles;
    all.summary.tile_bytes += s.tile_bytes;
    all.summary.raw_bytes += s.raw_bytes;
  }
  return all;
}

std::size_t CellGrid::index_of(int ix, int iy) const {
  const int cx = std::clamp(ix, ix0, ix0 + columns - 1);
  const int cy = std::clamp(iy, iy0, iy0 + rows - 1);
  return std::size_t(cy - iy0) * std::size_t(columns) + std::size_t(cx - ix0);
}

void CellWeights::add(const SceneFeature& f) {
  // The ground and the terrain, one feature over every cell, weigh in the cells' one.
  if (f.feature_class == FeatureClass::terrain || f.feature_class == FeatureClass::ground) return;
  const int ix = static_cast<int>(std::floor(double(f.centroid_enu.x) / tile_m_));
  const int iy = static_cast<int>(std::floor(double(f.centroid_enu.y) / tile_m_));
  if (weight_.empty()) x0_ = x1_ = ix, y0_ = y1_ = iy;
  x0_ = std::min(x0_, ix), x1_ = std::max(x1_, ix), y0_ = std::min(y0_, iy),
  y1_ = std::max(y1_, iy);
  ++weight_[{iy, ix}];
}

CellGrid CellWeights::grid() const {
  CellGrid grid;
  grid.tile_m = tile_m_;
  grid.ix0 = x0_, grid.iy0 = y0_, grid.columns = x1_ - x0_ + 1, grid.rows = y1_ - y0_ + 1;
  grid.prefix.assign(grid.cells() + 1, 0.0);
  for (std::size_t c = 0; c < grid.cells(); ++c) {
    const int ix = x0_ + int(c % std::size_t(grid.columns));
    const int iy = y0_ + int(c / std::size_t(grid.columns));
    const auto it = weight_.find({iy, ix});
    grid.prefix[c + 1] = grid.prefix[c] + 1.0 + (it == weight_.end() ? 0.0 : double(it->second));
  }
  return grid;
}

CellGrid weigh_cells(const BakedScene& table, double tile_m) {
  CellWeights weights(tile_m);
  for (std::size_t i = 1; i < table.features.size(); ++i) weights.add(table.features[i]);
  return weights.grid();
}

double resident_mb() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0.0, resident = 0.0;
  if (!(statm >> pages >> resident)) return 0.0;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

void return_freed_memory() {
  malloc_trim(0);
}

double peak_resident_mb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.starts_with("VmHWM:")) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;
  return 0.0;
}

}  // namespace berann::bake
