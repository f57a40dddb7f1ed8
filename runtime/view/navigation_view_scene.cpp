// NavigationView: loading a scene pack or the procedural city, the route and where the camera
// starts (the frame and its steps: navigation_view.cpp).
#include <berann/view/navigation_view.hpp>

#include "view/navigation_view_impl.hpp"

namespace berann {
namespace {

// Whether the segment ab crosses the box's ground rectangle (Liang-Barsky clipping).
bool segment_meets_box(glm::dvec2 a, glm::dvec2 b, const Aabb& box) {
  double t0 = 0.0, t1 = 1.0;
  const glm::dvec2 d = b - a;
  const double p[4] = {-d.x, d.x, -d.y, d.y};
  const double q[4] = {a.x - box.min.x, box.max.x - a.x, a.y - box.min.y, box.max.y - a.y};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return false;  // parallel and outside
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0.0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

Status NavigationView::load_scene_pack(const std::string& dir, const std::string& loa,
                                       LoadReport* report) {
  (void)report;  // nothing is decoded here: the tiles stream (ViewFrameStats::tiles)
  auto pack = load_scene_index(dir);
  if (!pack) return pack.error();
  return load_scene_pack(dir, std::move(pack).value(), loa);
}

// Where suggested_start_enu() puts the camera (its comment says why): the building centroid
// nearest to the median of them all, else the median of every feature with a centroid, else
// the bounds' centre. One pass to count, one to gather the centroids it needs (a country's
// pack: millions of features, so nothing beyond those points and one column at a time).
glm::dvec2 suggested_start_of(const Scene& s) {
  const auto usable = [](const SceneFeature& f) {
    return f.id != 0 && std::isfinite(f.centroid_enu.x) && std::isfinite(f.centroid_enu.y) &&
           !(f.centroid_enu == glm::vec3(0.0f) && f.area_m2 == 0.0f);  // else: no centroid
  };
  const auto is_building = [](const SceneFeature& f) {
    return f.feature_class == FeatureClass::building || f.feature_class == FeatureClass::landmark;
  };
  std::size_t buildings = 0, all = 0;
  for (const SceneFeature& f : s.features)
    if (usable(f)) ++all, buildings += is_building(f);
  if (all == 0) return 0.5 * glm::dvec2(s.bounds_enu.min + s.bounds_enu.max);
  std::vector<glm::dvec2> points;
  points.reserve(buildings > 0 ? buildings : all);
  for (const SceneFeature& f : s.features)
    if (usable(f) && (buildings == 0 || is_building(f))) points.emplace_back(f.centroid_enu);
  const auto median_of = [&points](int axis) {
    std::vector<double> column(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) column[i] = points[i][axis];
    return percentile(std::move(column), 50.0);
  };
  const glm::dvec2 at(median_of(0), median_of(1));
  if (buildings == 0) return at;
  // The median of a few buildings spread over kilometres may stand where none is: start at
  // the building nearest to it.
  glm::dvec2 nearest = at;
  double best = INFINITY;
  for (const glm::dvec2& p : points) {
    const double d = glm::length(p - at);
    if (d < best) best = d, nearest = p;
  }
  return nearest;
}

Status NavigationView::load_scene_pack(const std::string& dir, Scene index, const std::string& loa,
                                       PrefetchedTiles prefetched) {
  if (!loa.empty() && !index.loas.empty() && loa_index(index.loas, loa) < 0) {
    std::string names;
    for (const SceneLoa& l : index.loas) names += (names.empty() ? "" : ", ") + l.name;
    return Error{dir + ": no level of abstraction " + loa + " (the pack has " + names + ")"};
  }
  Impl& m = *impl_;
  m.tiles.clear();  // the streamer's worker reads the scene: stopped before it is replaced
  m.renderer->clear_meshes();
  m.scene = std::move(index);
  // The lowest ground on Earth (-430 m) to the highest city (~4,100 m), with margin: a city
  // model baked at its real height (a Swiss town at 550 m) keeps its ground.
  m.ground_z_m = std::clamp(m.scene.bounds_enu.min.z, -1000.0, 6000.0);
  m.frame.emplace(m.scene.origin);
  m.route.reset();
  m.metrics.reset(m.scene);
  // Zones where the presets have them, the pack has LoAs and the host asked for none. Each
  // tile's landmarks and streets go to the labels as it arrives.
  m.tiles.load(
      m.scene, *m.renderer, m.options.presets.zone_loas, loa, dir, m.options.tiles, m.ground_z_m,
      [&m](std::size_t tile, const Mesh& mesh) {
        const SceneTile& t = m.scene.tiles[tile];
        // A base tile's heights reach past its box: the labels there are read
        // again too.
        const double r = TileStreamer::kHeightReachM;
        const glm::dvec3 reach(r, r, 0.0);
        const Aabb ground{t.bounds_enu.min - reach, t.bounds_enu.max + reach};
        m.labels.add_mesh(mesh, is_base_layer(t.layer) ? &ground : nullptr);
      },
      std::move(prefetched));
  m.prepare_scene({});
  m.labels.prepare(
      m.scene, dir, [&m](const glm::dvec2& p) { return m.street_height(p); }, {}, *m.renderer);
  m.start_enu = glm::dvec3(suggested_start_of(m.scene), 0.0);
  m.start_enu.z = m.ground_height(glm::dvec2(m.start_enu));
  ++m.generation;
  return ok_status();
}

void NavigationView::load_procedural_city(std::uint64_t seed) {
  Impl& m = *impl_;
  ProceduralCityOptions options;
  options.seed = seed;
  const ProceduralCity city = build_procedural_city(options);
  m.tiles.clear();
  m.renderer->clear_meshes();
  for (const Mesh& tile : city.tiles) m.renderer->upload(tile);
  m.scene = Scene{};
  m.scene.bounds_enu = {glm::dvec3(-0.5 * options.extent_m, -0.5 * options.extent_m, 0.0),
                        glm::dvec3(0.5 * options.extent_m, 0.5 * options.extent_m, 200.0)};
  m.scene.features.resize(city.feature_classes.size());
  for (std::size_t i = 0; i < city.feature_classes.size(); ++i) {
    m.scene.features[i].id = static_cast<std::uint32_t>(i);
    m.scene.features[i].feature_class = city.feature_classes[i];
  }
  m.ground_z_m = 0.0;
  m.frame.reset();
  m.route.reset();
  m.metrics.reset(m.scene);
  std::vector<const Mesh*> meshes;
  for (const Mesh& tile : city.tiles) meshes.push_back(&tile);
  m.prepare_scene(meshes);
  m.labels.prepare(
      m.scene, "", [&m](const glm::dvec2& p) { return m.street_height(p); }, meshes, *m.renderer);
  m.start_enu = glm::dvec3(suggested_start_of(m.scene), 0.0);
  m.start_enu.z = m.ground_height(glm::dvec2(m.start_enu));
  ++m.generation;
}

const Scene& NavigationView::scene() const {
  return impl_->scene;
}

std::optional<GeoPoint> NavigationView::origin() const {
  if (!impl_->frame) return std::nullopt;
  return impl_->frame->origin();
}

glm::dvec3 NavigationView::suggested_start_enu() const {
  const glm::dvec2 at(impl_->start_enu);  // found once, at load (suggested_start_of)
  return {at, impl_->ground_height(at)};  // resident ground only: nothing is read here
}

double NavigationView::ground_height_at(const glm::dvec2& xy) const {
  impl_->tiles.load_ground(xy);
  return impl_->ground_height(xy);
}

Status NavigationView::set_route(const Route& route) {
  Impl& m = *impl_;
  if (!m.frame)
    return Error{"set_route: the scene has no geographic origin (load a scene pack first)"};
  Route usable = route;
  std::erase_if(usable.points, [](const GeoPoint& p) {
    return !(std::abs(p.lat_deg) <= 90.0 && std::abs(p.lon_deg) <= 180.0 && std::isfinite(p.alt_m));
  });
  m.faults.route_points_dropped += route.points.size() - usable.points.size();
  RoutePolyline line = to_enu_polyline(usable, *m.frame);
  if (line.pos_enu.size() < 2 || line.length_m() <= 0.0)
    return Error{"set_route: route \"" + route.name + "\" has fewer than 2 distinct points"};
  const Aabb& b = m.scene.bounds_enu;
  bool on_scene = false;
  for (std::size_t i = 0; i + 1 < line.pos_enu.size() && !on_scene; ++i)
    on_scene = segment_meets_box(line.pos_enu[i], line.pos_enu[i + 1], b);
  if (!on_scene)
    return Error{"set_route: route \"" + route.name + "\" does not pass through the scene (" +
                 std::to_string(line.pos_enu.size()) + " points, no stretch inside its bounds)"};
  m.route = std::move(line);
  if (m.relevance) m.relevance->set_route(*m.route);
  ++m.generation;
  return ok_status();
}

void NavigationView::clear_route() {
  impl_->route.reset();
  ++impl_->generation;
  if (impl_->relevance) impl_->relevance->clear_route();
}

void NavigationView::set_regions_of_interest(std::vector<RegionOfInterest> regions) {
  if (impl_->relevance) impl_->relevance->set_regions_of_interest(std::move(regions));
  ++impl_->generation;
}

const std::vector<FeatureAppearance>& NavigationView::relevance() const {
  static const std::vector<FeatureAppearance> kNone;
  return impl_->relevance ? impl_->relevance->appearance() : kNone;
}

const RoutePolyline* NavigationView::route() const {
  return impl_->route ? &*impl_->route : nullptr;
}

}  // namespace berann
