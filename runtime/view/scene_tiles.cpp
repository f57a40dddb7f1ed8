#include "view/scene_tiles.hpp"

#include <algorithm>

#include <berann/core/log.hpp>
#include <berann/render/draw_list.hpp>

namespace berann {
namespace {

int loa_index(const std::vector<SceneLoa>& loas, const std::string& name) {
  for (std::size_t i = 0; i < loas.size(); ++i)
    if (loas[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

void SceneTiles::clear() {
  zones_on_ = false;
  tile_loa_.clear();
  tile_slot_.clear();
  zone_loa_.clear();
  tile_forced_.clear();
  enabled_.clear();
  uploaded_ = 0;
}

std::size_t SceneTiles::upload(const Scene& scene, Renderer& renderer, std::size_t t, int layer) {
  const std::size_t slot = renderer.upload(scene.tiles[t].mesh, layer);
  tile_slot_[t] = slot;
  if (enabled_.size() <= slot) enabled_.resize(slot + 1, 1);
  ++uploaded_;
  return slot;
}

void SceneTiles::load(const Scene& scene, Renderer& renderer,
                      const std::vector<std::string>& zone_names, const std::string& loa,
                      const std::string& dir) {
  clear();
  zones_on_ = loa.empty() && !zone_names.empty() && !scene.loas.empty();
  for (const std::string& name : zone_names) {
    const int i = loa_index(scene.loas, name);
    if (zones_on_ && i < 0)
      BERANN_LOG_WARN("%s: the presets' zone LoA %s is not in the pack; that zone draws %s",
                      dir.c_str(), name.c_str(), scene.loas[0].name.c_str());
    zone_loa_.push_back(std::max(i, 0));
  }
  const std::string single = loa.empty() && !scene.loas.empty() ? scene.loas[0].name : loa;
  const std::size_t n = scene.tiles.size();
  tile_loa_.assign(n, -1);
  tile_slot_.assign(n, kNoSlot);
  tile_forced_.assign(n, 0);
  for (std::size_t t = 0; t < n; ++t) {
    const SceneTile& tile = scene.tiles[t];
    if (!tile.loaded) continue;
    if (tile.layer == kBaseLayer || (!zones_on_ && tile.layer == single))
      upload(scene, renderer, t, Renderer::kAlwaysDrawn);
    else if (zones_on_)
      tile_loa_[t] = loa_index(scene.loas, tile.layer);  // uploaded when a zone first reaches it
  }
  if (!zones_on_) return;
  cells_.build(scene, tile_loa_, static_cast<int>(scene.loas.size()));
  if (cells_.uncovered() > 0)
    BERANN_LOG_INFO("%s: %zu buildings lie in no cell of a coarser LoA: drawn in every zone",
                    dir.c_str(), cells_.uncovered());
}

void SceneTiles::update(const Scene& scene, Renderer& renderer, panorama::StylizationZones& z,
                        const Camera& camera, glm::dvec2 forward,
                        std::span<const FeatureAppearance> appearance, float override_relevance,
                        std::span<FeatureStyle> styles) {
  if (!zones_on_) return;
  for (int k = 0; k < z.count && std::size_t(k) < zone_loa_.size(); ++k)
    z.loa[std::size_t(k)] = zone_loa_[std::size_t(k)];
  if (!appearance.empty()) cells_.apply(appearance, override_relevance, styles, tile_forced_);
  const glm::dvec2 cam(camera.position_enu);
  for (std::size_t t = 0; t < scene.tiles.size() && t < tile_loa_.size(); ++t) {
    const int layer = tile_loa_[t];
    if (layer < 0) continue;
    const auto [d0, d1] = ahead_range(scene.tiles[t].bounds_enu, cam, forward);
    const bool forced = tile_forced_[t] != 0;
    const bool wanted = forced || z.reaches(layer, d0, d1);
    std::size_t slot = tile_slot_[t];
    if (slot == kNoSlot) {
      if (!wanted) continue;
      slot = upload(scene, renderer, t, layer);
    }
    enabled_[slot] = wanted ? (forced ? 2 : 1) : 0;
  }
}

}  // namespace berann
