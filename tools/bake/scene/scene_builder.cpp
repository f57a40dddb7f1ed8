#include "bake/scene/scene_builder.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <map>
#include <queue>
#include <tuple>
#include <vector>

#include <glm/common.hpp>

#include "bake/fnv_hash.hpp"
#include "bake/geometry/corridor.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/loa/block_cells.hpp"
#include "bake/osm/osm_tags.hpp"
#include "bake/scene/feature_builder.hpp"

namespace berann::bake {

using scene_features::add_kind_or_warn;
using scene_features::Builder;
using scene_features::kFlatGroundZ;

// Without a DEM the ground is flat: at 0 m, or under the city models, which stand at their
// real heights (tags["base_z_m"], a building's lowest point; 400-600 m in a Swiss city): the
// 10th percentile of their bases, so a few sunken or floating buildings do not move it.
void FlatGroundTerms::add(const CityModel& model) {
  for (const Street& s : model.streets) {
    for (const auto& p : s.centerline) extent.add(p);
  }
  for (const Building& b : model.buildings) {
    for (const auto& part : b.parts) {
      for (const auto& p : part.footprint.outer) extent.add(p);
    }
    const auto it = b.tags.find("base_z_m");
    if (it == b.tags.end()) continue;
    char* end = nullptr;
    const double z = std::strtod(it->second.c_str(), &end);
    if (end != it->second.c_str() && std::isfinite(z)) bases.push_back(z);
  }
}

void FlatGroundTerms::add(const FlatGroundTerms& part) {
  if (!part.extent.empty()) extent.add(part.extent.min), extent.add(part.extent.max);
  bases.insert(bases.end(), part.bases.begin(), part.bases.end());
}

FlatGround FlatGroundTerms::ground() {
  FlatGround flat;
  flat.extent = extent;
  if (bases.empty()) return flat;
  const auto at = bases.begin() + static_cast<std::ptrdiff_t>(bases.size() / 10);
  std::nth_element(bases.begin(), at, bases.end());
  flat.z_m = *at;
  return flat;
}

FlatGround flat_ground_of(const CityModel& model) {
  FlatGroundTerms terms;
  terms.add(model);
  return terms.ground();
}

BlockCellSets compute_block_cells(const CityModel& model, int threads) {
  return build_block_cell_sets(model.streets, model.buildings, model.areas, threads);
}

std::size_t BakedScene::vertex_count() const {
  std::size_t n = 0;
  for (const auto& t : tiles) n += t.mesh.vertices.size();
  return n;
}

std::size_t BakedScene::triangle_count() const {
  std::size_t n = 0;
  for (const auto& t : tiles) n += t.mesh.indices.size() / 3;
  return n;
}

namespace {

// What add_lists leaves for the LoAs: the landmarks (buildings, with their ids; where the
// model is released, kept apart) and the landmark points' ids.
struct Lists {
  std::vector<Building> kept_landmarks;
  std::vector<std::pair<const Building*, std::uint32_t>> landmark_ids;  // building, id
  std::vector<std::uint32_t> point_ids;
};

// The model's lists in the table's order (areas, waterways, streets, buildings into "G0",
// landmark points), `item(list, ordinal)` after each item; `release`: the model itself,
// released as it is taken in (null: kept).
template <typename Progress, typename Item>
Lists add_lists(Builder& builder, const CityModel& model, CityModel* release, Progress&& progress,
                Item&& item) {
  Lists lists;
  progress("areas", 0.0);
  for (const Area& a : model.areas) builder.add_area(a), item(0, a.ordinal);
  for (const Waterway& w : model.waterways) builder.add_waterway(w), item(1, w.ordinal);
  if (release != nullptr) release->areas = {}, release->waterways = {};
  progress("streets", 0.0);
  for (const Street& s : model.streets) builder.add_street(s), item(2, s.ordinal);
  if (release != nullptr) release->streets = {};
  // The landmarks, drawn again in every LoA (where the model is released, kept apart).
  std::vector<std::uint32_t> kept_ids;
  const std::size_t n = model.buildings.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Building& b = model.buildings[i];
    const std::uint32_t id = builder.add_building(b, "G0", 0);
    item(3, b.ordinal);
    if (b.landmark && id != 0) {
      if (release != nullptr) {
        lists.kept_landmarks.push_back(b);
        kept_ids.push_back(id);
      } else {
        lists.landmark_ids.emplace_back(&b, id);
      }
    }
    if (release != nullptr) release->buildings[i] = Building{};
    if (i % 500 == 0) progress("buildings", static_cast<double>(i) / std::max<std::size_t>(n, 1));
  }
  if (release != nullptr) {
    release->buildings = {};
    for (std::size_t k = 0; k < lists.kept_landmarks.size(); ++k)
      lists.landmark_ids.emplace_back(&lists.kept_landmarks[k], kept_ids[k]);
  }
  progress("buildings", 1.0);
  lists.point_ids.assign(model.landmarks.size(), 0);
  for (std::size_t i = 0; i < model.landmarks.size(); ++i) {
    builder.add_landmark_point(model.landmarks[i], "G0", lists.point_ids[i]);
    item(4, model.landmarks[i].ordinal);
  }
  return lists;
}

// The options a build runs with: on the flat ground where there is no terrain.
SceneBuildOptions with_ground(const SceneBuildOptions& options_in, const FlatGround& flat) {
  SceneBuildOptions options = options_in;
  if (!options.ground && options.terrain_mesh == nullptr) {
    // Streets, areas and landmarks stand on the flat ground too.
    options.ground = [z = flat.z_m](const glm::dvec2&) { return z; };
  }
  return options;
}

// The first feature: the terrain (its id) or the flat ground (0).
std::uint32_t add_ground(Builder& builder, const SceneBuildOptions& options,
                         const FlatGround& flat) {
  if (options.progress) options.progress("terrain", 0.0);
  if (options.terrain_mesh != nullptr) return builder.add_terrain(*options.terrain_mesh);
  if (!flat.extent.empty()) builder.add_flat_ground(flat.extent, flat.z_m + kFlatGroundZ);
  return 0;
}

// The LoAs of merged cells (G0, the original buildings, before them): their layer, the kind
// of their cells, and whether they are cut by the major streets only (block_cells.hpp).
struct CellLevel {
  const char* name;
  const char* description;
  const char* kind;
  bool major_only;
};
constexpr std::array<CellLevel, 2> kCellLevels = {
    CellLevel{"G1", "building-block cells", "block", false},
    CellLevel{"G2", "coarse cells of the major streets", "coarse_cell", true}};

// The far ground (a DEM's), then G0.
void add_far_ground(Builder& builder, const SceneBuildOptions& options, std::uint32_t terrain_id) {
  if (options.terrain_mesh != nullptr && options.far_base.terrain_mesh != nullptr) {
    if (options.progress) options.progress("far ground", 0.0);
    builder.add_far_base(terrain_id);
  }
  builder.scene().loas.push_back({"G0", "original buildings"});
}

// What follows the lists: the far ground, then the LoAs (their cells: options.block_cells,
// else computed from `model`), each with the landmarks again.
void add_far_ground_and_loas(Builder& builder, const SceneBuildOptions& options,
                             std::uint32_t terrain_id, const CityModel& model, const Lists& lists) {
  add_far_ground(builder, options, terrain_id);
  if (!options.build_loas) return;
  for (const CellLevel& level : kCellLevels) {
    if (options.progress) options.progress(level.name, 0.0);
    builder.scene().loas.push_back({level.name, level.description});
    const std::vector<BlockCell> computed =
        options.block_cells != nullptr
            ? std::vector<BlockCell>{}
            : build_block_cells(model.streets, model.buildings, model.areas, level.major_only);
    const std::vector<BlockCell>& cells = options.block_cells == nullptr ? computed
                                          : level.major_only             ? options.block_cells->g2
                                                                         : options.block_cells->g1;
    builder.add_cells(cells, level.name, level.kind);
    // Landmarks survive every LoA: the same feature id, drawn again in this layer.
    for (const auto& [building, id] : lists.landmark_ids)
      builder.add_building(*building, level.name, id);
    std::vector<std::uint32_t> point_ids = lists.point_ids;
    for (std::size_t i = 0; i < point_ids.size(); ++i)
      builder.add_landmark_point(model.landmarks[i], level.name, point_ids[i]);
  }
}

// build_scene; `release`: the model itself, released as it is taken in (null: kept).
Result<BakedScene> build_scene_from(const CityModel& model, CityModel* release,
                                    const SceneBuildOptions& options_in, ImportReport& report) {
  if (!(options_in.tile_size_m > 0.0)) return Error{"scene build: tile_size_m must be positive"};
  if (options_in.build_loas && options_in.block_cells == nullptr) release = nullptr;
  const FlatGround flat = options_in.flat_ground ? *options_in.flat_ground : flat_ground_of(model);
  const SceneBuildOptions options = with_ground(options_in, flat);
  Builder builder(options, report);
  auto progress = [&](const char* step, double f) {
    if (options.progress) options.progress(step, f);
  };
  const std::uint32_t terrain_id = add_ground(builder, options, flat);
  const Lists lists =
      add_lists(builder, model, release, progress, [](std::size_t, const Ordinal&) {});
  add_far_ground_and_loas(builder, options, terrain_id, model, lists);
  return builder.finish();
}

}  // namespace

