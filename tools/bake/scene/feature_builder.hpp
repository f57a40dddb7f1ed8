// The scene built feature by feature (scene_builder.hpp): each feature's row in the table
// (class, kind, name, bounds, shape) and its meshes in the cells the build owns, per layer
// and tile; the terrain, the flat ground and the far ground. Internal to scene/.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "bake/geometry/corridor.hpp"
#include "bake/geometry/mesh_builder.hpp"
#include "bake/import_report.hpp"
#include "bake/loa/block_cells.hpp"
#include "bake/scene/scene_builder.hpp"

namespace berann::bake::scene_features {

// The flat ground below every flat ground feature (m): no z-fighting far away.
constexpr double kFlatGroundZ = -1.0;

// The index of `kind` in `text`, added where it is new; none where the text holds
// SceneText::kMaxKinds already: the kind is dropped, and warned of (`source`'s) where `count`.
std::optional<std::uint16_t> add_kind_or_warn(SceneText& text, const std::string& kind,
                                              const std::string& source, ImportReport& report,
                                              bool count);

class Builder {
 public:
  Builder(const SceneBuildOptions& options, ImportReport& report)
      : options_(options), report_(report) {
    scene_.features.push_back(SceneFeature{});  // id 0: none
    scene_.source_ids.emplace_back();
    scene_.feature_bounds.emplace_back();
    scene_.feature_shapes.emplace_back();
    scene_.tessellation.max_edge_m = options_.max_edge_m;
    if (!options_.ground) options_.ground = [](const glm::dvec2&) { return 0.0; };
  }

  BakedScene finish();

  std::uint32_t add_feature(FeatureClass cls, std::string kind, std::string name, double height_m,
                            bool landmark, glm::dvec3 centroid, std::string source,
                            const Bounds2& bounds, std::uint64_t shape);

  // A row of another build's table (feature_row, scene_builder.hpp) as this one's next.
  std::uint32_t add_row(const FeatureRow& row);
  void reserve(std::size_t features) {
    scene_.features.reserve(features), scene_.source_ids.reserve(features);
    scene_.feature_bounds.reserve(features), scene_.feature_shapes.reserve(features);
  }

  // A feature this build does not mesh (SceneBuildOptions::meshes_only): its id, an empty row.
  std::uint32_t skip_feature();
  bool skips(bool meshed) const { return options_.meshes_only && !meshed; }

  glm::ivec2 cell_of(const glm::dvec2& at) const {
    return {static_cast<int>(std::floor(at.x / options_.tile_size_m)),
            static_cast<int>(std::floor(at.y / options_.tile_size_m))};
  }
  bool owns(const glm::dvec2& at) const;
  // Whether any cell the rectangle [lo, hi] touches is owned.
  bool owns_any(const glm::dvec2& lo, const glm::dvec2& hi) const;

  MeshBuilder builder_for(const std::string& layer, const glm::dvec2& at, std::uint32_t id,
                          FeatureClass cls);

  double min_ground(const Polygon& p) const;

  bool wider_than_tile(const Bounds2& b) const {
    return b.max.x - b.min.x > options_.tile_size_m || b.max.y - b.min.y > options_.tile_size_m;
  }

  // `polygon` (its outline's `bounds`) clipped to the square of each cell this build owns:
  // `mesh` (piece, the cell's centre) for each piece.
  template <typename Mesh>
  void for_each_owned_piece(const Polygon& polygon, const Bounds2& bounds, Mesh&& mesh) {
    const double t = options_.tile_size_m;
    const glm::ivec2 c0 = cell_of(bounds.min), c1 = cell_of(bounds.max);
    std::vector<double> xs, ys;
    for (int ix = c0.x; ix <= c1.x + 1; ++ix) xs.push_back(ix * t);
    for (int iy = c0.y; iy <= c1.y + 1; ++iy) ys.push_back(iy * t);
    std::function<bool(int, int)> wanted;
    if (options_.owns) wanted = [&](int i, int j) { return options_.owns(c0.x + i, c0.y + j); };
    for (const CellPiece& piece : cut_to_cells(polygon, xs, ys, wanted))
      mesh(piece.polygon, {(c0.x + piece.i + 0.5) * t, (c0.y + piece.j + 0.5) * t});
  }

  // One building into `layer`; reuses `id` when given (landmarks in every LoA). `max_edge_m`
  // below 0: the global budget.
  std::uint32_t add_building(const Building& b, const std::string& layer, std::uint32_t id,
                             double max_edge_m = -1.0);

  void add_landmark_point(const Landmark& l, const std::string& layer, std::uint32_t& id);

  void add_area(const Area& a);

  void add_street(const Street& s);

  void add_waterway(const Waterway& w);

  void add_cells(const std::vector<BlockCell>& cells, const std::string& layer,
                 const std::string& kind);

  std::uint32_t add_terrain(const Mesh& terrain);

  // The far ground: every base tile again as kFarBaseLayer, its terrain from the far mesh
  // (split by triangle centroid as the fine one: build_far_terrain_mesh makes that cover
  // each tile's ground exactly as the fine mesh does), everything else copied and
  // moved from the fine ground onto the far mesh's height, then a skirt hanging skirt_m
  // down from each border edge of the far terrain, facing out: where a fine neighbour's
  // vertices between two far ones lie off the far edge, the skirt fills the gap.
  void add_far_base(std::uint32_t terrain_id);

  BakedTile& tile_at(const std::string& layer, int ix, int iy);

  // A mesh larger than a tile (the DEM, the sea, a forest) split by triangle centroid into
  // the base tiles, so no tile holds a whole city's worth of one feature and the runtime
  // streams it with the rest.
  // `class_params`: per vertex of `mesh` (the streets' -1 / +1 across), or null (0 each).
  void add_split_by_tile(const Mesh& mesh, std::uint32_t id, FeatureClass cls,
                         const std::vector<float>* class_params = nullptr,
                         const char* layer = kBaseLayer);

  // Without a DEM: a flat ground sheet over the extent, one grid per tile, cells no longer
  // than max_edge_m so it bends with the panorama like everything on it.
  void add_flat_ground(const Bounds2& extent, double z_m);

  TessellationStats* stats() { return &scene_.tessellation; }
  BakedScene& scene() { return scene_; }

 private:
  SceneBuildOptions options_;
  ImportReport& report_;
  BakedScene scene_;
  std::map<std::tuple<std::string, int, int>, BakedTile> tiles_;
};

}  // namespace berann::bake::scene_features
