#include "view/scene_tiles.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include <berann/core/log.hpp>

namespace berann {
namespace {

int loa_index(const std::vector<SceneLoa>& loas, const std::string& name) {
  for (std::size_t i = 0; i < loas.size(); ++i)
    if (loas[i].name == name) return static_cast<int>(i);
  return -1;
}

// A tile wanted only because relevance opened a feature it holds (outside its LoA's zones).
constexpr std::uint8_t kForcedOnly = 2;

}  // namespace

std::vector<glm::vec3> feature_footprints(const Scene& scene) {
  std::vector<glm::vec3> out(scene.features.size(), glm::vec3(0.0f, 0.0f, -1.0f));
  for (std::size_t i = 0; i < out.size(); ++i) {
    const glm::dvec3 c = scene.features[i].centroid_enu;
    if (std::isfinite(c.x) && std::isfinite(c.y)) out[i] = glm::vec3(c.x, c.y, 0.0f);
  }
  return out;
}

bool grow_footprints(std::span<glm::vec3> footprints, const Mesh& mesh) {
  bool grew = false;
  for (const MeshVertex& v : mesh.vertices) {
    if (v.feature_id >= footprints.size()) continue;
    glm::vec3& f = footprints[v.feature_id];
    if (f.z < 0.0f) continue;
    const glm::dvec2 p = glm::dvec2(mesh.origin_enu) + glm::dvec2(v.position);
    const float r = float(glm::length(p - glm::dvec2(f)));
    if (r > f.z) f.z = r, grew = true;
  }
  return grew;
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
  bases_.clear();
  footprints_.clear();
  footprints_changed_ = false;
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
  footprints_ = feature_footprints(scene);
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
  if (grow_footprints(footprints_, mesh)) footprints_changed_ = true;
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
  if (streamer_->take_feature_bases(bases_)) {
    for (float& b : bases_)
      if (!std::isfinite(b)) b = float(ground_z_m_);
    renderer_->set_feature_bases(bases_);
  }
  if (footprints_changed_) {
    footprints_out_ = footprints_;  // storage kept between arrivals
    for (glm::vec3& c : footprints_out_)
      if (c.z <= 0.0f) c.z = 1e9f;  // no vertex or no centroid yet: never dropped by the zones
    renderer_->set_feature_footprints(footprints_out_);
    footprints_changed_ = false;
  }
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
