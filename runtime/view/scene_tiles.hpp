// A scene pack's tiles for one view, streamed (tile_streamer.hpp): the base layer wherever the
// view reaches, and the buildings' LoAs — either one LoA near the car and the coarsest far
// away, or, with the presets' stylization zones, each LoA tile where a zone of its LoA reaches
// it or where relevance opens its block cells (ZoneCells). What each tile brings besides its
// mesh is taken as it arrives: the feature bases and footprints the renderer lowers and
// flattens by, the zone cells, and what the host's arrival callback wants (landmarks, label
// heights). Private to berann_view (NavigationView's).
#pragma once

#include <algorithm>
#include <climits>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <berann/panorama/preset.hpp>
#include <berann/render/camera.hpp>
#include <berann/render/feature_style.hpp>
#include <berann/render/renderer.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/relevance.hpp>
#include <berann/view/tile_streamer.hpp>
#include <berann/view/zone_cells.hpp>

namespace berann {

// A feature's footprint for Renderer::set_feature_bases: its ground centroid, and a radius
// that grows with its vertices from 0 (-1: no centroid, no footprint). Only the radii are
// kept, one float per feature: the centres are the scene's centroids.
std::vector<float> footprint_radii(const Scene& scene);
glm::vec2 footprint_centre(const SceneFeature& f);  // (0, 0) without a centroid
// The feature ids a mesh's vertices hold, [first, last] (first > last: none).
struct FeatureIdRange {
  std::uint32_t first = UINT32_MAX, last = 0;
  void add(const FeatureIdRange& r) {
    first = std::min(first, r.first);
    last = std::max(last, r.last);
  }
  bool empty() const { return first > last; }
};
// Grows the radii by the mesh's vertices (the farthest from each centre); returns the ids the
// mesh holds (below radii.size()).
FeatureIdRange grow_footprints(std::span<float> radii, const Scene& scene, const Mesh& mesh);

class SceneTiles final : public TileSink {
 public:
  // A tile uploaded: its Scene::tiles index and mesh (valid for the call only).
  using Arrival = std::function<void(std::size_t tile, const Mesh& mesh)>;

  SceneTiles();
  ~SceneTiles() override;

  // Opens `scene` (the pack's index, which must outlive this) in `dir` for streaming. `loa`
  // empty: the zones where `zone_names` is not empty and the pack has LoAs, else the pack's
  // first LoA near and its coarsest far; a name: that LoA near, the coarsest far (a zone LoA
  // the pack lacks draws its first LoA, with a warning). `options.loa_choice`, when set,
  // overrides both.
  void load(const Scene& scene, Renderer& renderer, const std::vector<std::string>& zone_names,
            const std::string& loa, const std::string& dir, const TileStreamingOptions& options,
            double ground_z_m, Arrival on_arrival, PrefetchedTiles prefetched = {});
  void clear();
  bool open() const { return streamer_ != nullptr; }
  bool zones_on() const { return zones_on_; }
  // One frame: maps the zones' LoAs to the pack's, applies the relevance overrides to `styles`
  // (when `appearance` is not empty), streams the tiles `view` wants (the zones' LoAs), and
  // (`styled`: relevance, zones or a map style) sets the renderer's feature bases and
  // footprints where tiles brought new ones.
  void update(const TileView& view, panorama::StylizationZones& zones,
              std::span<const FeatureAppearance> appearance, float override_relevance,
              std::span<FeatureStyle> styles, bool styled);
  // Per renderer mesh: 0 not drawn, 1 drawn, 2 drawn only for the features relevance opened
  // (a tile outside its zone that holds one). The procedural city: empty (everything drawn).
  std::span<const std::uint8_t> enabled() const { return enabled_; }
  std::size_t uploaded() const { return uploaded_; }  // since load
  const TileStats& stats() const;
  // The terrain and street heights of the resident base tiles; load_ground reads those within
  // the near radius of `p` now.
  std::optional<double> terrain_at(const glm::dvec2& p) const;
  std::optional<double> streets_at(const glm::dvec2& p) const;
  void load_ground(const glm::dvec2& p);
  // Blocks until the streamer's worker is idle (tests, benchmarks).
  void wait_idle();

  // The streamer's sink (TileSink): to the renderer, then the zone cells, the footprints and
  // the arrival callback.
  std::size_t upload(std::size_t tile, const Mesh& mesh, int loa) override;
  void release(std::size_t slot) override;

 private:
  void choose_zones(const panorama::StylizationZones& zones);

  const Scene* scene_ = nullptr;
  Renderer* renderer_ = nullptr;
  std::unique_ptr<TileStreamer> streamer_;
  Arrival on_arrival_;
  bool zones_on_ = false;
  std::vector<int> zone_loa_;  // per zone of the presets: the pack's LoA index
  const panorama::StylizationZones* zones_ = nullptr;  // this frame's, for the LoA choice
  std::vector<std::uint8_t> tile_forced_;              // per scene tile, from ZoneCells::apply
  std::vector<std::size_t> slot_tile_;                 // per renderer mesh: its scene tile
  std::vector<std::uint8_t> enabled_;                  // per renderer mesh (FrameParams::enabled)
  ZoneCells cells_;
  std::vector<float> radii_;  // per feature: the footprint radius so far (footprint_radii)
  // The features of the tiles uploaded since the renderer last got their bases and radii.
  FeatureIdRange changed_;
  double ground_z_m_ = 0.0;  // the base where a feature has no vertex yet
  std::size_t uploaded_ = 0;
};

}  // namespace berann
