#include <berann/view/tile_streamer.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <thread>
#include <tuple>
#include <utility>

#include <berann/core/log.hpp>
#include <berann/core/result.hpp>
#include <berann/scene/height_field.hpp>
#include <berann/scene/scene_pack.hpp>

namespace berann {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
constexpr double kMiB = 1024.0 * 1024.0;
// A tile dropped from the CPU cache while still wanted (the budget is short) waits this many
// frames before it is queued again, so the worker does not decode it over and over.
constexpr std::uint64_t kStarvedFrames = 30;
constexpr double kHeightMarginM = TileStreamer::kHeightMarginM;

std::size_t mesh_bytes(const Mesh& m) {
  return m.vertices.size() * sizeof(MeshVertex) + m.indices.size() * sizeof(std::uint32_t);
}

// A decoded tile and what the view takes from it besides the mesh.
struct DecodedTile {
  Mesh mesh;
  HeightField terrain, streets;                               // base tiles only
  std::vector<std::pair<std::uint32_t, float>> feature_base;  // (id, lowest z)
  std::size_t file_bytes = 0;
  double read_ms = 0.0, decode_ms = 0.0;
};

// `cell_m`: the pack's tile size; the height fields cover the tile's own square (a street
// baked into it may run across the whole city).
Result<DecodedTile> decode_tile(const std::string& dir, const SceneTile& tile,
                                std::size_t feature_count, double cell_m) {
  auto read = read_scene_tile(dir, tile, feature_count);
  if (!read.ok()) return read.error();
  DecodedTile out;
  out.mesh = std::move(read->mesh);
  out.file_bytes = read->file_bytes;
  out.read_ms = read->read_ms;
  out.decode_ms = read->decode_ms;
  const auto t0 = Clock::now();
  if (is_base_layer(tile.layer)) {
    const glm::dvec3 o = out.mesh.origin_enu;
    const Aabb square{o - glm::dvec3(kHeightMarginM), o + glm::dvec3(cell_m + kHeightMarginM)};
    out.terrain = HeightField::from_meshes({&out.mesh}, FeatureClass::terrain, 20.0, &square);
    out.streets = HeightField::from_meshes({&out.mesh}, FeatureClass::street, 5.0, &square);
  }
  // The far ground's copies of the base features (their drape on the coarser terrain) leave
  // the features' bases to the fine tiles.
  std::vector<std::pair<std::uint32_t, float>>& base = out.feature_base;
  for (const MeshVertex& v : out.mesh.vertices) {
    if (tile.layer == kFarBaseLayer) break;
    const float z = float(out.mesh.origin_enu.z + double(v.position.z));
    if (base.empty() || base.back().first != v.feature_id)
      base.emplace_back(v.feature_id, z);
    else
      base.back().second = std::min(base.back().second, z);
  }
  out.decode_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return out;
}

// The fine base tile and the LoA tiles of each cell within `radius_m` of `at`, nearest cell
// first; within a cell the base, then `loa`, then the others (the stylization zones may want a
// near cell at more than one LoA: G0 and G1 where their zones meet).
std::vector<std::size_t> near_tiles(const TileCells& cells, glm::dvec2 at, double radius_m,
                                    std::size_t loa) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> ranked;  // distance, rank, tile
  for (const TileCell& cell : cells.cells()) {
    if (cell.bounds_enu.empty()) continue;
    const double d = ground_distance_m(at, cell.bounds_enu);
    if (!(d <= radius_m)) continue;
    if (cell.base >= 0) ranked.emplace_back(d, 0, std::size_t(cell.base));
    for (std::size_t k = 0; k < cell.loa_tiles.size(); ++k)
      if (cell.loa_tiles[k] >= 0)
        ranked.emplace_back(d, k == loa ? 1 : k + 2, std::size_t(cell.loa_tiles[k]));
  }
  std::sort(ranked.begin(), ranked.end());
  std::vector<std::size_t> out;
  for (const auto& [d, rank, t] : ranked) out.push_back(t);
  return out;
}

// queued: in the worker's queue or in its hands.
enum class TileState : std::uint8_t { absent, queued, decoded, resident, failed };