Result<BakedScene> build_scene(const CityModel& model, const SceneBuildOptions& options,
                               ImportReport& report) {
  return build_scene_from(model, nullptr, options, report);
}

Result<BakedScene> build_scene(CityModel&& model, const SceneBuildOptions& options,
                               ImportReport& report) {
  return build_scene_from(model, &model, options, report);
}

}  // namespace berann::bake

namespace berann::bake {

Result<FeatureRows> build_feature_rows(CityModel&& model, const SceneBuildOptions& options_in,
                                       ImportReport& report) {
  if (!(options_in.tile_size_m > 0.0)) return Error{"scene build: tile_size_m must be positive"};
  if (!options_in.flat_ground) return Error{"feature rows: the flat ground is the table's"};
  SceneBuildOptions options = with_ground(options_in, *options_in.flat_ground);
  options.owns = [](int, int) { return false; };
  options.progress = nullptr;
  Builder builder(options, report);
  FeatureRows out;
  std::uint32_t first = 1;
  const auto item = [&](std::size_t list, const Ordinal& ordinal) {
    const auto end = static_cast<std::uint32_t>(builder.scene().features.size());
    out.lists[list].push_back({ordinal, first, end});
    first = end;
  };
  (void)add_lists(
      builder, model, &model, [](const char*, double) {}, item);
  out.rows = builder.finish();
  return out;
}

FeatureRow feature_row(const BakedScene& scene, std::uint32_t id) {
  FeatureRow row;
  const SceneFeature& f = scene.features[id];
  row.feature = f;
  row.kind = scene.text->kind(f.kind_index);
  row.name = scene.text->view(f.name_text);
  row.source = scene.source_id(f);
  row.bounds = scene.feature_bounds[id];
  row.shape = scene.feature_shapes[id];
  // The labels are in their features' order.
  const auto first =
      std::lower_bound(scene.labels.begin(), scene.labels.end(), id,
                       [](const SceneLabel& l, std::uint32_t at) { return l.feature_id < at; });
  for (auto it = first; it != scene.labels.end() && it->feature_id == id; ++it)
    row.labels.push_back(*it);
  return row;
}

Result<BakedScene> stream_feature_table(const std::vector<NextFeatureItem>& regions,
                                        const SceneBuildOptions& options_in, ImportReport& report,
                                        const FeatureRowSink& row_out) {
  if (!(options_in.tile_size_m > 0.0)) return Error{"scene build: tile_size_m must be positive"};
  if (!options_in.flat_ground) return Error{"feature table: no flat ground given"};
  if (options_in.build_loas && options_in.block_cells == nullptr && !options_in.next_block_cell)
    return Error{"feature table: the LoAs' block cells are not given"};
  SceneBuildOptions options = with_ground(options_in, *options_in.flat_ground);
  options.owns = [](int, int) { return false; };
  // The table's kinds, as a builder's text holds them.
  SceneText kinds;
  const auto row = [&](const FeatureRow& r) -> Status {
    if (add_kind_or_warn(kinds, r.kind, r.source, report, options.count_features))
      return row_out(r);
    FeatureRow dropped = r;
    dropped.kind.clear();
    return row_out(dropped);
  };
  const auto hand_on = [&](const BakedScene& part) -> Status {
    for (std::uint32_t id = 1; id < part.features.size(); ++id)
      if (Status s = row(feature_row(part, id)); !s.ok()) return s;
    return ok_status();
  };
  // The terrain or the flat ground first (nothing meshed: no cell owned).
  TessellationStats ground_stats;
  {
    Builder ground(options, report);
    (void)add_ground(ground, options, *options.flat_ground);
    const BakedScene part = ground.finish();
    ground_stats = part.tessellation;
    if (Status s = hand_on(part); !s.ok()) return s.error();
  }
  // Each list in turn: the regions' items merged by ordinal (each region's in order).
  using Head = std::pair<Ordinal, std::size_t>;  // the next item's ordinal, its region
  std::vector<FeatureItem> next(regions.size());
  for (std::size_t list = 0; list < FeatureRows::kLists; ++list) {
    std::priority_queue<Head, std::vector<Head>, std::greater<Head>> heads;
    const auto read = [&](std::size_t r) -> Status {
      auto more = regions[r](list, next[r]);
      if (!more.ok()) return more.error();
      if (*more) heads.emplace(next[r].ordinal, r);
      return ok_status();
    };
    for (std::size_t r = 0; r < regions.size(); ++r)
      if (Status s = read(r); !s.ok()) return s.error();
    while (!heads.empty()) {
      const std::size_t r = heads.top().second;
      heads.pop();
      for (const FeatureRow& item_row : next[r].rows)
        if (Status s = row(item_row); !s.ok()) return s.error();
      if (Status s = read(r); !s.ok()) return s.error();
    }
  }
  // The far ground (no terrain id: nothing is meshed), then the LoAs' cells, a builder for
  // each kCellRowsAtOnce of them (their rows' ids are the sink's), no landmark drawn again:
  // nothing is meshed.
  Builder tail(options, report);
  add_far_ground(tail, options, 0);
  BakedScene rest = tail.finish();
  if (Status s = hand_on(rest); !s.ok()) return s.error();
  rest.features.resize(1), rest.source_ids.resize(1);
  rest.feature_bounds.resize(1), rest.feature_shapes.resize(1);
  rest.tessellation.merge(ground_stats);
  if (!options.build_loas) return rest;
  NextBlockCell next_cell = options.next_block_cell;
  if (!next_cell)
    next_cell = [sets = options.block_cells, at = std::array<std::size_t, 2>{}](
                    std::size_t level, BlockCell& cell) mutable -> Result<bool> {
      const std::vector<BlockCell>& all = level == 0 ? sets->g1 : sets->g2;
      if (at[level] == all.size()) return false;
      cell = all[at[level]++];
      return true;
    };
  for (std::size_t l = 0; l < kCellLevels.size(); ++l) {
    const CellLevel& level = kCellLevels[l];
    if (options.progress) options.progress(level.name, 0.0);
    rest.loas.push_back({level.name, level.description});
    for (bool more = true; more;) {
      std::vector<BlockCell> cells;
      while (cells.size() < kCellRowsAtOnce) {
        BlockCell cell;
        auto got = next_cell(l, cell);
        if (!got.ok()) return got.error();
        if (!(more = *got)) break;
        cells.push_back(std::move(cell));
      }
      Builder part(options, report);
      part.add_cells(cells, level.name, level.kind);
      const BakedScene rows = part.finish();
      rest.tessellation.merge(rows.tessellation);
      if (Status s = hand_on(rows); !s.ok()) return s.error();
    }
  }
  return rest;
}

Result<BakedScene> assemble_feature_table(const std::vector<NextFeatureItem>& regions,
                                          std::size_t rows, const SceneBuildOptions& options,
                                          ImportReport& report) {
  SceneBuildOptions table_options = options;
  table_options.owns = [](int, int) { return false; };
  Builder builder(table_options, report);
  std::size_t cells = 0;
  if (options.build_loas && options.block_cells != nullptr)
    cells = options.block_cells->g1.size() + options.block_cells->g2.size();
  builder.reserve(rows + cells + 4);
  auto rest = stream_feature_table(regions, options, report, [&](const FeatureRow& row) {
    builder.add_row(row);
    return ok_status();
  });
  if (!rest.ok()) return rest.error();
  BakedScene table = builder.finish();
  table.loas = std::move(rest->loas);
  table.tessellation = rest->tessellation;
  return table;
}

}  // namespace berann::bake
