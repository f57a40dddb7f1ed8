#include "bake/bake_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>

#include <berann/core/file_io.hpp>
#include <berann/geo/route_file.hpp>
#include "bake/cells/cell_batches.hpp"
#include "bake/geometry/bounds_grid.hpp"
#include "bake/geometry/corridor.hpp"
#include "bake/geometry/polygon_math.hpp"
#include "bake/labels/glyph_atlas.hpp"
#include "bake/osm/coastline.hpp"
#include "bake/osm/osm_import.hpp"
#include "bake/scene/scene_builder.hpp"

#if __has_include("bake/citymodel/city_model_import.hpp")
#include "bake/citymodel/city_model_import.hpp"
#define BERANN_BAKE_HAS_CITYMODEL 1
#endif
#if __has_include("bake/dem/srtm.hpp")
#include "bake/dem/srtm.hpp"
#include "bake/dem/terrain_grid.hpp"
#define BERANN_BAKE_HAS_DEM 1
#endif

namespace berann::bake {

Bounds2 feature_extent(const Building& b) {
  return footprint_bounds(b);
}
Bounds2 feature_extent(const Street& s) {
  return ring_bounds(s.centerline);
}
Bounds2 feature_extent(const Waterway& w) {
  return ring_bounds(w.centerline);
}
Bounds2 feature_extent(const Area& a) {
  return ring_bounds(a.polygon.outer);
}
Bounds2 feature_extent(const Landmark& l) {
  return Bounds2{l.position, l.position};
}

Bounds2 model_bounds(const CityModel& model) {
  Bounds2 b;
  for (const auto& bl : model.buildings) {
    for (const auto& p : bl.parts) {
      for (const auto& q : p.footprint.outer) b.add(q);
    }
  }
  for (const auto& s : model.streets) {
    for (const auto& q : s.centerline) b.add(q);
  }
  for (const auto& a : model.areas) {
    for (const auto& q : a.polygon.outer) b.add(q);
  }
  return b;
}

namespace {

// A region's share of the model: what reaches into `region`, in the model's order.
void keep_region(CityModel& model, const Region& region, ImportReport& report) {
  const auto outside = [&](const Bounds2& b) {
    if (region.overlaps(b)) return false;
    report.count("outside_region");
    return true;
  };
  const auto out = [&](const auto& feature) { return outside(feature_extent(feature)); };
  std::erase_if(model.buildings, out);
  std::erase_if(model.streets, out);
  std::erase_if(model.waterways, out);
  std::erase_if(model.areas, out);
  std::erase_if(model.landmarks, out);
}

#ifdef BERANN_BAKE_HAS_CITYMODEL
// City model file i: its buildings, their ordinals (after the OSM buildings, by file), and its
// extent (their footprints' bounds).
Status read_city_model(const BakeInputs& in, const LocalFrame& frame, std::size_t i,
                       ImportReport& report, std::vector<Building>& buildings, Bounds2& extent) {
  CityModelOptions options;
  options.crs_if_missing = in.city_model_crs;
  options.axis_order = in.city_model_axis_order;
  auto read = import_city_model(in.city_model_paths[i], frame, report, options);
  if (!read.ok()) return read.error();
  buildings = std::move(read).value();
  for (std::size_t k = 0; k < buildings.size(); ++k)
    buildings[k].ordinal = {ordinal_phase(2) | (std::uint64_t(i) << 32) | k, 0};
  extent = Bounds2{};
  for (const Building& b : buildings) {
    const Bounds2 f = footprint_bounds(b);
    if (!f.empty()) extent.add(f.min), extent.add(f.max);
  }
  return ok_status();
}

// The files in order, each replacing the buildings before it (OSM's and earlier files')
// whose centroid lies in its extent: a building stays where no later file's extent holds it.
// A region's bake, with the whole input's extents (SceneTerms), reads only the files reaching
// into it: the others' buildings would all be left outside it.
Status add_city_models(const BakeInputs& in, const LocalFrame& frame, CityModel& model,
                       ImportReport& report, std::vector<Bounds2>& extents) {
  const std::vector<Bounds2> none;
  const std::vector<Bounds2>& planned = in.terms ? in.terms->city_model_extents : none;
  const bool known = in.region && planned.size() == in.city_model_paths.size();
  extents.clear();
  std::vector<std::vector<Building>> files(in.city_model_paths.size());
  for (std::size_t i = 0; i < in.city_model_paths.size(); ++i) {
    std::vector<Building>& buildings = files[i];
    Bounds2 extent;
    if (known && !in.region->overlaps(planned[i])) {
      extent = planned[i];
      report.count("citymodel_file_outside_region");
    } else {
      if (Status s = read_city_model(in, frame, i, report, buildings, extent); !s.ok()) return s;
      if (known && (extent.min != planned[i].min || extent.max != planned[i].max))
        return Error{in.city_model_paths[i] + ": its extent is not the plan's"};
    }
    extents.push_back(extent);
  }
  // The extents in a grid of cells about their median size: the last file holding a point.
  std::vector<double> sides;
  for (const Bounds2& e : extents)
    if (!e.empty()) sides.push_back(std::max(e.max.x - e.min.x, e.max.y - e.min.y));
  if (!sides.empty())
    std::nth_element(sides.begin(), sides.begin() + std::ptrdiff_t(sides.size() / 2), sides.end());
  const BoundsGrid index(extents, sides.empty() ? 1.0 : std::max(100.0, sides[sides.size() / 2]));
  const auto last_holding = [&](const glm::dvec2& p) {
    std::ptrdiff_t last = -1;
    index.visit(p, [&](std::size_t i) {
      const Bounds2& e = extents[i];
      if (p.x >= e.min.x && p.x <= e.max.x && p.y >= e.min.y && p.y <= e.max.y)
        last = std::ptrdiff_t(i);
      return false;
    });
    return last;
  };
  std::vector<Building> kept;
  // The buildings of `from` (OSM's: -1, else file `from`) that no later file replaces.
  const auto keep = [&](std::vector<Building>& buildings, std::ptrdiff_t from) {
    for (Building& b : buildings) {
      const glm::dvec2 c =
          b.parts.empty() ? glm::dvec2(0.0) : polygon_centroid(b.parts.front().footprint);
      if (last_holding(c) > from) {
        report.count("osm_building_replaced_by_city_model");
      } else {
        kept.push_back(std::move(b));
      }
    }
    buildings = {};
  };
  keep(model.buildings, -1);
  for (std::size_t i = 0; i < files.size(); ++i) keep(files[i], std::ptrdiff_t(i));
  model.buildings = std::move(kept);
  return ok_status();
}
#endif

#ifdef BERANN_BAKE_HAS_DEM
// The far ground's terrain: every k-th grid point, k the most whole steps of the fine
// spacing within the edge budget from the nearest coarse zone's start on (the G1 cells'),
// where the stylization zones and the streamer draw it. The skirt reaches below the largest
// gap between the fine grid and the far mesh, plus the sag the far budget allows there.
// Returns drawn_from_m 0 where the budget allows no k >= 2 (no coarse zones, a fine budget).
BakedScene::FarBase far_ground(const TerrainGrid& fine, const TessellationBudget& budget,
                               double tile_m, TerrainGrid& grid, Mesh& mesh,
                               SceneBuildOptions& options) {
  BakedScene::FarBase far;
  const TessellationBudget::LoaEdge* nearest = nullptr;
  for (const auto& e : budget.loa_edges)
    if (e.max_edge_m > 0.0 && (nearest == nullptr || e.nearest_m < nearest->nearest_m))
      nearest = &e;
  const double spacing = std::max(fine.spacing_x_m, fine.spacing_y_m);
  if (nearest == nullptr || !(spacing > 0.0)) return far;
  const int k = static_cast<int>(std::floor(nearest->max_edge_m / spacing + 1e-9));
  if (k < 2 || fine.columns <= k || fine.rows <= k) return far;
  grid = subsample_grid(fine, k);
  mesh = build_far_terrain_mesh(fine, k, tile_m, 0);
  double gap = 0.0;
  for (int j = 0; j < fine.rows; ++j)
    for (int i = 0; i < fine.columns; ++i) {
      const glm::dvec2 p = fine.origin + glm::dvec2(i * fine.spacing_x_m, j * fine.spacing_y_m);
      gap = std::max(gap, std::abs(double(fine.heights_m[std::size_t(j) * fine.columns + i]) -
                                   terrain_mesh_height_at(grid, p.x, p.y)));
    }
  const double sag = sag_m(nearest->max_edge_m, budget.curvature_per_m);
  far = {nearest->nearest_m, k * spacing, std::ceil((gap + sag + 0.5) * 10.0) / 10.0};
  const TerrainGrid* g = &grid;
  options.far_base.terrain_mesh = &mesh;
  options.far_base.ground = [g](const glm::dvec2& p) {
    return terrain_mesh_height_at(*g, p.x, p.y);
  };
  options.far_base.skirt_m = far.skirt_m;
  return far;
}
#endif

std::string class_name(FeatureClass c) {
  return std::string(feature_class_name(c));
}

}  // namespace

std::vector<std::string> preset_paths_of(const BakeInputs& in) {
  if (!in.preset_paths.empty()) return in.preset_paths;
  std::vector<std::string> presets = shipped_preset_paths(".");
  if (!std::filesystem::exists(presets.front())) presets = shipped_preset_paths(BERANN_SOURCE_DIR);
  return presets;
}

std::vector<std::string> shipped_preset_paths(const std::string& root) {
  std::vector<std::string> out;
  for (const char* name : {"degressive", "progressive", "view_angle_table"}) {
    out.push_back(root + "/routes/presets/" + name + ".json");
  }
  return out;
}

Result<std::vector<Bounds2>> city_model_extents(const BakeInputs& in, const LocalFrame& frame,
                                                ImportReport& report) {
  std::vector<Bounds2> extents;
#ifdef BERANN_BAKE_HAS_CITYMODEL
  for (std::size_t i = 0; i < in.city_model_paths.size(); ++i) {
    std::vector<Building> buildings;
    Bounds2 extent;
    if (Status s = read_city_model(in, frame, i, report, buildings, extent); !s.ok())
      return s.error();
    extents.push_back(extent);
  }
#else
  (void)frame, (void)report;
  if (!in.city_model_paths.empty())
    return Error{"this berann-bake was built without the city model importers"};
#endif
  return extents;
}

Result<BakeSetup> bake_setup(const BakeInputs& in) {
  BakeSetup setup;
  // Origin: the route's first point, else the OSM extent's centre, else the first city model's.
  Route route;
  if (!in.route_path.empty()) {
    auto r = load_route(in.route_path);
    if (!r.ok()) return r.error();
    if (r->points.empty()) return Error{in.route_path + ": route has no points"};
    route = std::move(r).value();
  }
  if (in.origin) {
    setup.origin = *in.origin;
  } else if (!route.points.empty()) {
    setup.origin = GeoPoint{route.points.front().lat_deg, route.points.front().lon_deg, 0.0};
  } else if (!in.osm_path.empty()) {
    auto c = osm_extent_center(in.osm_path);
    if (!c.ok()) return c.error();
    setup.origin = *c;
  } else if (!in.city_model_paths.empty()) {
#ifdef BERANN_BAKE_HAS_CITYMODEL
    CityModelOptions options;
    options.crs_if_missing = in.city_model_crs;
    options.axis_order = in.city_model_axis_order;
    auto extent = city_model_extent(in.city_model_paths.front(), options);
    if (!extent.ok()) return extent.error();
    setup.origin = extent->center();
    setup.origin.alt_m = 0.0;  // ENU z stays the models' orthometric height
#else
    return Error{"this berann-bake was built without the city model importers"};
#endif
  } else {
    return Error{"nothing to bake: give --osm (and optionally --citymodel, --dem, --route)"};
  }
  const LocalFrame frame(setup.origin);

  if (in.region && !in.terms) return Error{"a bake of a region needs the whole input's terms"};
  if (!(std::isfinite(in.corridor_m) && in.corridor_m > 0.0))
    return Error{"--corridor-m " + std::to_string(in.corridor_m) + ": a distance above 0 m"};
  if (!(std::isfinite(in.extent_m) && in.extent_m >= 0.0))
    return Error{"--extent-m " + std::to_string(in.extent_m) + ": a distance, 0 m or more"};
  if (!(in.halo_m >= kMinImportHaloM) || !(in.halo_m <= 1e6))
    return Error{"--halo-m " + std::to_string(in.halo_m) + ": at least " +
                 std::to_string(int(kMinImportHaloM)) +
                 " m (the widest street's reach), at most 1000 km"};
  if (!route.points.empty()) {
    const RoutePolyline line = to_enu_polyline(route, frame);
    if (line.pos_enu.size() >= 2)
      setup.corridor = std::make_shared<const Corridor>(line.pos_enu, in.corridor_m);
  } else if (in.extent_m > 0.0) {
    setup.corridor = std::make_shared<const Corridor>(
        Bounds2{glm::dvec2(-in.extent_m), glm::dvec2(in.extent_m)});
  }
  return setup;
}

Result<ImportedModel> import_clipped_model(const BakeInputs& in, const BakeSetup& setup,
                                           ImportReport& report) {
  auto progress = [&](const std::string& step, double f) {
    if (in.progress) in.progress(step, f);
  };
  const LocalFrame frame(setup.origin);
  ImportedModel out;
  CityModel& model = out.model;
  if (!in.osm_path.empty()) {
    progress("osm", 0.0);
    // What reaches within the halo of the corridor (and of a job's cells) is all the import
    // keeps: the rest is dropped as libosmium hands it over.
    OsmImportOptions osm = in.osm;
    if (setup.corridor) osm.regions.push_back(setup.corridor->reach(in.halo_m));
    if (in.region) osm.regions.push_back(*in.region);
    auto imported = import_osm(in.osm_path, frame, report, osm);
    if (!imported.ok()) return imported.error();
    model = std::move(imported->model);
    out.osm_regions = std::move(osm.regions);
    out.osm_relations = std::move(imported->relations);
    out.terms.osm_bounds = in.terms ? in.terms->osm_bounds : imported->considered_bounds;
    // The sea, where coastlines cross the data's extent (or the plan's, assembled once).
    if (!in.sea) out.sea = sea_polygons(imported->coastlines, out.terms.osm_bounds, report);
    const auto add_sea = [&](std::size_t index, const Polygon& p) {
      Area sea;
      sea.source_id = "osm:coastline";
      sea.ordinal = {ordinal_phase(1) | index, 0};  // after the OSM areas
      sea.feature_class = FeatureClass::water;
      sea.kind = "sea";
      sea.polygon = p;
      model.areas.push_back(std::move(sea));
    };
    if (in.sea) {
      for (const SeaPolygon& p : *in.sea) add_sea(p.index, p.polygon);
    } else {
      for (std::size_t i = 0; i < out.sea.size(); ++i) add_sea(i, out.sea[i]);
    }
    progress("osm", 1.0);
  }

  if (!in.city_model_paths.empty()) {
#ifdef BERANN_BAKE_HAS_CITYMODEL
    progress("citymodel", 0.0);
    if (Status s = add_city_models(in, frame, model, report, out.terms.city_model_extents); !s.ok())
      return s.error();
    progress("citymodel", 1.0);
#else
    return Error{"this berann-bake was built without the city model importers"};
#endif
  }
  if (setup.corridor) clip_model(model, *setup.corridor, report);
  return out;
}

Result<std::unique_ptr<SceneGround>> scene_ground(const BakeInputs& in, const BakeSetup& setup,
                                                  BuiltScene& built) {
  auto progress = [&](const std::string& step, double f) {
    if (in.progress) in.progress(step, f);
  };
  const LocalFrame frame(setup.origin);
  ImportReport& report = built.result.report;
  // The DEM over the corridor, else over the whole input's model.
  const Bounds2 dem_extent = setup.corridor ? setup.corridor->bounds() : built.terms.model_bounds;
  auto ground = std::make_unique<SceneGround>();
  // Tessellation budget from the shipped presets.
  auto budget = tessellation_budget_from_presets(preset_paths_of(in));
  if (!budget.ok()) return budget.error();
  TessellationBudget& b = ground->budget;
  b = *budget;
  if (in.tolerance_m > 0.0 && b.tolerance_m > 0.0) {
    // edge ~ sqrt(tolerance): scale the derived budget to the requested sag.
    const double edge_scale = std::sqrt(in.tolerance_m / b.tolerance_m);
    b.max_edge_m *= edge_scale;
    for (auto& e : b.loa_edges) e.max_edge_m *= edge_scale;
    b.quantization_m *= in.tolerance_m / b.tolerance_m;
    b.tolerance_m = in.tolerance_m;
  }
  SceneBuildOptions& options = ground->options;
  if (!in.dem_path.empty()) {
#ifdef BERANN_BAKE_HAS_DEM
    progress("dem", 0.0);
    Bounds2 extent = dem_extent;
    if (extent.empty()) extent = Bounds2{glm::dvec2(-500.0), glm::dvec2(500.0)};
    // The terrain grid is as fine as the bend needs (and so close to the bilinear heights
    // streets are draped with); never coarser than the tile's own samples.
    SrtmOptions srtm;
    if (!in.no_tessellation && b.max_edge_m > 0.0)
      srtm.spacing_m = std::max(b.max_edge_m, kMinSpacing_m);  // a tiny --tolerance-m
    auto grid = import_srtm(in.dem_path, frame, extent.min - glm::dvec2(50.0),
                            extent.max + glm::dvec2(50.0), report, srtm);
    if (!grid.ok()) return grid.error();
    ground->terrain = std::move(grid).value();
    ground->terrain_mesh = build_terrain_mesh(ground->terrain, 0);
    options.terrain_mesh = &ground->terrain_mesh;
    const TerrainGrid* g = &ground->terrain;
    options.ground = [g](const glm::dvec2& p) { return terrain_height_at(*g, p.x, p.y); };
    if (!in.no_tessellation && !in.no_far_base)
      ground->far = far_ground(ground->terrain, b, in.tile_size_m, ground->far_grid,
                               ground->far_terrain_mesh, options);
    progress("dem", 1.0);
#else
    (void)frame, (void)dem_extent, (void)report;
    return Error{"this berann-bake was built without the DEM importer"};
#endif
  }
  options.max_edge_m = in.no_tessellation ? 0.0 : b.max_edge_m;
  if (!in.no_tessellation)
    for (const auto& e : b.loa_edges) options.loa_max_edge_m[e.loa] = e.max_edge_m;
  options.tile_size_m = in.tile_size_m;
  options.build_loas = !in.no_loa;
  options.progress = in.progress;
  options.owns = in.owns;
  options.flat_ground = built.terms.flat;
  built.result.budget = b;
  built.pack_options.tolerance_m = b.quantization_m > 0.0 ? b.quantization_m : 0.02;
  built.pack_options.threads = in.threads;
  return ground;
}

Result<BuiltScene> build_baked_scene(const BakeInputs& in) {
  BuiltScene built;
  BakeResult& result = built.result;
  ImportReport& report = result.report;
  auto progress = [&](const std::string& step, double f) {
    if (in.progress) in.progress(step, f);
  };
  auto setup = bake_setup(in);
  if (!setup.ok()) return setup.error();
  result.origin = setup->origin;
  auto imported = import_clipped_model(in, *setup, report);
  if (!imported.ok()) return imported.error();
  CityModel model = std::move(imported->model);
  built.osm_regions = std::move(imported->osm_regions);
  built.osm_relations = std::move(imported->osm_relations);
  built.sea = std::move(imported->sea);
  built.terms = std::move(imported->terms);
  built.terms.model_bounds = in.terms ? in.terms->model_bounds : model_bounds(model);
  built.terms.flat = in.terms ? in.terms->flat : flat_ground_of(model);
  if (in.region) keep_region(model, *in.region, report);

  auto ground = scene_ground(in, *setup, built);
  if (!ground.ok()) return ground.error();
  SceneBuildOptions& options = (*ground)->options;
  const BakedScene::FarBase far = (*ground)->far;
  const bool batched = in.memory_budget_mb > 0.0 || in.batch_weight > 0.0;
  if (options.build_loas && in.block_cells != nullptr) {
    options.block_cells = in.block_cells;
  } else if (options.build_loas) {
    progress("block cells", 0.0);
    built.block_cells = compute_block_cells(model, in.threads);
    options.block_cells = &built.block_cells;
  }
  SceneBuildOptions table_options = options;
  if (batched) table_options.owns = [](int, int) { return false; };
  // Meshed in batches the model is read again; else it is released as the scene takes it in
  // (the plan's table: the model or the table, not both).
  auto scene = batched ? build_scene(model, table_options, report)
                       : build_scene(std::move(model), table_options, report);
  if (!scene.ok()) return scene.error();
  if (!batched && in.renumber) {
    if (Status s = in.renumber(*scene, *scene); !s.ok()) return s.error();
  }
  if (batched) {
    auto written =
        mesh_in_batches(in, model, options, *scene, report, built.result, built.pack_options);
    if (!written.ok()) return written.error();
    built.written = std::move(written).value();
  }
  finish_built_scene(built, std::move(scene).value(), far);
  return built;
}

void finish_built_scene(BuiltScene& built, BakedScene&& scene, const BakedScene::FarBase& far) {
  BakeResult& result = built.result;
  scene.far_base = far;
  result.far_base = far;
  result.tessellation.merge(scene.tessellation);
  result.uniform_pieces = result.tessellation.uniform_pieces(result.budget.max_edge_m);
  result.features = scene.features.size() - 1;
  result.labels = scene.labels.size();
  std::map<std::string, std::size_t> per_class;
  for (std::size_t i = 1; i < scene.features.size(); ++i) {
    ++per_class[class_name(scene.features[i].feature_class)];
  }
  result.features_per_class.assign(per_class.begin(), per_class.end());
  built.scene = std::move(scene);
}

Result<GlyphAtlas> bake_glyphs(const BakeInputs& in, const BakedScene& scene,
                               ImportReport& report) {
  std::vector<std::string> names;  // the landmarks' names, drawn above them
  if (!in.no_labels && !scene.labels.empty())
    for (const SceneFeature& f : scene.features) {
      const std::string_view name = scene.text->view(f.name_text);
      if (f.landmark && !name.empty()) names.emplace_back(name);
    }
  return bake_glyphs(in, scene.labels, names, report);
}

Result<GlyphAtlas> bake_glyphs(const BakeInputs& in, const std::vector<SceneLabel>& labels,
                               const std::vector<std::string>& names, ImportReport& report) {
  auto progress = [&](const std::string& step, double f) {
    if (in.progress) in.progress(step, f);
  };
  GlyphAtlas atlas;
  if (Status s = make_directories(in.out_dir); !s.ok()) return s.error();
  if (!in.no_labels && !labels.empty()) {
    progress("glyphs", 0.0);
    auto a = write_glyph_atlas(labels, names, in.out_dir, "glyphs.png");
    if (a.ok()) {
      atlas = std::move(a).value();
    } else {
      report.count("warning:glyph_atlas");
      report.warn(a.error().message);
    }
    progress("glyphs", 1.0);
  }
  return atlas;
}

Result<BakeResult> bake(const BakeInputs& in) {
  auto built = build_baked_scene(in);
  if (!built.ok()) return built.error();
  BakeResult& result = built->result;
  auto atlas = bake_glyphs(in, built->scene, result.report);
  if (!atlas.ok()) return atlas.error();
  if (in.progress) in.progress("pack", 0.0);
  auto pack = built->written ? write_pack_index(built->scene, *built->written, result.origin,
                                                *atlas, in.out_dir, built->pack_options)
                             : write_scene_pack(built->scene, result.origin, *atlas, in.out_dir,
                                                built->pack_options);
  if (!pack.ok()) return pack.error();
  result.pack = *pack;
  if (in.progress) in.progress("pack", 1.0);
  return std::move(built->result);
}

std::string bake_summary(const BakeResult& r, double seconds) {
  char line[256];
  std::string out = "berann-bake summary\n";
  std::snprintf(line, sizeof line, "  origin: %.6f, %.6f\n", r.origin.lat_deg, r.origin.lon_deg);
  out += line;
  out += "  features: " + std::to_string(r.features) + " (";
  for (std::size_t i = 0; i < r.features_per_class.size(); ++i) {
    out += (i ? ", " : "") + r.features_per_class[i].first + " " +
           std::to_string(r.features_per_class[i].second);
  }
  out += "), labels: " + std::to_string(r.labels) + "\n";
  std::snprintf(
      line, sizeof line,
      "  tessellation: max edge %.2f m (sag %.4f m allowed at %.0f m ahead; max kappa %.5f 1/m); "
      "quantization step %.4f m\n",
      r.budget.max_edge_m, r.budget.tolerance_m, r.budget.binding_distance_m,
      r.budget.curvature_per_m, r.budget.quantization_m);
  out += line;
  for (const auto& e : r.budget.loa_edges) {
    std::snprintf(line, sizeof line,
                  "  tessellation of %s (drawn from %.0f m ahead): max edge %.2f m\n",
                  e.loa.c_str(), e.nearest_m, e.max_edge_m);
    out += line;
  }
  if (r.far_base.drawn_from_m > 0.0) {
    std::snprintf(
        line, sizeof line,
        "  far ground (%s, drawn from %.0f m ahead): terrain every %.2f m, skirt %.1f m\n",
        kFarBaseLayer, r.far_base.drawn_from_m, r.far_base.terrain_spacing_m, r.far_base.skirt_m);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "  vertices: unsplit %zu, adaptive %zu (+%zu), uniform per shape %zu (+%zu), "
                "uniform over the scene (x%zu per edge) %zu\n",
                r.tessellation.base_vertices, r.tessellation.adaptive_vertices,
                r.tessellation.adaptive_vertices -
                    std::min(r.tessellation.adaptive_vertices, r.tessellation.base_vertices),
                r.tessellation.uniform_per_shape_vertices,
                r.tessellation.uniform_per_shape_vertices - r.tessellation.base_vertices,
                r.uniform_pieces, r.tessellation.uniform_vertices(r.uniform_pieces));
  out += line;
  std::snprintf(
      line, sizeof line,
      "  pack: %zu tiles, %zu vertices, %zu triangles, %zu bytes (tiles %zu, json %zu, "
      "index %zu, atlas %zu); raw vertex+index bytes %zu (%.1fx)\n",
      r.pack.tiles, r.pack.vertices, r.pack.triangles, r.pack.total_bytes(), r.pack.tile_bytes,
      r.pack.json_bytes, r.pack.index_bytes, r.pack.atlas_bytes, r.pack.raw_bytes,
      r.pack.tile_bytes > 0 ? static_cast<double>(r.pack.raw_bytes) / r.pack.tile_bytes : 0.0);
  out += line;
  if (r.batches > 0) {
    std::snprintf(line, sizeof line,
                  "  memory: %.0f MiB resident with the import and the feature table; cells "
                  "meshed in %zu batches\n",
                  r.base_mb, r.batches);
    out += line;
  }
  std::snprintf(line, sizeof line, "  time: %.2f s\n", seconds);
  out += line;
  out += "  import report:\n" + r.report.summary(8);
  return out;
}

}  // namespace berann::bake