struct TileSlot {
  TileState state = TileState::absent;
  int failures = 0;
  std::uint64_t last_wanted = 0;  // frame number
  std::uint64_t hold_until = 0;   // starved: not queued before this frame
  double priority_m = 0.0;        // this frame's, where wanted
  std::size_t sink_slot = kNone;
  std::size_t bytes = 0;                 // GPU bytes, once decoded
  std::unique_ptr<DecodedTile> decoded;  // decoded, waiting for its upload
  HeightField terrain, streets;          // kept while resident (base tiles)
};

}  // namespace

struct PrefetchedTiles::Impl {
  std::vector<std::pair<std::size_t, DecodedTile>> tiles;
};

PrefetchedTiles::PrefetchedTiles() = default;
PrefetchedTiles::~PrefetchedTiles() = default;
PrefetchedTiles::PrefetchedTiles(PrefetchedTiles&&) noexcept = default;
PrefetchedTiles& PrefetchedTiles::operator=(PrefetchedTiles&&) noexcept = default;
std::size_t PrefetchedTiles::size() const {
  return impl_ ? impl_->tiles.size() : 0;
}

PrefetchedTiles prefetch_near_tiles(const std::string& dir, const Scene& scene, glm::dvec2 at_enu,
                                    double radius_m, const std::string& loa) {
  PrefetchedTiles out;
  out.impl_ = std::make_unique<PrefetchedTiles::Impl>();
  out.pack_tiles_ = scene.tiles.size();
  const std::size_t loa_at = std::size_t(std::max(loa_index(scene.loas, loa), 0));
  const TileCells cells(scene);
  for (const std::size_t t : near_tiles(cells, at_enu, radius_m, loa_at)) {
    Result<DecodedTile> r =
        decode_tile(dir, scene.tiles[t], scene.features.size(), cells.cell_size_m());
    if (r.ok()) out.impl_->tiles.emplace_back(t, std::move(r).value());
  }
  return out;
}

struct TileStreamer::Impl {
  std::string dir;
  const Scene& scene;
  TileStreamingOptions options;
  TileSink& sink;
  std::size_t near_loa;
  TileCells cells;
  TileChoice choice;
  std::vector<TileSlot> slots;
  std::vector<std::size_t> resident_base;  // base tiles with heights, for ground queries
  std::vector<float> feature_base;
  std::uint64_t frame = 0;
  bool warned_short = false;
  LoaChoice loa_choice;        // the options' or the default
  std::size_t slot_count = 0;  // the sink's slots handed out so far (the highest + 1)

  // The worker and what it shares with the render thread (under `mu`).
  std::mutex mu;
  std::condition_variable wake, idle;
  std::deque<std::size_t> pending;  // tile indices, nearest first
  std::size_t in_hand = kNone;
  std::vector<std::pair<std::size_t, Result<DecodedTile>>> done;
  bool stop = false;
  std::thread worker;

  Impl(std::string d, const Scene& s, TileStreamingOptions o, TileSink& k, std::size_t loa)
      : dir(std::move(d)),
        scene(s),
        options(std::move(o)),
        sink(k),
        near_loa(loa),
        cells(s),
        slots(s.tiles.size()),
        feature_base(s.features.size(), INFINITY),
        loa_choice(options.loa_choice) {
    if (!loa_choice) {
      loa_choice = [near = near_loa, from = options.coarse_from_m](const TileReach& reach,
                                                                   std::size_t n) {
        return default_loa_choice(reach, n, near, from);
      };
    }
    worker = std::thread([this] { work(); });
  }
  ~Impl() {
    {
      std::lock_guard lock(mu);
      stop = true;
    }
    wake.notify_all();
    worker.join();
  }

  void work() {
    std::unique_lock lock(mu);
    for (;;) {
      wake.wait(lock, [this] { return stop || !pending.empty(); });
      if (stop) return;
      const std::size_t tile = pending.front();
      pending.pop_front();
      in_hand = tile;
      lock.unlock();
      Result<DecodedTile> result =
          decode_tile(dir, scene.tiles[tile], scene.features.size(), cells.cell_size_m());
      lock.lock();
      done.emplace_back(tile, std::move(result));
      in_hand = kNone;
      idle.notify_all();
    }
  }

