// A scene pack's tiles on the GPU for one view: the base layer uploaded at load, and either
// one LoA everywhere or — with the presets' stylization zones — each LoA tile uploaded the
// first time a zone of its LoA reaches it and enabled per frame where one does, or where
// relevance opens its block cells (ZoneCells). Private to berann_view (NavigationView's).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <berann/panorama/preset.hpp>
#include <berann/render/camera.hpp>
#include <berann/render/feature_style.hpp>
#include <berann/render/renderer.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/relevance.hpp>
#include <berann/view/zone_cells.hpp>

namespace berann {

class SceneTiles {
 public:
  // Uploads the base tiles, and the LoA `loa` everywhere; `loa` empty: the zones where
  // `zone_names` is not empty and the pack has LoAs, else the pack's first LoA. `dir` names
  // the pack in warnings (a zone LoA the pack lacks draws its first LoA).
  void load(const Scene& scene, Renderer& renderer, const std::vector<std::string>& zone_names,
            const std::string& loa, const std::string& dir);
  void clear();
  bool zones_on() const { return zones_on_; }
  // One frame: maps the zones' LoAs to the pack's, applies the relevance overrides to `styles`
  // (when `appearance` is not empty), uploads and enables the LoA tiles the zones want.
  void update(const Scene& scene, Renderer& renderer, panorama::StylizationZones& zones,
              const Camera& camera, glm::dvec2 forward,
              std::span<const FeatureAppearance> appearance, float override_relevance,
              std::span<FeatureStyle> styles);
  std::span<const std::uint8_t> enabled() const { return enabled_; }
  std::size_t uploaded() const { return uploaded_; }

 private:
  static constexpr std::size_t kNoSlot = SIZE_MAX;
  std::size_t upload(const Scene& scene, Renderer& renderer, std::size_t t, int layer);
  bool zones_on_ = false;
  std::vector<int> tile_loa_;           // per scene tile: its pack LoA index, -1 base / not drawn
  std::vector<std::size_t> tile_slot_;  // per scene tile: its renderer mesh, or kNoSlot
  std::vector<int> zone_loa_;           // per zone of the presets: the pack's LoA index
  std::vector<std::uint8_t> tile_forced_;  // per scene tile, from ZoneCells::apply
  std::vector<std::uint8_t> enabled_;      // per renderer mesh (FrameParams::enabled)
  ZoneCells cells_;
  std::size_t uploaded_ = 0;
};

}  // namespace berann
