#include "view/scene_tiles.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include <berann/core/log.hpp>

namespace berann {
namespace {

// A tile wanted only because relevance opened a feature it holds (outside its LoA's zones).
constexpr std::uint8_t kForcedOnly = 2;

}  // namespace

std::vector<float> footprint_radii(const Scene& scene) {
  std::vector<float> out(scene.features.size(), -1.0f);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const glm::dvec3 c = scene.features[i].centroid_enu;
    if (std::isfinite(c.x) && std::isfinite(c.y)) out[i] = 0.0f;
  }
  return out;
}

glm::vec2 footprint_centre(const SceneFeature& f) {
  const glm::dvec3 c = f.centroid_enu;
  return std::isfinite(c.x) && std::isfinite(c.y) ? glm::vec2(c) : glm::vec2(0.0f);
}

FeatureIdRange grow_footprints(std::span<float> radii, const Scene& scene, const Mesh& mesh) {
  FeatureIdRange ids;
  for (const MeshVertex& v : mesh.vertices) {
    if (v.feature_id >= radii.size()) continue;
    ids.first = std::min(ids.first, v.feature_id);
    ids.last = std::max(ids.last, v.feature_id);
    float& r = radii[v.feature_id];
    if (r < 0.0f) continue;
    const glm::dvec2 p = glm::dvec2(mesh.origin_enu) + glm::dvec2(v.position);
    r = std::max(
        r, float(glm::length(p - glm::dvec2(footprint_centre(scene.features[v.feature_id])))));
  }
  return ids;
}

SceneTiles::SceneTiles() = default;
SceneTiles::~SceneTiles() = default;

void SceneTiles::clear() {
  streamer_.reset();  // joins the worker before what it reads goes
  scene_ = nullptr;
  renderer_ = nullptr;
  on_arrival_ = nullptr;
  zones_on_ = false;
  zone_loa_.clear();
  zones_ = nullptr;
  tile_forced_.clear();
  slot_tile_.clear();
  enabled_.clear();
  radii_.clear();
  changed_ = {};
  uploaded_ = 0;
}

void SceneTiles::load(const Scene& scene, Renderer& renderer,
                      const std::vector<std::string>& zone_names, const std::string& loa,
                      const std::string& dir, const TileStreamingOptions& options,
                      double ground_z_m, Arrival on_arrival, PrefetchedTiles prefetched) {
  clear();
  scene_ = &scene;
  renderer_ = &renderer;
  on_arrival_ = std::move(on_arrival);
  ground_z_m_ = ground_z_m;
  zones_on_ = loa.empty() && !zone_names.empty() && !scene.loas.empty();
  for (const std::string& name : zone_names) {
    const int i = loa_index(scene.loas, name);
    if (zones_on_ && i < 0)
      BERANN_LOG_WARN("%s: the presets' zone LoA %s is not in the pack; that zone draws %s",
                      dir.c_str(), name.c_str(), scene.loas[0].name.c_str());
    zone_loa_.push_back(std::max(i, 0));
  }
  tile_forced_.assign(scene.tiles.size(), 0);
  radii_ = footprint_radii(scene);
  cells_.reset(scene, static_cast<int>(scene.loas.size()));
  TileStreamingOptions o = options;
  if (zones_on_ && !o.loa_choice)
    o.loa_choice = [this](const TileReach& reach, std::size_t count) {
      LoaSet set = 0;
      const TileCell& cell = streamer_->cells().cells()[reach.cell];
      for (std::size_t l = 0; l < count && l < cell.loa_tiles.size(); ++l) {
        const int t = cell.loa_tiles[l];
        if (t < 0) continue;
        const bool reached =
            zones_ != nullptr && zones_->reaches(int(l), reach.ahead_min_m, reach.ahead_max_m);
        if (reached || tile_forced_[std::size_t(t)] != 0) set |= LoaSet{1} << l;
        if (!reached && tile_forced_[std::size_t(t)] != 0)
          tile_forced_[std::size_t(t)] = kForcedOnly;
      }
      return set;
    };
  const int first = loa.empty() ? 0 : std::max(loa_index(scene.loas, loa), 0);
  streamer_ = std::make_unique<TileStreamer>(dir, scene, std::move(o), *this, std::size_t(first),
                                             std::move(prefetched));
}