  // A finished read, from the worker or the render thread: decoded, or a failure retried
  // once and then given up.
  void accept(std::size_t tile, Result<DecodedTile> result, TileStats& stats) {
    TileSlot& s = slots[tile];
    if (!result.ok()) {
      if (++s.failures == 1) {
        ++stats.retried;
        s.state = TileState::absent;
        BERANN_LOG_WARN("tile streaming: %s; retrying once", result.error().message.c_str());
      } else {
        ++stats.failed;
        s.state = TileState::failed;
        BERANN_LOG_WARN("tile streaming: %s; drawn without it", result.error().message.c_str());
      }
      return;
    }
    ++stats.decoded;
    stats.bytes_read += result->file_bytes;
    stats.read_ms += result->read_ms;
    stats.decode_ms += result->decode_ms;
    s.decoded = std::make_unique<DecodedTile>(std::move(result).value());
    s.bytes = mesh_bytes(s.decoded->mesh);
    s.state = TileState::decoded;
    stats.cpu_bytes += s.bytes;
  }

  void collect(TileStats& stats) {
    std::vector<std::pair<std::size_t, Result<DecodedTile>>> finished;
    {
      std::lock_guard lock(mu);
      finished.swap(done);
    }
    for (auto& [tile, result] : finished) accept(tile, std::move(result), stats);
  }

  // Does `s` still need a read before the frame (near ones only unless `all`)?
  bool needs_read(const TileWant& w, bool all) const {
    const TileSlot& s = slots[w.tile];
    return (all || w.near) && s.state != TileState::resident && s.state != TileState::decoded &&
           s.state != TileState::failed && s.hold_until <= frame;
  }

  // Reads every tile of `wants` (near ones only unless `all`) not yet decoded before it
  // returns. The worker's queue becomes those tiles, nearest first, and the render thread
  // takes from it too: the near tiles of a start or a jump decode on two cores. The worker's
  // tile in hand is waited for; a tile that fails is read once more, here.
  void read_now(const std::vector<TileWant>& wants, bool all, TileStats& stats) {
    if (std::none_of(wants.begin(), wants.end(),
                     [&](const TileWant& w) { return needs_read(w, all); }))
      return;
    {
      std::unique_lock lock(mu);
      for (std::size_t t : pending)
        if (slots[t].state == TileState::queued) slots[t].state = TileState::absent;
      pending.clear();
      for (const TileWant& w : wants) {
        if (!needs_read(w, all) || slots[w.tile].state != TileState::absent) continue;
        slots[w.tile].state = TileState::queued;  // a queued one is the worker's, in hand
        pending.push_back(w.tile);
      }
      if (pending.size() > 1) wake.notify_one();
      while (!pending.empty()) {
        const std::size_t tile = pending.front();
        pending.pop_front();
        lock.unlock();
        Result<DecodedTile> result =
            decode_tile(dir, scene.tiles[tile], scene.features.size(), cells.cell_size_m());
        lock.lock();
        done.emplace_back(tile, std::move(result));
      }
      idle.wait(lock, [this] { return in_hand == kNone; });
    }
    collect(stats);
    for (const TileWant& w : wants)  // failed once: the second and last try
      if (needs_read(w, all) && slots[w.tile].state == TileState::absent)
        accept(w.tile,
               decode_tile(dir, scene.tiles[w.tile], scene.features.size(), cells.cell_size_m()),
               stats);
  }

  void drop(std::size_t tile, TileStats& stats) {
    TileSlot& s = slots[tile];
    if (s.state == TileState::resident) {
      sink.release(s.sink_slot);
      s.sink_slot = kNone;
      stats.gpu_bytes -= s.bytes;
      std::erase(resident_base, tile);
      s.terrain = HeightField{};
      s.streets = HeightField{};
    } else if (s.state == TileState::decoded) {
      stats.cpu_bytes -= s.bytes;
      s.decoded.reset();
    }
    s.state = TileState::absent;
    ++stats.evicted;
  }

