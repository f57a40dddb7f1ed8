// The whole bake as one call, what berann-bake and the tests run: choose the origin (route
// start, else the OSM extent's centre), import OSM, city models (replacing OSM buildings in
// their extent) and the DEM, clip to the route corridor, derive the tessellation budget from
// the shipped presets, build LoAs and labels, write the scene pack, and report.
// With no OSM file, city models alone are baked (origin at the first model's centre).
// Not the importers themselves (osm/, citymodel/, dem/) nor the pack format (pack/).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include "bake/geometry/corridor.hpp"
#include "bake/geometry/tessellation.hpp"
#include "bake/geometry/triangulate.hpp"
#include "bake/import_report.hpp"
#include "bake/osm/osm_import.hpp"
#include "bake/pack/pack_writer.hpp"
#include "bake/scene/scene_builder.hpp"

namespace berann::bake {

// What the whole input fixes that a bake of part of it (a tile job's region) cannot see for
// itself: the plan's (bake_jobs.hpp).
struct SceneTerms {
  Bounds2 osm_bounds;    // the OSM model's, as imported: the frame the sea is assembled in
  Bounds2 model_bounds;  // after the city models and the corridor: the DEM's extent without one
  FlatGround flat;       // the flat ground without a DEM (scene_builder.hpp)
  // Each city model file's extent (its buildings' footprints): a region's bake reads only the
  // files whose extent reaches into it and, for the others, replaces the OSM buildings in
  // their extent without reading them.
  std::vector<Bounds2> city_model_extents;
};

// How far beyond what it bakes (the route corridor, a tile job's cells) the import keeps the
// objects (m): farther than any building reaches from its parts (a building whose parts lie
// beyond it is baked from what the halo holds), and at least the widest street's ribbon.
inline constexpr double kImportHaloM = 500.0;
inline constexpr double kMinImportHaloM = 50.0;

// A polygon of the sea the whole input's coastlines give, with its place among them (its
// ordinal, model.hpp), as a bake of a region receives it.
struct SeaPolygon {
  std::uint32_t index = 0;
  Polygon polygon;
};

struct BakeInputs {
  // The scene's origin; unset: the route's first point, else the OSM extent's centre, else
  // the first city model's (a tile job takes the plan's: its input is an extract).
  std::optional<GeoPoint> origin;
  std::string osm_path;
  OsmImportOptions osm;  // where the import keeps the node locations (osm_import.hpp)
  std::string dem_path;
  std::string route_path;
  double corridor_m = 300.0;
  double halo_m = kImportHaloM;  // the import keeps what reaches within this of the corridor
  double extent_m = 0.0;  // without a route: keep a square of +-extent_m around the origin (0: all)
  std::vector<std::string> city_model_paths;
  std::string city_model_crs;
  std::string city_model_axis_order;      // "lat,lon" / "lon,lat" for geographic CRSs; "": auto
  std::vector<std::string> preset_paths;  // empty: routes/presets/*.json of the source tree
  double tolerance_m = 0.0;               // 0: derived from the presets (tessellation.hpp)
  bool no_tessellation = false;
  double tile_size_m = 500.0;
  bool no_loa = false;
  bool no_far_base = false;  // no far ground (kFarBaseLayer) even with a DEM
  bool no_labels = false;
  std::string out_dir;
  int threads = 0;  // cell batches meshed and tiles encoded on this many threads (0: every core)
  // The bake's memory: the cells are meshed and written in batches, each sized from what the
  // first one took, so that the import, the feature table and the batches in flight stay
  // within this (MiB of resident memory). 0: the whole scene meshed at once.
  double memory_budget_mb = 2048.0;
  double batch_weight = 0.0;  // > 0: batches of this cell weight (tests), whatever the budget
  // The cells (tile_size_m squares, ix = floor(x / tile_size_m)) whose tiles this bake
  // builds, a tile job's (bake_jobs.hpp); null: every cell. The feature table is the whole
  // scene's either way.
  std::function<bool(int ix, int iy)> owns;
  // A tile job's region (ENU, its cells grown by halo_m): only what reaches into it is
  // imported and built, with the whole input's `terms` and `block_cells` (the plan's, those
  // reaching in), so that the job holds its region and not the input. Unset: everything.
  std::optional<Region> region;
  std::optional<SceneTerms> terms;
  // The sea the whole input's coastlines give (the plan's, those reaching the region), in
  // place of the sea assembled from the coastlines the import finds. Unset: assembled.
  std::optional<std::vector<SeaPolygon>> sea;
  const BlockCellSets* block_cells = nullptr;
  // Called on the meshes before their tiles are written (each batch's, or the whole scene's),
  // with the scene's feature table (a batch's rows are only those it meshes): a tile job gives
  // its vertices the plan's feature ids (plan_folder.hpp). Null: none.
  std::function<Status(BakedScene& meshed, const BakedScene& table)> renumber;
  std::function<void(const std::string& step, double fraction)> progress;
};

struct BakeResult {
  GeoPoint origin;
  ImportReport report;
  TessellationBudget budget;
  TessellationStats tessellation;
  std::size_t uniform_pieces = 1;  // per edge, for the comparison
  PackSummary pack;
  BakedScene::FarBase far_base;  // drawn_from_m 0: none baked
  std::size_t features = 0;
  std::size_t labels = 0;
  std::vector<std::pair<std::string, std::size_t>> features_per_class;
  std::size_t batches = 0;  // cell batches meshed (0: the scene at once)
  double base_mb = 0.0;     // resident memory with the import and the feature table
};

Result<BakeResult> bake(const BakeInputs& inputs);

// The steps of bake(), for the tile jobs (bake_jobs.hpp): the imported, clipped and built
// scene with what the pack is written with; the glyph atlas written into inputs.out_dir.
// A batched bake (memory_budget_mb > 0, no `owns`) has written its tiles already: `scene`
// has none, `written` lists them.
struct BuiltScene {
  BakeResult result;  // all but `pack`
  BakedScene scene;
  PackOptions pack_options;
  std::optional<PackTiles> written;
  SceneTerms terms;           // what this bake's whole input fixed (or the inputs' terms)
  BlockCellSets block_cells;  // computed here (empty where inputs.block_cells gave them)
  // What the OSM import was restricted to (the corridor's reach, the region), and the
  // relations it recorded (inputs.osm.record_relations): what the plan's extracts are cut by.
  std::vector<Region> osm_regions;
  OsmRelationReach osm_relations;
  std::vector<Polygon> sea;  // the sea assembled here (none where BakeInputs::sea gave it)
  std::size_t strips = 0;    // the OSM input imported in strips (plan_strips.hpp); 0: at once
};

Result<BuiltScene> build_baked_scene(const BakeInputs& inputs);

// The steps of build_baked_scene that a table built region by region takes too (the plan by
// strips, plan_strips.hpp).
// The scene's origin (BakeInputs::origin, the route's start, the OSM extent's centre, the
// first city model's), the inputs' distances checked, and the corridor the import is kept to
// (the route's, else the square of extent_m; null: everything).
struct BakeSetup {
  GeoPoint origin;
  std::shared_ptr<const Corridor> corridor;
};
Result<BakeSetup> bake_setup(const BakeInputs& inputs);
// The model of what the OSM import keeps (what reaches within halo_m of the corridor and into
// inputs.region; unset: everything), with the sea (inputs.sea as given, else assembled from
// the coastlines found), and the buildings of the city model files (those reaching
// inputs.region, each read whole) replacing the OSM ones in their extents; all clipped to the
// corridor, nothing dropped outside inputs.region. `terms` holds what
// this import fixes (osm_bounds, city_model_extents; inputs.terms' where given).
struct ImportedModel {
  CityModel model;
  std::vector<Region> osm_regions;  // what the OSM import was kept to
  OsmRelationReach osm_relations;   // inputs.osm.record_relations
  std::vector<Polygon> sea;         // assembled here (none where inputs.sea gave it)
  SceneTerms terms;
};
Result<ImportedModel> import_clipped_model(const BakeInputs& inputs, const BakeSetup& setup,
                                           ImportReport& report);
// What a scene is built on and with: the tessellation budget (the presets, tolerance_m), the
// DEM's terrain (over the corridor, else over built.terms.model_bounds, grown by 50 m) and the
// far ground, and the options from them and the inputs (flat_ground built.terms'; block_cells
// left unset). Sets built.result.budget and built.pack_options; counts into built's report.
// The options point into it.
struct SceneGround {
  TessellationBudget budget;
  TerrainGrid terrain, far_grid;
  Mesh terrain_mesh, far_terrain_mesh;
  BakedScene::FarBase far;  // drawn_from_m 0: none
  SceneBuildOptions options;
  SceneGround() = default;
  SceneGround(const SceneGround&) = delete;
  SceneGround& operator=(const SceneGround&) = delete;
};
// Each city model file's extent (its buildings' footprints), the files read one by one.
Result<std::vector<Bounds2>> city_model_extents(const BakeInputs& inputs, const LocalFrame& frame,
                                                ImportReport& report);
// What a feature spans, as a region's bake keeps it by (a building's parts, a street's or
// waterway's line, an area's outer ring, a landmark's point).
Bounds2 feature_extent(const Building& b);
Bounds2 feature_extent(const Street& s);
Bounds2 feature_extent(const Waterway& w);
Bounds2 feature_extent(const Area& a);
Bounds2 feature_extent(const Landmark& l);
// The ground of the scene `built` is building (SceneGround).
Result<std::unique_ptr<SceneGround>> scene_ground(const BakeInputs& inputs, const BakeSetup& setup,
                                                  BuiltScene& built);
// What the model spans (buildings' parts, streets, areas): the DEM's extent without a corridor.
Bounds2 model_bounds(const CityModel& model);
// The scene into `built`: its far ground, the result's counts.
void finish_built_scene(BuiltScene& built, BakedScene&& scene, const BakedScene::FarBase& far);
// The glyph atlas of the scene's labels and landmarks' names, into inputs.out_dir (none with
// inputs.no_labels or no label).
Result<GlyphAtlas> bake_glyphs(const BakeInputs& inputs, const BakedScene& scene,
                               ImportReport& report);
// The same of the labels' texts (no more needed of a label) and the landmarks' names.
Result<GlyphAtlas> bake_glyphs(const BakeInputs& inputs, const std::vector<SceneLabel>& labels,
                               const std::vector<std::string>& names, ImportReport& report);
std::string bake_summary(const BakeResult& result, double seconds);
// The preset files a bake reads: inputs.preset_paths, else the shipped ones under the working
// directory, else under the source tree.
std::vector<std::string> preset_paths_of(const BakeInputs& inputs);
// The shipped preset files (degressive, progressive, view_angle_table) under `root`.
std::vector<std::string> shipped_preset_paths(const std::string& root);

}  // namespace berann::bake
