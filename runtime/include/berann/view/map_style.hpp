/// @file
/// The cartographic style (paper §3.3, issue "Cartographic panorama"): one file,
/// routes/styles/map.json (README "Map style files"), with a day and a night colour for each
/// feature kind it names — streets by road class on a sequential scheme (motorway the
/// strongest, paths the faintest), bridges and block cells distinct — beside the feature-class
/// colours of the class table (the one source of the class defaults), and the strengths of the
/// image-space edges (feature outlines, creases, shore lines), the tree signatures on green
/// spaces, the slope hachures on terrain, and how far the context zones flatten the lighting
/// (iconic near, symbolic far). Parsed once; index_of() maps a feature to its entry (0: the
/// class colour). No GL here.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <berann/core/result.hpp>
#include <berann/render/palette.hpp>
#include <berann/scene/feature_class.hpp>
#include <berann/scene/scene.hpp>

namespace berann {

struct MapStyleColor {
  glm::vec3 day{0.0f};
  glm::vec3 night{0.0f};
  glm::vec3 at(double night_blend) const;
};

struct MapStyleEntry {
  FeatureClass feature_class = FeatureClass::none;
  std::string kind;     ///< the base kind ("primary"); "bridge" entries match "<kind>:bridge"
  bool bridge = false;  ///< the colour of bridges of this class
  MapStyleColor color;
};

struct MapStyle {
  static constexpr std::size_t kMaxEntries = 63;  ///< + 0, the class colour: u_style_colors[64]
  std::string name;
  std::vector<MapStyleEntry> entries;  ///< entry i has style index i + 1
  float feature_edge = 0.35f;          ///< darkening at feature-id changes (outlines)
  float crease_edge = 0.2f;            ///< ... at creases of one feature (roof to wall)
  MapStyleColor shore{{0.25f, 0.45f, 0.70f}, {0.35f, 0.55f, 0.80f}};
  float shore_px = 2.0f;  ///< shore line width
  MapStyleColor trees{{0.40f, 0.60f, 0.35f}, {0.10f, 0.18f, 0.12f}};
  float tree_spacing_m = 12.0f;  ///< 0: no tree signatures
  MapStyleColor hachures{{0.45f, 0.40f, 0.32f}, {0.30f, 0.30f, 0.28f}};
  float hachure_spacing_m = 8.0f;  ///< 0: no hachures
  float symbolic_flatten = 0.6f;   ///< share of the lighting contrast the farthest zone loses

  /// The entry of a feature of this class and kind ("primary:bridge" takes the class's
  /// bridge entry, else its kind's), 0 when the style names neither (the class colour).
  std::uint8_t index_of(FeatureClass feature_class, std::string_view kind) const;
  /// The colours of entries 0..n at a day/night blend (entry 0 unused: the class colour).
  void colors_at(double night_blend, std::vector<glm::vec4>& out) const;
};

/// `base` (Palette::day() or night()) with the style's colours at that time of day (night 0
/// or 1), its edge strengths (the night keeps its stronger outlines in proportion) and patterns.
Palette with_map_style(Palette base, const MapStyle& style, bool night);

/// Parses a style file; `source` names it in messages ("x.json: classes.street.kinds.primary.day:
/// colour component 1.2 outside [0, 1]"). Unknown members and classes are errors; colours are
/// "#rrggbb" or [r, g, b] in [0, 1].
Result<MapStyle> parse_map_style(std::string_view text, const std::string& source);
Result<MapStyle> load_map_style(const std::string& path);

}  // namespace berann