  // Frees GPU room for `bytes` by evicting resident tiles this frame does not want (least
  // recently wanted first), then wanted ones farther than `priority_m` (farthest first).
  bool make_room(std::size_t bytes, double priority_m, TileStats& stats) {
    while (stats.gpu_bytes + bytes > options.gpu_budget_bytes) {
      std::size_t victim = kNone;
      for (std::size_t t = 0; t < slots.size(); ++t) {
        const TileSlot& s = slots[t];
        if (s.state != TileState::resident) continue;
        const bool unwanted = s.last_wanted != frame;
        if (!unwanted && s.priority_m <= priority_m) continue;
        if (victim == kNone) {
          victim = t;
          continue;
        }
        const TileSlot& v = slots[victim];
        const bool v_unwanted = v.last_wanted != frame;
        if (unwanted != v_unwanted
                ? unwanted
                : (unwanted ? s.last_wanted < v.last_wanted : s.priority_m > v.priority_m))
          victim = t;
      }
      if (victim == kNone) return false;
      drop(victim, stats);
    }
    return true;
  }

  void upload(std::size_t tile, TileStats& stats) {
    TileSlot& s = slots[tile];
    DecodedTile& d = *s.decoded;
    const SceneTile& entry = scene.tiles[tile];
    int loa = -1;
    for (std::size_t k = 0; k < scene.loas.size(); ++k)
      if (scene.loas[k].name == entry.layer) loa = int(k);
    // Resident, with its heights, before the sink sees it: the sink may ask for them (the
    // labels over its streets).
    if (!d.terrain.empty() || !d.streets.empty()) {
      s.terrain = std::move(d.terrain);
      s.streets = std::move(d.streets);
      resident_base.push_back(tile);
    }
    s.state = TileState::resident;
    s.sink_slot = sink.upload(tile, d.mesh, loa);
    slot_count = std::max(slot_count, s.sink_slot + 1);
    for (const auto& [id, z] : d.feature_base)
      if (id < feature_base.size() && z < feature_base[id]) feature_base[id] = z;
    s.decoded.reset();
    stats.cpu_bytes -= s.bytes;
    stats.gpu_bytes += s.bytes;
    ++stats.uploaded;
  }

  // Uploads the decoded tiles of `wants` nearest first within the budgets.
  void upload_wanted(const std::vector<TileWant>& wants, TileStats& stats) {
    std::size_t frame_bytes = 0;
    bool short_of_gpu = false;
    std::size_t near_need = 0;
    for (const TileWant& w : wants) {
      TileSlot& s = slots[w.tile];
      const SceneTile& entry = scene.tiles[w.tile];
      if (w.near) {
        near_need += s.bytes != 0 ? s.bytes
                                  : entry.vertices * sizeof(MeshVertex) +
                                        entry.triangles * 3 * sizeof(std::uint32_t);
      }
      if (s.state != TileState::decoded) continue;
      const bool free_pass = w.near || options.synchronous;
      if (short_of_gpu || (!free_pass && stats.uploaded > 0 &&
                           frame_bytes + s.bytes > options.upload_bytes_per_frame)) {
        stats.near_missing += w.near && short_of_gpu;
        continue;
      }
      if (!make_room(s.bytes, w.priority_m, stats)) {
        short_of_gpu = true;
        stats.near_missing += w.near;
        continue;
      }
      frame_bytes += s.bytes;
      upload(w.tile, stats);
    }
    if (stats.near_missing > 0 && !warned_short) {
      BERANN_LOG_WARN(
          "tile streaming: the GPU budget of %.1f MiB is too small for the tiles near the car "
          "(they need %.1f MiB); drawing the nearest first, %zu left out (raise "
          "TileStreamingOptions::gpu_budget_bytes, berann-nav --gpu-budget-mb)",
          options.gpu_budget_bytes / kMiB, near_need / kMiB, stats.near_missing);
      warned_short = true;
    }
  }

