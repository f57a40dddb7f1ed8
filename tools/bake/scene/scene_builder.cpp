#include "bake/scene/scene_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <map>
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

using scene_features::Builder;
using scene_features::kFlatGroundZ;

// Without a DEM the ground is flat: at 0 m, or under the city models, which stand at their
// real heights (tags["base_z_m"], a building's lowest point; 400-600 m in a Swiss city): the
// 10th percentile of their bases, so a few sunken or floating buildings do not move it.
FlatGround flat_ground_of(const CityModel& model) {
  FlatGround flat;
  for (const Street& s : model.streets) {
    for (const auto& p : s.centerline) flat.extent.add(p);
  }
  std::vector<double> bases;
  for (const Building& b : model.buildings) {
    for (const auto& part : b.parts) {
      for (const auto& p : part.footprint.outer) flat.extent.add(p);
    }
    const auto it = b.tags.find("base_z_m");
    if (it == b.tags.end()) continue;
    char* end = nullptr;
    const double z = std::strtod(it->second.c_str(), &end);
    if (end != it->second.c_str() && std::isfinite(z)) bases.push_back(z);
  }
  if (bases.empty()) return flat;
  const auto at = bases.begin() + static_cast<std::ptrdiff_t>(bases.size() / 10);
  std::nth_element(bases.begin(), at, bases.end());
  flat.z_m = *at;
  return flat;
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

// build_scene; `release`: the model itself, released as it is taken in (null: kept).
Result<BakedScene> build_scene_from(const CityModel& model, CityModel* release,
                                    const SceneBuildOptions& options_in, ImportReport& report) {
  if (!(options_in.tile_size_m > 0.0)) return Error{"scene build: tile_size_m must be positive"};
  if (options_in.build_loas && options_in.block_cells == nullptr) release = nullptr;
  SceneBuildOptions options = options_in;
  const FlatGround flat = options.flat_ground ? *options.flat_ground : flat_ground_of(model);
  if (!options.ground && options.terrain_mesh == nullptr) {
    // Streets, areas and landmarks stand on the flat ground too.
    options.ground = [z = flat.z_m](const glm::dvec2&) { return z; };
  }
  Builder builder(options, report);
  auto progress = [&](const char* step, double f) {
    if (options.progress) options.progress(step, f);
  };
  progress("terrain", 0.0);
  std::uint32_t terrain_id = 0;
  if (options.terrain_mesh != nullptr) {
    terrain_id = builder.add_terrain(*options.terrain_mesh);
  } else if (!flat.extent.empty()) {
    builder.add_flat_ground(flat.extent, flat.z_m + kFlatGroundZ);
  }
  progress("areas", 0.0);
  for (const Area& a : model.areas) builder.add_area(a);
  for (const Waterway& w : model.waterways) builder.add_waterway(w);
  if (release != nullptr) release->areas = {}, release->waterways = {};
  progress("streets", 0.0);
  for (const Street& s : model.streets) builder.add_street(s);
  if (release != nullptr) release->streets = {};
  // The landmarks, drawn again in every LoA (where the model is released, kept apart).
  std::vector<Building> kept_landmarks;
  std::vector<std::uint32_t> kept_ids;
  std::vector<std::pair<const Building*, std::uint32_t>> landmark_ids;  // building, id
  const std::size_t n = model.buildings.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Building& b = model.buildings[i];
    const std::uint32_t id = builder.add_building(b, "G0", 0);
    if (b.landmark && id != 0) {
      if (release != nullptr) {
        kept_landmarks.push_back(b);
        kept_ids.push_back(id);
      } else {
        landmark_ids.emplace_back(&b, id);
      }
    }
    if (release != nullptr) release->buildings[i] = Building{};
    if (i % 500 == 0) progress("buildings", static_cast<double>(i) / std::max<std::size_t>(n, 1));
  }
  if (release != nullptr) {
    release->buildings = {};
    for (std::size_t k = 0; k < kept_landmarks.size(); ++k)
      landmark_ids.emplace_back(&kept_landmarks[k], kept_ids[k]);
  }
  progress("buildings", 1.0);
  std::vector<std::uint32_t> point_ids(model.landmarks.size(), 0);
  for (std::size_t i = 0; i < model.landmarks.size(); ++i) {
    builder.add_landmark_point(model.landmarks[i], "G0", point_ids[i]);
  }
  if (options.terrain_mesh != nullptr && options.far_base.terrain_mesh != nullptr) {
    progress("far ground", 0.0);
    builder.add_far_base(terrain_id);
  }
  builder.scene().loas.push_back({"G0", "original buildings"});
  if (options.build_loas) {
    struct Level {
      const char* name;
      const char* description;
      bool major_only;
    };
    for (const Level& level : {Level{"G1", "building-block cells", false},
                               Level{"G2", "coarse cells of the major streets", true}}) {
      progress(level.name, 0.0);
      builder.scene().loas.push_back({level.name, level.description});
      const std::vector<BlockCell> computed =
          options.block_cells != nullptr
              ? std::vector<BlockCell>{}
              : build_block_cells(model.streets, model.buildings, model.areas, level.major_only);
      const std::vector<BlockCell>& cells = options.block_cells == nullptr ? computed
                                            : level.major_only             ? options.block_cells->g2
                                                               : options.block_cells->g1;
      builder.add_cells(cells, level.name, level.major_only ? "coarse_cell" : "block");
      // Landmarks survive every LoA: the same feature id, drawn again in this layer.
      for (const auto& [building, id] : landmark_ids)
        builder.add_building(*building, level.name, id);
      for (std::size_t i = 0; i < model.landmarks.size(); ++i) {
        builder.add_landmark_point(model.landmarks[i], level.name, point_ids[i]);
      }
    }
  }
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
