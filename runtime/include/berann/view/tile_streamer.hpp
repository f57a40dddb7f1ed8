// TileStreamer: the tiles of a scene pack read, decoded and uploaded as the view needs them
// (tile_choice.hpp says which), within memory budgets. One worker thread reads and decodes
// (std::thread and a queue, nearest first); uploads stay on the calling (render) thread,
// through a TileSink, within a per-frame byte budget. Budgets:
//   - gpu_budget_bytes: the uploaded tiles (vertex + index bytes); over it, the resident tiles
//     this frame does not want go first, least recently wanted first (LRU);
//   - cpu_budget_bytes: decoded tiles waiting for their upload (the look-ahead's prefetch);
//     over it, the least recently wanted are dropped (read again when wanted);
//   - upload_bytes_per_frame: at least one tile a frame, more while they fit.
// Near tiles (TileWant::near) are never left missing: update() decodes and uploads them
// before it returns when the worker has not (the first frame; a jump of the car) — the calling
// thread and the worker together, from one queue nearest first — and only they may exceed the
// per-frame budget. The first update queues nothing else: the first frame draws on every core,
// and the rest of what it wants is queued by the second. A GPU budget too small for them: the
// nearest are uploaded, the rest are not, one warning names the budget and what the near tiles
// need. Placeholders: a wanted LoA tile that is not resident yet is stood in for by another LoA
// tile of its cell that is (the coarse one until G0 arrives); with none, the cell draws its base
// only. A cell's base is its fine tile or its far ground (tile_choice.hpp): while the wanted one is
// not resident, the other is drawn where it is (and kept as if wanted meanwhile).
// A tile that fails to read or decode is drawn without, counted, retried once, then given up.
// What the sink uploaded each frame decides `enabled()`, the renderer's per-mesh mask.
// Besides meshes, each decoded base tile (fine or far; heights prefer the fine) gives its
// terrain and street heights (terrain_at, streets_at), and each tile but the far ground's the
// lowest z of its features (feature_bases, for the relevance lowering).
// Not thread-safe: one owner calls everything; the worker is private.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/scene/mesh.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/tile_choice.hpp>

namespace berann {

struct TileStreamingOptions {
  std::size_t gpu_budget_bytes = std::size_t{96} << 20;
  std::size_t cpu_budget_bytes = std::size_t{32} << 20;
  std::size_t upload_bytes_per_frame = std::size_t{3} << 20;
  TileChoiceOptions choice;
  // The default LoA choice: G0 (the LoA load_scene_pack names) closer than this ahead, the
  // coarsest LoA beyond (< 0: from the bend start on). Ignored when loa_choice is set.
  double coarse_from_m = -1.0;
  LoaChoice loa_choice;  // the stylization zones' choice; empty: the default above
  // Every wanted tile decoded and uploaded before the frame draws (stills, image tests and
  // image benchmarks: the frame shows all it wants; no worker latency, no hitch bound).
  bool synchronous = false;
};

// Counters since the pack was loaded, and the state at the end of the last update.
struct TileStats {
  std::size_t tiles = 0;         // in the pack (every layer)
  std::size_t wanted = 0;        // this frame
  std::size_t resident = 0;      // uploaded now
  std::size_t queued = 0;        // waiting for the worker now
  std::size_t decoded = 0;       // decoded since load (a tile read again counts again)
  std::size_t prefetched = 0;    // of those, decoded before the streamer (PrefetchedTiles)
  std::size_t failed = 0;        // given up after its retry
  std::size_t retried = 0;       // failures that were retried
  std::size_t evicted = 0;       // dropped from the GPU or the CPU cache for the budgets
  std::size_t uploaded = 0;      // uploaded this frame
  std::size_t near_missing = 0;  // near tiles left out this frame (the GPU budget)
  std::size_t gpu_bytes = 0;     // resident
  std::size_t cpu_bytes = 0;     // decoded, waiting
  std::size_t bytes_read = 0;    // from disk since load
  double read_ms = 0.0;          // reading files since load (a slow disk shows here)
  double decode_ms = 0.0;        // decoding since load (the worker's and the near tiles')
  double update_ms = 0.0;        // this frame's update on the render thread (uploads included)
  bool streaming() const { return queued > 0 || uploaded > 0; }
  // Tiles are on their way (queued, decoding, or decoded and waiting for their upload).
  bool busy() const { return queued > 0 || cpu_bytes > 0; }
};

// Where uploads go: the renderer (NavigationView), or a recorder in tests.
class TileSink {
 public:
  virtual ~TileSink() = default;
  // Scene tile `tile` decoded: `loa` is Renderer::kAlwaysDrawn (-1) for the base layer, else
  // the Scene::loas index. The mesh lives for the call only. Returns the slot release() takes.
  virtual std::size_t upload(std::size_t tile, const Mesh& mesh, int loa) = 0;
  virtual void release(std::size_t slot) = 0;
};

// Tiles decoded before the streamer that draws them exists. A host that knows where the car
// will start (where it was parked, the route's start) decodes the near cells' tiles on a
// thread of its own while the display and the view come up (prefetch_near_tiles); the
// streamer adopts them as decoded, so its first frame reads nothing. Tiles it does not want
// are dropped with the CPU budget like any decoded tile.
class PrefetchedTiles {
 public:
  PrefetchedTiles();
  ~PrefetchedTiles();
  PrefetchedTiles(PrefetchedTiles&&) noexcept;
  PrefetchedTiles& operator=(PrefetchedTiles&&) noexcept;
  std::size_t size() const;                             // tiles decoded
  std::size_t tiles_of() const { return pack_tiles_; }  // the pack's tile count they index