  // The CPU cache within its budget: unwanted decoded tiles first (least recently wanted),
  // then the farthest wanted, which then wait kStarvedFrames before being queued again.
  void trim_cpu(TileStats& stats) {
    while (stats.cpu_bytes > options.cpu_budget_bytes) {
      std::size_t victim = kNone;
      for (std::size_t t = 0; t < slots.size(); ++t) {
        const TileSlot& s = slots[t];
        if (s.state != TileState::decoded) continue;
        if (victim == kNone) {
          victim = t;
          continue;
        }
        const TileSlot& v = slots[victim];
        const bool a = s.last_wanted != frame, b = v.last_wanted != frame;
        if (a != b ? a : (a ? s.last_wanted < v.last_wanted : s.priority_m > v.priority_m))
          victim = t;
      }
      if (victim == kNone) return;
      if (slots[victim].last_wanted == frame) slots[victim].hold_until = frame + kStarvedFrames;
      drop(victim, stats);
    }
  }

  // The worker's queue: the wanted tiles not yet read, nearest first.
  void queue_wanted(TileStats& stats) {
    std::lock_guard lock(mu);
    for (std::size_t t : pending)
      if (slots[t].state == TileState::queued) slots[t].state = TileState::absent;
    pending.clear();
    for (const TileWant& w : choice.wants) {
      TileSlot& s = slots[w.tile];
      if (s.state != TileState::absent || s.hold_until > frame) continue;
      s.state = TileState::queued;
      pending.push_back(w.tile);
    }
    stats.queued = pending.size() + (in_hand != kNone);
    if (!pending.empty()) wake.notify_one();
  }

  // Every slot the sink has handed out is in the mask (the renderer draws slots past its end).
  void update_enabled(std::vector<std::uint8_t>& enabled) {
    enabled.assign(slot_count, 0);
    auto enable = [&](std::size_t tile) { enabled[slots[tile].sink_slot] = 1; };
    for (const TileWant& w : choice.wants) {
      if (slots[w.tile].state == TileState::resident) {
        enable(w.tile);
        continue;
      }
      // A placeholder: the cell's other base variant (fine or far), or another LoA of the
      // cell, that is resident.
      if (const int other = cells.other_base(w.tile); other >= 0) {
        if (slots[std::size_t(other)].state == TileState::resident) enable(std::size_t(other));
        continue;
      }
      if (is_base_layer(scene.tiles[w.tile].layer)) continue;
      for (const int t : cells.cells()[cells.cell_of(w.tile)].loa_tiles)
        if (t >= 0 && slots[std::size_t(t)].state == TileState::resident) {
          enable(std::size_t(t));
          break;
        }
    }
  }

  // The field of the resident base tile whose own square holds p (the bake splits the DEM
  // and the streets by tile: that field measured them there); else, p outside every resident
  // square, the covering fields: terrain the first, streets the highest. The fine tiles
  // first, the far ground's where no fine one answers.
  std::optional<double> height(const glm::dvec2& p, bool streets) const {
    for (const bool far : {false, true}) {
      const std::optional<double> h = height_of(p, streets, far);
      if (h) return h;
    }
    return std::nullopt;
  }
  std::optional<double> height_of(const glm::dvec2& p, bool streets, bool far) const {
    const double size = cells.cell_size_m();
    const auto variant = [&](std::size_t t) {
      return (scene.tiles[t].layer == kFarBaseLayer) == far;
    };
    for (const std::size_t t : resident_base) {
      const glm::dvec3& o = scene.tiles[t].mesh.origin_enu;
      if (!variant(t) || p.x < o.x || p.y < o.y || p.x >= o.x + size || p.y >= o.y + size) continue;
      const HeightField& f = streets ? slots[t].streets : slots[t].terrain;
      if (f.covers(p.x, p.y)) return f.height_at(p.x, p.y);
      break;
    }
    std::optional<double> best;
    for (const std::size_t t : resident_base) {
      if (!variant(t)) continue;
      const HeightField& f = streets ? slots[t].streets : slots[t].terrain;
      if (!f.covers(p.x, p.y)) continue;
      const double h = *f.height_at(p.x, p.y);
      if (!streets) return h;
      best = std::max(best.value_or(h), h);
    }
    return best;
  }
};

