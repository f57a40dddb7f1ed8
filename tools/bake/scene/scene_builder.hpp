// Turns the bake's CityModel into what a scene pack stores: the feature table, street labels
// and meshes per layer and tile ("base": terrain, water, green, streets, railways; "G0"
// original buildings and landmarks; "G1" building-block cells; "G2" coarse cells of the
// major streets; landmarks kept in every LoA). Buildings and streets sit on the terrain when
// the model has one; every edge is split to max_edge_m for the bend (0: no splitting).
// Given a coarser terrain (SceneBuildOptions::far_base), also the far ground, "base_far": per
// base tile the same ground with that terrain, the rest draped on it, and a skirt along its
// border that hides the cracks against a fine neighbour.
// Does not import (osm/, citymodel/, dem/), clip (corridor.hpp) or write files (pack/).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/scene/scene.hpp>
#include "bake/geometry/mesh_builder.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/geometry/triangulate.hpp"
#include "bake/import_report.hpp"
#include "bake/loa/block_cells.hpp"
#include "bake/model.hpp"

namespace berann::bake {

// The LoAs' block cells of a model (G1: every street, G2: the major ones), computed once for
// the builds of one scene's cell batches.
BlockCellSets compute_block_cells(const CityModel& model, int threads = 1);

// Without a DEM the ground is flat, at z_m under the extent of the streets and buildings
// (0 m, or the 10th percentile of the city models' building bases, which stand at their real
// heights). A whole scene's; a bake of part of it (a tile job's region) takes the plan's.
struct FlatGround {
  double z_m = 0.0;
  Bounds2 extent;
};
FlatGround flat_ground_of(const CityModel& model);
// The same, of a model taken part by part (a table built region by region): each part's
// streets and buildings added, the ground of them all.
struct FlatGroundTerms {
  Bounds2 extent;
  std::vector<double> bases;  // the city models' building bases (m)
  void add(const CityModel& model);
  void add(const FlatGroundTerms& part);
  FlatGround ground();
};

// The LoAs' block cells one at a time, each level's in its order (0: G1, 1: G2): the next of
// `level` into `cell`, false past its last; an error ends the table.
using NextBlockCell = std::function<Result<bool>(std::size_t level, BlockCell& cell)>;

struct SceneBuildOptions {
  double max_edge_m = 0.0;  // longest horizontal edge the bend allows (tessellation.hpp)
  // The block cells of a LoA drawn only from some distance on (TessellationBudget::loa_edges):
  // their longer edge budget; a LoA not listed uses max_edge_m.
  std::map<std::string, double> loa_max_edge_m;
  double tile_size_m = 500.0;
  bool build_loas = true;  // G1/G2 block cells
  GroundHeight ground;     // terrain height; null = flat: 0 m, or under the city models
  // Optional terrain surface, already meshed by the DEM stage (scene ENU, origin 0).
  const Mesh* terrain_mesh = nullptr;
  // The far ground (kFarBaseLayer), drawn only from some distance ahead on: the base layer
  // again with this coarser terrain mesh, whose grid points are terrain_mesh's; null: none.
  struct FarBase {
    const Mesh* terrain_mesh = nullptr;
    GroundHeight ground;   // on terrain_mesh's triangles: what the rest is draped on there
    double skirt_m = 0.0;  // the skirt's depth below the far tile's border
  } far_base;
  // A tile job's cells (bake_jobs.hpp: cells of tile_size_m, ix = floor(x / tile_size_m));
  // null: every cell. Every feature enters the feature table (the same ids in every job);
  // only what lands in an owned cell is meshed, by the rule of the split: a building,
  // landmark, small area or waterway in the cell of its centroid (mid point), a street, a
  // large area and the terrain triangle by triangle in the cell of each triangle's centroid.
  // A feature meshed nowhere keeps area_m2 0.
  std::function<bool(int ix, int iy)> owns;
  // The flat ground, when fixed by the whole scene (a tile job's region); unset: the model's.
  std::optional<FlatGround> flat_ground;
  // The block cells, when already computed (null: build_scene computes them).
  const BlockCellSets* block_cells = nullptr;
  // Or, for a table alone (stream_feature_table), the cells one at a time, read where they
  // were kept (the plan's, plan_table.hpp): none of them held.
  NextBlockCell next_block_cell;
  // false: what every build of one scene counts alike (kinds dropped, tunnels, LoA cells) is
  // left out of the report; a batch of cells counts only what its meshing rejects.
  bool count_features = true;
  // true: a batch of cells of a bake whose feature table is built apart: a feature meshed in
  // none of the owned cells gets its id and an empty row (no name, bounds, shape or label),
  // so that the batch's time and memory follow its cells, not the scene; the ids are the
  // table's.
  bool meshes_only = false;
  std::function<void(const std::string& step, double fraction)> progress;
};

struct BakedTile {
  std::string layer;
  int ix = 0, iy = 0;
  Mesh mesh;                        // origin_enu at the tile's south-west corner
  std::vector<float> class_params;  // one per mesh vertex (mesh_builder.hpp)
};

struct BakedScene {
  std::vector<SceneFeature> features;   // index == id, [0] = none
  std::vector<SceneString> source_ids;  // by id, as features
  // By id, as features: what each feature's geometry spans (its mesh may reach no further;
  // the terrain: everything), where a tile job looks for the features its region may hold.
  std::vector<Bounds2> feature_bounds;
  // By id, as features: a hash of the geometry each was built from (fnv_hash.hpp; 0 for the
  // terrain and the flat ground), so that a tile job tells a building with a part fewer from
  // the whole input's.
  std::vector<std::uint64_t> feature_shapes;
  std::shared_ptr<SceneText> text = std::make_shared<SceneText>();  // the features' strings
  std::string_view source_id(const SceneFeature& f) const {
    return f.id < source_ids.size() ? text->view(source_ids[f.id]) : std::string_view();
  }
  std::vector<SceneLabel> labels;
  std::vector<SceneLoa> loas;
  std::vector<BakedTile> tiles;
  // The far ground's terms (scene.json "far_base"; drawn_from_m 0: none).
  struct FarBase {
    double drawn_from_m = 0.0;
    double terrain_spacing_m = 0.0;
    double skirt_m = 0.0;
  } far_base;
  TessellationStats tessellation;
  std::size_t vertex_count() const;
  std::size_t triangle_count() const;
};

Result<BakedScene> build_scene(const CityModel& model, const SceneBuildOptions& options,
                               ImportReport& report);
// The same, the model released as the scene takes it in (each list once added, a building's
// geometry once it is: a table alone, the plan's, holds the model or the table, not both).
// With options.build_loas and no options.block_cells the cells need the model: it is kept.
Result<BakedScene> build_scene(CityModel&& model, const SceneBuildOptions& options,
                               ImportReport& report);

// A feature table built region by region (the plan by strips, plan_strips.hpp): each region
// gives the rows of the features it owns (each feature owned by one region), and the table
// is assembled from all of them in the order one model of the whole input gives (ordinals,
// model.hpp): the same table as build_scene of that model with no cell owned.
struct FeatureRows {
  // Where each item of the lists (areas, waterways, streets, buildings, landmark points)
  // left its rows in `rows`: ids [first, end) (none where the item gives no row).
  struct Item {
    Ordinal ordinal;
    std::uint32_t first = 0, end = 0;
  };
  static constexpr std::size_t kLists = 5;
  std::array<std::vector<Item>, kLists> lists;
  BakedScene rows;  // no ground, far ground or LoA cells; nothing meshed
};
// A region's rows, the model released as they are built; options as the table's
// (options.flat_ground given: the whole input's).
Result<FeatureRows> build_feature_rows(CityModel&& model, const SceneBuildOptions& options,
                                       ImportReport& report);
// One row apart from its table, its strings and labels held (SceneFeature's id, kind_index
// and name_text, and the labels' feature_id, are its table's).
struct FeatureRow {
  SceneFeature feature;
  std::string kind, name, source;
  Bounds2 bounds;
  std::uint64_t shape = 0;
  std::vector<SceneLabel> labels;
};
FeatureRow feature_row(const BakedScene& scene, std::uint32_t id);
// A hash of what a building part is built from (its outline, heights and roof shape), as a
// building's shape hashes each of its parts.
std::uint64_t building_part_shape(const BuildingPart& part);
// An item of a region's lists with its rows.
struct FeatureItem {
  Ordinal ordinal;
  std::vector<FeatureRow> rows;
};
// A region's items, list by list and each list in order (as FeatureRows holds them): the
// next item of `list` into `item`, false past the list's last; an error ends the assembly.
using NextFeatureItem = std::function<Result<bool>(std::size_t list, FeatureItem& item)>;
// The table: the terrain (options.terrain_mesh) or the flat ground (options.flat_ground),
// the regions' items list by list merged by ordinal, the far ground, then the LoAs with
// options.block_cells (or options.next_block_cell's). Nothing is meshed (the landmarks' copies in
// the LoAs are meshes only). `rows`: how many the regions hold, reserved.
Result<BakedScene> assemble_feature_table(const std::vector<NextFeatureItem>& regions,
                                          std::size_t rows, const SceneBuildOptions& options,
                                          ImportReport& report);
// The same table handed to `row` row by row (ids 1, 2, ... in the order given; a label's
// feature_id its table's), none of it held (the plan's table, plan_table.hpp): what it returns
// is the rest of the table, its LoAs and tessellation counts, no row (the cells' rows too are
// handed on kCellRowsAtOnce at a time). A kind past
// SceneText::kMaxKinds is dropped to "" and warned of, as a table's.
using FeatureRowSink = std::function<Status(const FeatureRow& row)>;
inline constexpr std::size_t kCellRowsAtOnce = 4096;
Result<BakedScene> stream_feature_table(const std::vector<NextFeatureItem>& regions,
                                        const SceneBuildOptions& options, ImportReport& report,
                                        const FeatureRowSink& row);

}  // namespace berann::bake