 private:
  friend class TileStreamer;
  friend PrefetchedTiles prefetch_near_tiles(const std::string&, const Scene&, glm::dvec2, double,
                                             const std::string&);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::size_t pack_tiles_ = 0;
};

// Decodes, on the calling thread, the fine base tile and the LoA tiles (`loa` first; empty:
// the pack's first LoA, which the stylization zones draw near) of each cell of `scene` whose
// ground lies within `radius_m` of `at_enu`, nearest first: what a first frame there wants
// near the car
// (TileChoiceOptions::near_radius_m). A tile that fails is left out (the streamer reads it
// again, and counts it). `scene` is the pack's index the streamer will get.
PrefetchedTiles prefetch_near_tiles(const std::string& dir, const Scene& scene, glm::dvec2 at_enu,
                                    double radius_m, const std::string& loa = "");

class TileStreamer {
 public:
  // How far a base tile's height fields reach past its square (bilinear across seams), and
  // past its box with the terrain's 20 m cell: where its arrival changes heights.
  static constexpr double kHeightMarginM = 40.0;
  static constexpr double kHeightReachM = kHeightMarginM + 20.0;

  // `scene`: the pack's index (load_scene_index); it must outlive the streamer. `prefetched`:
  // tiles of the same index decoded already (others are ignored, with a warning).
  TileStreamer(std::string pack_dir, const Scene& scene, TileStreamingOptions options,
               TileSink& sink, std::size_t near_loa = 0, PrefetchedTiles prefetched = {});
  ~TileStreamer();  // stops and joins the worker; releases nothing (the sink's owner clears)
  TileStreamer(const TileStreamer&) = delete;
  TileStreamer& operator=(const TileStreamer&) = delete;

  // One frame: choose, collect the worker's tiles, read the near ones missing, upload within
  // the budget, evict, queue (from the second update on).
  void update(const TileView& view);
  // Per sink slot: 1 where the slot's tile is drawn this frame (its LoA wanted, or standing
  // in for one), 0 elsewhere.
  std::span<const std::uint8_t> enabled() const { return enabled_; }
  const TileStats& stats() const { return stats_; }
  // The pack's grid cells (which tiles share a cell, per LoA).
  const TileCells& cells() const;
  // Reads and uploads now the base tiles within near_radius_m of `p` that are not resident
  // (the ground under the car before its first frame, or where a host asks for it).
  void load_ground(const glm::dvec2& p);
  // Terrain and street height at a ground point from the resident base tiles; nullopt where
  // none covers it.
  std::optional<double> terrain_at(const glm::dvec2& p) const;
  std::optional<double> streets_at(const glm::dvec2& p) const;
  // The lowest z of each feature over the tiles uploaded so far (+inf: none yet), by id: it
  // changes only for the features of a tile the sink gets (TileSink::upload).
  std::span<const float> feature_bases() const;
  // Blocks until the worker has nothing queued or in hand (tests, benchmarks).
  void wait_idle();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<std::uint8_t> enabled_;
  TileStats stats_;
};

}  // namespace berann