TileStreamer::TileStreamer(std::string pack_dir, const Scene& scene, TileStreamingOptions options,
                           TileSink& sink, std::size_t near_loa, PrefetchedTiles prefetched)
    : impl_(
          std::make_unique<Impl>(std::move(pack_dir), scene, std::move(options), sink, near_loa)) {
  stats_.tiles = scene.tiles.size();
  if (prefetched.size() == 0) return;
  if (prefetched.tiles_of() != scene.tiles.size()) {
    BERANN_LOG_WARN(
        "tile streaming: %zu prefetched tiles of a pack of %zu tiles, this one has "
        "%zu: not used",
        prefetched.size(), prefetched.tiles_of(), scene.tiles.size());
    return;
  }
  for (auto& [tile, decoded] : prefetched.impl_->tiles)
    impl_->accept(tile, std::move(decoded), stats_);
  stats_.prefetched = prefetched.size();
}

TileStreamer::~TileStreamer() = default;

void TileStreamer::update(const TileView& view) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  ++m.frame;
  stats_.uploaded = 0;
  stats_.near_missing = 0;
  choose_tiles(m.cells, view, m.options.choice, m.loa_choice, m.choice);
  for (const TileWant& w : m.choice.wants) {
    m.slots[w.tile].last_wanted = m.frame;
    m.slots[w.tile].priority_m = w.priority_m;
    // A resident base variant standing in for the wanted one is kept as if wanted.
    const int other = m.cells.other_base(w.tile);
    if (other >= 0 && m.slots[w.tile].state != TileState::resident &&
        m.slots[std::size_t(other)].state == TileState::resident) {
      m.slots[std::size_t(other)].last_wanted = m.frame;
      m.slots[std::size_t(other)].priority_m = w.priority_m;
    }
  }
  m.collect(stats_);
  m.read_now(m.choice.wants, m.options.synchronous, stats_);
  m.upload_wanted(m.choice.wants, stats_);
  m.trim_cpu(stats_);
  // The first frame draws on every core: the tiles it does not need wait for the second.
  if (m.frame > 1) m.queue_wanted(stats_);
  m.update_enabled(enabled_);
  stats_.wanted = m.choice.wants.size();
  stats_.resident = 0;
  for (const TileSlot& s : m.slots) stats_.resident += s.state == TileState::resident;
  stats_.update_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

const TileCells& TileStreamer::cells() const {
  return impl_->cells;
}

void TileStreamer::load_ground(const glm::dvec2& p) {
  Impl& m = *impl_;
  std::vector<TileWant> wants;
  for (const TileCell& cell : m.cells.cells()) {
    if (cell.base < 0 || cell.bounds_enu.empty()) continue;
    const double d = ground_distance_m(p, cell.bounds_enu);
    if (d > m.options.choice.near_radius_m) continue;
    TileSlot& s = m.slots[std::size_t(cell.base)];
    if (s.state == TileState::resident || s.state == TileState::failed) continue;
    s.last_wanted = m.frame;
    s.priority_m = d;
    wants.push_back({std::size_t(cell.base), d, true});
  }
  if (wants.empty()) return;
  std::sort(wants.begin(), wants.end(),
            [](const TileWant& a, const TileWant& b) { return a.priority_m < b.priority_m; });
  m.read_now(wants, true, stats_);
  m.upload_wanted(wants, stats_);
}

std::optional<double> TileStreamer::terrain_at(const glm::dvec2& p) const {
  return impl_->height(p, false);
}
std::optional<double> TileStreamer::streets_at(const glm::dvec2& p) const {
  return impl_->height(p, true);
}

std::span<const float> TileStreamer::feature_bases() const {
  return impl_->feature_base;
}

void TileStreamer::wait_idle() {
  Impl& m = *impl_;
  std::unique_lock lock(m.mu);
  m.idle.wait(lock, [&m] { return m.pending.empty() && m.in_hand == kNone; });
}

}  // namespace berann
