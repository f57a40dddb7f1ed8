#include "bake/scene/feature_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>

#include <glm/common.hpp>

#include "bake/fnv_hash.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/osm/osm_tags.hpp"
#include "bake/scene/tile_meshes.hpp"

namespace berann::bake::scene_features {

namespace {

// A block cell follows the ground where it varies by more than kCellDrapeM under its outline
// (sampled every kCellGroundSampleM), its walls reaching kCellSinkM below it.
constexpr double kCellDrapeM = 1.0;
constexpr double kCellGroundSampleM = 10.0;
constexpr double kCellSinkM = 2.0;

// Stacking of flat ground features above the terrain (m), so they never z-fight.
constexpr double kWaterOffsetM = 0.05;
constexpr double kGreenOffsetM = 0.10;
constexpr double kWaterwayOffsetM = 0.15;
constexpr double kStreetOffsetM = 0.20;
constexpr double kRailOffsetM = 0.25;
constexpr double kBridgeDeckPerLayerM = 6.0;
constexpr double kLandmarkPointSideM = 8.0;

// A hash of a polygon's rings (fnv_hash.hpp), added to `h`.
void hash_polygon(std::uint64_t& h, const Polygon& p) {
  fnv::points(h, p.outer);
  fnv::value(h, p.holes.size());
  for (const Ring& hole : p.holes) fnv::points(h, hole);
}

// A part's outline, heights and roof shape, added to `h`.
void hash_part(std::uint64_t& h, const BuildingPart& part) {
  hash_polygon(h, part.footprint);
  fnv::value(h, part.min_height_m);
  fnv::value(h, part.height_m);
  fnv::text(h, part.roof_shape);
}

// What a building is built from: its parts (outlines, heights, roof shapes) and surfaces.
std::uint64_t building_shape(const Building& b) {
  std::uint64_t h = fnv::kOffset;
  fnv::value(h, b.parts.size());
  for (const BuildingPart& part : b.parts) hash_part(h, part);
  fnv::value(h, b.surfaces.size());
  fnv::bytes(h, b.surfaces.data(), b.surfaces.size() * sizeof(Triangle));
  return h;
}

std::uint64_t line_shape(const std::vector<glm::dvec2>& line, double width_m, int layer = 0) {
  std::uint64_t h = fnv::kOffset;
  fnv::points(h, line);
  fnv::value(h, width_m);
  fnv::value(h, layer);
  return h;
}

std::uint64_t polygon_shape(const Polygon& p, double height_m = 0.0) {
  std::uint64_t h = fnv::kOffset;
  hash_polygon(h, p);
  fnv::value(h, height_m);
  return h;
}

std::string kind_of(const Building& b) {
  if (const auto it = b.tags.find("landmark"); it != b.tags.end()) return it->second;
  if (const auto it = b.tags.find("building"); it != b.tags.end()) return it->second;
  return "building";
}

}  // namespace

BakedScene Builder::finish() {
  for (auto& [key, tile] : tiles_) {
    if (!tile.mesh.vertices.empty()) scene_.tiles.push_back(std::move(tile));
  }
  return std::move(scene_);
}

std::optional<std::uint16_t> add_kind_or_warn(SceneText& text, const std::string& kind,
                                              const std::string& source, ImportReport& report,
                                              bool count) {
  const std::optional<std::uint16_t> index = text.add_kind(kind);
  if (!index && count) {
    report.count("warning:kind");
    report.warn(source + ": kind \"" + kind + "\" dropped (a scene holds " +
                std::to_string(SceneText::kMaxKinds) + " kinds)");
  }
  return index;
}

std::uint32_t Builder::add_feature(FeatureClass cls, std::string kind, std::string name,
                                   double height_m, bool landmark, glm::dvec3 centroid,
                                   std::string source, const Bounds2& bounds, std::uint64_t shape) {
  SceneFeature f;
  f.id = static_cast<std::uint32_t>(scene_.features.size());
  f.feature_class = cls;
  f.kind_index =
      add_kind_or_warn(*scene_.text, kind, source, report_, options_.count_features).value_or(0);
  f.name_text = scene_.text->add(name);
  f.height_m = static_cast<float>(height_m);
  f.landmark = landmark;
  f.centroid_enu = glm::vec3(centroid);
  scene_.source_ids.push_back(scene_.text->add(source));
  scene_.feature_bounds.push_back(bounds);
  scene_.feature_shapes.push_back(shape);
  scene_.features.push_back(std::move(f));
  return scene_.features.back().id;
}

std::uint32_t Builder::add_row(const FeatureRow& row) {
  const SceneFeature& f = row.feature;
  const std::uint32_t id = add_feature(f.feature_class, row.kind, row.name, f.height_m, f.landmark,
                                       f.centroid_enu, row.source, row.bounds, row.shape);
  scene_.features[id].area_m2 = f.area_m2;
  for (const SceneLabel& l : row.labels) scene_.labels.push_back({l.text, id, l.polyline_enu});
  return id;
}

// A feature this build does not mesh (SceneBuildOptions::meshes_only): its id, an empty row.
std::uint32_t Builder::skip_feature() {
  SceneFeature f;
  f.id = static_cast<std::uint32_t>(scene_.features.size());
  scene_.source_ids.emplace_back();
  scene_.feature_bounds.emplace_back();
  scene_.feature_shapes.push_back(0);
  scene_.features.push_back(f);
  return f.id;
}

bool Builder::owns(const glm::dvec2& at) const {
  if (!options_.owns) return true;
  const glm::ivec2 c = cell_of(at);
  return options_.owns(c.x, c.y);
}

// Whether any cell the rectangle [lo, hi] touches is owned.
bool Builder::owns_any(const glm::dvec2& lo, const glm::dvec2& hi) const {
  if (!options_.owns) return true;
  const glm::ivec2 a = cell_of(lo), b = cell_of(hi);
  for (int iy = a.y; iy <= b.y; ++iy)
    for (int ix = a.x; ix <= b.x; ++ix)
      if (options_.owns(ix, iy)) return true;
  return false;
}

MeshBuilder Builder::builder_for(const std::string& layer, const glm::dvec2& at, std::uint32_t id,
                                 FeatureClass cls) {
  BakedTile& tile = tile_at(layer, static_cast<int>(std::floor(at.x / options_.tile_size_m)),
                            static_cast<int>(std::floor(at.y / options_.tile_size_m)));
  MeshBuilder b(tile.mesh, &tile.class_params);
  b.set_feature(id, cls);
  return b;
}

double Builder::min_ground(const Polygon& p) const {
  double z = 1e300;
  for (const auto& q : p.outer) z = std::min(z, options_.ground(q));
  return z == 1e300 ? 0.0 : z;
}

// One building into `layer`; reuses `id` when given (landmarks in every LoA). `max_edge_m`
// below 0: the global budget.
std::uint32_t Builder::add_building(const Building& b, const std::string& layer, std::uint32_t id,
                                    double max_edge_m) {
  const double edge = max_edge_m < 0.0 ? options_.max_edge_m : max_edge_m;
  if (b.parts.empty()) return 0;
  double area = 0.0;
  glm::dvec2 centroid{0.0};
  for (const auto& part : b.parts) {
    const double a = polygon_area(part.footprint);
    centroid += a * polygon_centroid(part.footprint);
    area += a;
  }
  centroid = area > 0.0 ? centroid / area : polygon_centroid(b.parts.front().footprint);
  const bool fresh = id == 0;
  if (fresh && skips(owns(centroid))) return skip_feature();
  double base_z = 1e300;
  double top = 0.0;
  for (const auto& part : b.parts) {
    base_z = std::min(base_z, min_ground(part.footprint));
    top = std::max(top, part.height_m);
  }
  const Bounds2 bounds = footprint_bounds(b);
  if (fresh) {
    id = add_feature(FeatureClass::building, kind_of(b), b.name, top, b.landmark,
                     {centroid.x, centroid.y, base_z}, b.source_id, bounds, building_shape(b));
  }
  if (!owns(centroid)) return id;
  MeshBuilder out = builder_for(layer, centroid, id, FeatureClass::building);
  double baked_area = 0.0;
  if (!b.surfaces.empty()) {
    add_surfaces(b.surfaces, 0.0, edge, out, stats());
    baked_area = area;
  } else {
    for (const auto& part : b.parts) {
      auto a = add_extruded_part(part, base_z, edge, out, stats());
      if (!a.ok()) {
        report_.count("rejected:building_part:triangulation");
        report_.warn(b.source_id + ": " + a.error().message);
        continue;
      }
      baked_area += *a;
    }
  }
  if (fresh) scene_.features[id].area_m2 = static_cast<float>(baked_area);
  return id;
}

void Builder::add_landmark_point(const Landmark& l, const std::string& layer, std::uint32_t& id) {
  if (id == 0 && skips(owns(l.position))) {
    id = skip_feature();
    return;
  }
  const double z = options_.ground(l.position);
  if (id == 0) {
    const glm::dvec2 h(0.5 * kLandmarkPointSideM);
    id = add_feature(FeatureClass::landmark, l.kind, l.name, l.height_m, true,
                     {l.position.x, l.position.y, z}, l.source_id,
                     Bounds2{l.position - h, l.position + h}, line_shape({l.position}, l.height_m));
  }
  if (!owns(l.position)) return;
  BuildingPart part;
  const double h = 0.5 * kLandmarkPointSideM;
  part.footprint.outer = {l.position + glm::dvec2(-h, -h), l.position + glm::dvec2(h, -h),
                          l.position + glm::dvec2(h, h), l.position + glm::dvec2(-h, h)};
  part.height_m = l.height_m;
  MeshBuilder out = builder_for(layer, l.position, id, FeatureClass::landmark);
  (void)add_extruded_part(part, z, options_.max_edge_m, out, stats());
}

void Builder::add_area(const Area& a) {
  const glm::dvec2 c = polygon_centroid(a.polygon);
  const Bounds2 bounds = ring_bounds(a.polygon.outer);
  if (skips(wider_than_tile(bounds) ? owns_any(bounds.min, bounds.max) : owns(c))) {
    skip_feature();
    return;
  }
  const bool water = a.feature_class == FeatureClass::water;
  // Green spaces carry their leaf type in the kind: "wood:broadleaved".
  const std::string kind = a.leaf_type.empty() ? a.kind : a.kind + ":" + a.leaf_type;
  const std::uint32_t id =
      add_feature(a.feature_class, kind, a.name, 0.0, false, {c.x, c.y, options_.ground(c)},
                  a.source_id, bounds, polygon_shape(a.polygon));
  // An area wider or taller than a tile (the sea, a forest) is clipped to each cell's
  // square and draped there, piece by piece, so that a batch of cells or a tile job meshes
  // (and holds) only its cells' share of it; its area is the polygon's, the same in every
  // build. The rest goes whole into the tile of its centroid.
  const bool large = wider_than_tile(bounds);
  const double offset = water ? kWaterOffsetM : kGreenOffsetM;
  if (large) {
    scene_.features[id].area_m2 = static_cast<float>(polygon_area(a.polygon));
    for_each_owned_piece(a.polygon, bounds, [&](const Polygon& piece, glm::dvec2 at) {
      MeshBuilder out = builder_for(kBaseLayer, at, id, a.feature_class);
      auto area =
          add_draped_polygon(piece, options_.ground, offset, options_.max_edge_m, out, stats());
      if (!area.ok()) {
        report_.count("rejected:area:triangulation");
        report_.warn(a.source_id + " (cell at " + std::to_string(at.x) + "," +
                     std::to_string(at.y) + "): " + area.error().message);
      }
    });
    return;
  }
  if (!owns(c)) return;
  MeshBuilder out = builder_for(kBaseLayer, c, id, a.feature_class);
  auto area =
      add_draped_polygon(a.polygon, options_.ground, offset, options_.max_edge_m, out, stats());
  if (!area.ok()) {
    report_.count("rejected:area:triangulation");
    report_.warn(a.source_id + ": " + area.error().message);
    return;
  }
  scene_.features[id].area_m2 = static_cast<float>(*area);
}

void Builder::add_street(const Street& s) {
  const bool rail = s.street_class == StreetClass::rail;
  const glm::dvec2 mid = s.centerline[s.centerline.size() / 2];
  const FeatureClass cls = rail ? FeatureClass::railway : FeatureClass::street;
  std::string kind = osm::street_class_name(s.street_class);
  if (s.bridge) kind += ":bridge";
  if (s.tunnel) kind += ":tunnel";
  const Bounds2 line = ring_bounds(s.centerline);
  const glm::dvec2 lo = line.min, hi = line.max;
  const glm::dvec2 margin(s.width_m + 1.0);  // the ribbon's half width, its joins
  if (skips(!s.tunnel && owns_any(lo - margin, hi + margin))) {
    skip_feature();
    return;
  }
  const std::uint32_t id =
      add_feature(cls, kind, s.name, 0.0, false, {mid.x, mid.y, options_.ground(mid)}, s.source_id,
                  Bounds2{lo - margin, hi + margin}, line_shape(s.centerline, s.width_m, s.layer));
  if (!s.name.empty() && !rail && !options_.meshes_only)
    scene_.labels.push_back({s.name, id, s.centerline});
  if (s.tunnel) {
    if (options_.count_features) report_.count("street:tunnel_not_drawn");
    return;  // underground: kept in the feature table and labels, not drawn
  }
  if (!owns_any(lo - margin, hi + margin)) return;
  const double offset =
      (rail ? kRailOffsetM : kStreetOffsetM) + (s.layer > 0 ? kBridgeDeckPerLayerM * s.layer : 0.0);
  // Split by tile like the terrain: a tile's square then holds exactly the street surface
  // inside it, which the runtime's street heights read per streamed tile.
  Mesh whole;
  std::vector<float> across;  // the ribbon's class parameter, -1 / +1
  MeshBuilder out(whole, &across);
  out.set_feature(id, cls);
  add_ribbon(s.centerline, s.width_m, options_.ground, offset, options_.max_edge_m, out, stats());
  add_split_by_tile(whole, id, cls, &across);
}

void Builder::add_waterway(const Waterway& w) {
  const glm::dvec2 mid = w.centerline[w.centerline.size() / 2];
  if (skips(owns(mid))) {
    skip_feature();
    return;
  }
  Bounds2 bounds = ring_bounds(w.centerline);
  bounds.min -= glm::dvec2(w.width_m), bounds.max += glm::dvec2(w.width_m);
  const std::uint32_t id = add_feature(FeatureClass::water, "waterway", w.name, 0.0, false,
                                       {mid.x, mid.y, options_.ground(mid)}, w.source_id, bounds,
                                       line_shape(w.centerline, w.width_m));
  if (!owns(mid)) return;
  MeshBuilder out = builder_for(kBaseLayer, mid, id, FeatureClass::water);
  add_ribbon(w.centerline, w.width_m, options_.ground, kWaterwayOffsetM, options_.max_edge_m, out,
             stats());
}

void Builder::add_cells(const std::vector<BlockCell>& cells, const std::string& layer,
                        const std::string& kind) {
  const auto budget = options_.loa_max_edge_m.find(layer);
  const double edge =
      budget == options_.loa_max_edge_m.end() ? options_.max_edge_m : budget->second;
  for (const BlockCell& cell : cells) {
    const Bounds2 bounds = ring_bounds(cell.polygon.outer);
    // Meshed in the cells its bounds reach (a large cell's pieces), else in its centroid's
    // (the draped one's, or the building's it stands for, which add_building computes
    // so): none owned, none meshed.
    const glm::dvec2 centroid = polygon_centroid(cell.polygon);
    const double cell_area = polygon_area(cell.polygon);
    if (skips(owns_any(bounds.min, bounds.max) || owns(centroid) ||
              owns(cell_area > 0.0 ? (cell_area * centroid) / cell_area : centroid))) {
      skip_feature();
      continue;
    }
    const bool large = wider_than_tile(bounds);
    // On a slope a prism on its lowest ground point sinks into the hill (a coarse block
    // across 50 m of Monaco's hillside: its roof below the ground, nothing drawn): where
    // the ground under the outline varies by more than kCellDrapeM the cell follows it.
    double ground_lo = 1e300, ground_hi = -1e300;
    for (const glm::dvec2& q : densify_ring(cell.polygon.outer, kCellGroundSampleM)) {
      const double z = options_.ground(q);
      ground_lo = std::min(ground_lo, z), ground_hi = std::max(ground_hi, z);
    }
    const bool drape = ground_hi - ground_lo > kCellDrapeM;
    std::uint32_t id = 0;
    if (!large && !drape) {
      Building b;
      b.source_id = "loa:" + layer;
      b.parts.push_back({cell.polygon, 0.0, cell.height_m, ""});
      b.tags["building"] = kind;
      id = add_building(b, layer, 0, edge);
    } else {
      const double base_z = std::min(ground_lo, min_ground(cell.polygon));
      const glm::dvec2 c = polygon_centroid(cell.polygon);
      id = add_feature(FeatureClass::building, kind, "", cell.height_m, false, {c.x, c.y, base_z},
                       "loa:" + layer, bounds, polygon_shape(cell.polygon, cell.height_m));
      const auto mesh = [&](const Polygon& piece, glm::dvec2 at) -> Result<double> {
        MeshBuilder out = builder_for(layer, at, id, FeatureClass::building);
        auto area =
            drape ? add_draped_prism(piece, options_.ground, cell.height_m, kCellSinkM, edge, out,
                                     stats())
                  : add_extruded_part({piece, 0.0, cell.height_m, ""}, base_z, edge, out, stats());
        if (!area.ok()) report_.count("rejected:building_part:triangulation");
        return area;
      };
      if (large) {
        // A cell wider or taller than a tile (a coarse block of the major streets): clipped
        // to each cell's square as the large areas are, every piece on the whole cell's
        // base (or its ground), so the runtime streams it with the tiles it covers (whole,
        // it would stand in the tile of its centroid and vanish with it); the pieces' cut
        // walls stand inside.
        scene_.features[id].area_m2 = static_cast<float>(polygon_area(cell.polygon));
        for_each_owned_piece(cell.polygon, bounds,
                             [&](const Polygon& piece, glm::dvec2 at) { (void)mesh(piece, at); });
      } else if (owns(c)) {
        auto area = mesh(cell.polygon, c);
        if (area.ok()) scene_.features[id].area_m2 = static_cast<float>(*area);
      }
    }
    if (id != 0 && options_.count_features) report_.count("loa:" + layer + ":cells");
  }
}

std::uint32_t Builder::add_terrain(const Mesh& terrain) {
  const std::uint32_t id =
      add_feature(FeatureClass::terrain, "dem", "", 0.0, false, glm::dvec3(0.0), "dem",
                  Bounds2{glm::dvec2(-1e300), glm::dvec2(1e300)}, 0);
  add_split_by_tile(terrain, id, FeatureClass::terrain);
  return id;
}

// The far ground: every base tile again as kFarBaseLayer, its terrain from the far mesh
// (split by triangle centroid as the fine one: build_far_terrain_mesh makes that cover
// each tile's ground exactly as the fine mesh does), everything else copied and
// moved from the fine ground onto the far mesh's height, then a skirt hanging skirt_m
// down from each border edge of the far terrain, facing out: where a fine neighbour's
// vertices between two far ones lie off the far edge, the skirt fills the gap.
void Builder::add_far_base(std::uint32_t terrain_id) {
  const SceneBuildOptions::FarBase& far = options_.far_base;
  std::vector<std::pair<int, int>> cells;
  for (const auto& [key, tile] : tiles_)
    if (std::get<0>(key) == kBaseLayer) cells.emplace_back(std::get<1>(key), std::get<2>(key));
  for (const auto& [ix, iy] : cells) {
    BakedTile& out = tile_at(kFarBaseLayer, ix, iy);
    MeshBuilder b(out.mesh, &out.class_params);
    copy_onto_far_ground(tiles_[{kBaseLayer, ix, iy}], options_.ground, far.ground, b);
  }
  add_split_by_tile(*far.terrain_mesh, terrain_id, FeatureClass::terrain, nullptr, kFarBaseLayer);
  for (auto& [key, tile] : tiles_)
    if (std::get<0>(key) == kFarBaseLayer) add_skirt(tile, far.skirt_m);
}

BakedTile& Builder::tile_at(const std::string& layer, int ix, int iy) {
  BakedTile& tile = tiles_[{layer, ix, iy}];
  if (tile.layer.empty()) {
    tile.layer = layer;
    tile.ix = ix;
    tile.iy = iy;
    tile.mesh.origin_enu = {ix * options_.tile_size_m, iy * options_.tile_size_m, 0.0};
  }
  return tile;
}

// A mesh larger than a tile (the DEM, the sea, a forest) split by triangle centroid into
// the base tiles, so no tile holds a whole city's worth of one feature and the runtime
// streams it with the rest.
// `class_params`: per vertex of `mesh` (the streets' -1 / +1 across), or null (0 each).
void Builder::add_split_by_tile(const Mesh& mesh, std::uint32_t id, FeatureClass cls,
                                const std::vector<float>* class_params, const char* layer) {
  for (const auto& [key, triangles] :
       triangles_by_cell(mesh, options_.tile_size_m, options_.owns)) {
    const glm::dvec2 at{(key.first + 0.5) * options_.tile_size_m,
                        (key.second + 0.5) * options_.tile_size_m};
    MeshBuilder out = builder_for(layer, at, id, cls);
    copy_triangles(mesh, triangles, class_params, out);
  }
}

// Without a DEM: a flat ground sheet over the extent, one grid per tile, cells no longer
// than max_edge_m so it bends with the panorama like everything on it.
void Builder::add_flat_ground(const Bounds2& extent, double z_m) {
  const std::uint32_t id = add_feature(FeatureClass::ground, "ground", "", 0.0, false,
                                       glm::dvec3(0.0), "extent", extent, 0);
  const double size = options_.tile_size_m;
  const double cell = options_.max_edge_m > 0.0 ? options_.max_edge_m : size;
  for (int iy = static_cast<int>(std::floor(extent.min.y / size)); iy * size < extent.max.y; ++iy) {
    for (int ix = static_cast<int>(std::floor(extent.min.x / size)); ix * size < extent.max.x;
         ++ix) {
      const glm::dvec2 lo = glm::max(extent.min, glm::dvec2(ix * size, iy * size));
      const glm::dvec2 hi = glm::min(extent.max, glm::dvec2((ix + 1) * size, (iy + 1) * size));
      if (hi.x <= lo.x || hi.y <= lo.y) continue;
      if (options_.owns && !options_.owns(ix, iy)) continue;
      MeshBuilder out = builder_for(kBaseLayer, 0.5 * (lo + hi), id, FeatureClass::ground);
      add_ground_grid(lo, hi, cell, z_m, out);
    }
  }
}

}  // namespace berann::bake::scene_features

namespace berann::bake {

std::uint64_t building_part_shape(const BuildingPart& part) {
  std::uint64_t h = fnv::kOffset;
  scene_features::hash_part(h, part);
  return h;
}

}  // namespace berann::bake