std::size_t SceneTiles::upload(std::size_t tile, const Mesh& mesh, int loa) {
  const Scene& scene = *scene_;
  const std::size_t slot = renderer_->upload(mesh, loa);
  if (slot_tile_.size() <= slot) slot_tile_.resize(slot + 1, SIZE_MAX);
  slot_tile_[slot] = tile;
  ++uploaded_;
  if (zones_on_) cells_.add_tile(scene, tile, loa, mesh);
  changed_.add(grow_footprints(radii_, scene, mesh));
  if (on_arrival_) on_arrival_(tile, mesh);
  return slot;
}

void SceneTiles::release(std::size_t slot) {
  renderer_->release(slot);
  if (slot < slot_tile_.size()) slot_tile_[slot] = SIZE_MAX;
}

void SceneTiles::update(const TileView& view, panorama::StylizationZones& z,
                        std::span<const FeatureAppearance> appearance, float override_relevance,
                        std::span<FeatureStyle> styles, bool styled) {
  if (!streamer_) return;
  if (zones_on_) {
    for (int k = 0; k < z.count && std::size_t(k) < zone_loa_.size(); ++k)
      z.loa[std::size_t(k)] = zone_loa_[std::size_t(k)];
    if (!appearance.empty()) cells_.apply(appearance, override_relevance, styles, tile_forced_);
    zones_ = &z;
  }
  streamer_->update(view);
  zones_ = nullptr;
  const std::span<const std::uint8_t> mask = streamer_->enabled();
  enabled_.assign(mask.begin(), mask.end());
  if (zones_on_)
    for (std::size_t slot = 0; slot < enabled_.size() && slot < slot_tile_.size(); ++slot)
      if (enabled_[slot] != 0 && slot_tile_[slot] != SIZE_MAX &&
          tile_forced_[slot_tile_[slot]] == kForcedOnly)
        enabled_[slot] = 2;
  if (!styled) return;
  if (changed_.empty()) return;
  // The streamer's bases and the radii here are the only copies: the renderer reads the rows
  // it rewrites from them.
  const std::span<const float> bases = streamer_->feature_bases();
  const Scene& scene = *scene_;
  const auto base = float(ground_z_m_);  // where a feature has no vertex yet
  renderer_->set_feature_bases(static_cast<std::uint32_t>(radii_.size()), changed_.first,
                               changed_.last, [&](std::uint32_t first, std::span<glm::vec4> out) {
                                 for (std::size_t i = 0; i < out.size(); ++i) {
                                   const std::size_t id = first + i;
                                   const float b = std::isfinite(bases[id]) ? bases[id] : base;
                                   // No vertex or no centroid yet: never dropped by the zones.
                                   const float r = radii_[id] > 0.0f ? radii_[id] : -1.0f;
                                   out[i] = glm::vec4(b, footprint_centre(scene.features[id]), r);
                                 }
                               });
  changed_ = {};
}

const TileStats& SceneTiles::stats() const {
  static const TileStats kNone;
  return streamer_ ? streamer_->stats() : kNone;
}

std::optional<double> SceneTiles::terrain_at(const glm::dvec2& p) const {
  return streamer_ ? streamer_->terrain_at(p) : std::nullopt;
}
std::optional<double> SceneTiles::streets_at(const glm::dvec2& p) const {
  return streamer_ ? streamer_->streets_at(p) : std::nullopt;
}
void SceneTiles::load_ground(const glm::dvec2& p) {
  if (streamer_) streamer_->load_ground(p);
}
void SceneTiles::wait_idle() {
  if (streamer_) streamer_->wait_idle();
}

}  // namespace berann
