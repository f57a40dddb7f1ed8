/// @file
/// A baked scene as the runtime holds it: the origin, the feature table (id, class, kind,
/// name, height, landmark flag, centroid; the source ids where asked), labels (street names
/// with polylines), the glyph atlas description, and tiles of meshes per layer ("base" ground
/// features drawn always, and one of the building LoAs "G0" original, "G1" block cells, "G2"
/// coarse cells). Produced by load_scene_pack (scene_pack.hpp) from a pack that berann-bake
/// wrote.
/// Not a renderer: uploading and drawing are the renderer's; this only holds CPU data.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/geo/local_frame.hpp>
#include <berann/scene/feature_class.hpp>
#include <berann/scene/mesh.hpp>

namespace berann {

/// Where a string lies in a SceneText: 8 bytes, where a std::string_view would take 16 (a
/// city has a name for each of its hundreds of thousands of features).
struct SceneString {
  std::uint32_t offset = 0, size = 0;
  bool empty() const { return size == 0; }
};

/// The text that a scene's features point into: their kinds, each once and found by a
/// 16-bit index (a city has a few dozen), and their names and sources, each added to one
/// buffer (at most 4 GiB) and found by its SceneString (copies of a Scene share their text).
/// A view from view() is valid until the next add() (to any copy of the scene); one from
/// kind() as long as the text.
class SceneText {
 public:
  static constexpr std::size_t kMaxKinds = std::size_t{1} << 16;  ///< "" included

  SceneText() = default;
  SceneText(const SceneText&) = delete;
  SceneText& operator=(const SceneText&) = delete;
  SceneString add(std::string_view s);  ///< "" needs no storage
  std::string_view view(SceneString s) const { return {bytes_.data() + s.offset, s.size}; }
  std::size_t bytes() const { return bytes_.size(); }

  /// The index of `kind`, added where it is new; none where kMaxKinds are there already.
  /// "" is 0.
  std::optional<std::uint16_t> add_kind(std::string_view kind);
  std::string_view kind(std::uint16_t index) const { return kinds_[index]; }

 private:
  std::vector<char> bytes_;
  std::deque<std::string> kinds_{std::string()};  // a deque: kind() views never move
  std::map<std::string, std::uint16_t, std::less<>> kind_index_{{std::string(), 0}};
};

/// One feature, 36 bytes: its kind and name where they lie in the scene's SceneText
/// (Scene::kind() and name() give the text), its numbers floats (the centroid in ENU metres:
/// within 4 mm of the pack's centimetres out to 131 km from the origin).
struct SceneFeature {
  std::uint32_t id = 0;  ///< == index in Scene::features; 0 is the "none" entry
  FeatureClass feature_class = FeatureClass::none;
  bool landmark = false;
  /// SceneText::kind(): "residential", "park", "river", "place_of_worship", "block", ...;
  /// 0 is "".
  std::uint16_t kind_index = 0;
  SceneString name_text;
  float height_m = 0.0f;
  glm::vec3 centroid_enu{0.0f};
  float area_m2 = 0.0f;  ///< baked footprint area (buildings, areas); 0 for lines
};
static_assert(sizeof(SceneFeature) == 36, "the feature table's row, as its comment says");

struct SceneLabel {
  std::string text;
  std::uint32_t feature_id = 0;
  std::vector<glm::dvec2> polyline_enu;  ///< where the text runs (street centreline)
};

struct GlyphInfo {
  std::uint32_t codepoint = 0;
  int x = 0, y = 0, width = 0, height = 0;                   ///< pixels in the atlas image
  float bearing_x = 0.0f, bearing_y = 0.0f, advance = 0.0f;  ///< pixels at pixel_size
};

struct GlyphAtlas {
  std::string image_file;  ///< PNG, single channel SDF (128 = edge); "" when the pack has none
  int width = 0, height = 0;
  int pixel_size = 0;
  float spread_px = 0.0f;
  std::vector<GlyphInfo> glyphs;
};

/// The scene pack's layer names.
inline constexpr const char* kBaseLayer = "base";
/// The far ground: the base layer again on a coarser terrain grid, drawn instead of it where a
/// cell lies wholly Scene::far_base_from_m ahead or more (docs/scene_pack.md, "Layers").
inline constexpr const char* kFarBaseLayer = "base_far";
inline bool is_base_layer(const std::string& layer) {
  return layer == kBaseLayer || layer == kFarBaseLayer;
}

struct SceneTile {
  std::string file;   ///< relative to the pack folder ("tiles/G0_1_-2.drc")
  std::string layer;  ///< kBaseLayer or a LoA name
  Aabb bounds_enu;
  int position_bits = 0;
  double position_error_m = 0.0;  ///< the quantization bound of this tile's positions
  std::size_t bytes = 0;          ///< the file's size as the index gives it (0: not given)
  std::size_t vertices = 0, triangles = 0;  ///< as the index gives them (0: not given)
  /// false: not decoded (load_scene_index), or the file was missing or corrupt (LoadReport)
  bool loaded = false;
  Mesh mesh;  ///< origin_enu = the tile's origin
  /// Per-vertex class parameter, parallel to mesh.vertices (scene_pack_format.hpp,
  /// kClassParamAttribute); empty when the tile has none.
  std::vector<float> class_params;
};

struct SceneLoa {
  std::string name;  ///< "G0", "G1", "G2"
  std::string description;
};
/// The index of the LoA called `name` in `loas`; -1 where there is none.
inline int loa_index(const std::vector<SceneLoa>& loas, std::string_view name) {
  for (std::size_t i = 0; i < loas.size(); ++i)
    if (loas[i].name == name) return static_cast<int>(i);
  return -1;
}

struct Scene {
  int format_version = 0;
  GeoPoint origin;
  Aabb bounds_enu;
  double tolerance_m = 0.0;  ///< chord sag / quantization budget the pack was baked for
  std::vector<SceneLoa> loas;
  /// The far ground's tiles (kFarBaseLayer) may be drawn from this distance ahead on; 0: the
  /// pack has none (packs baked before it, or without a DEM).
  double far_base_from_m = 0.0;
  std::vector<SceneFeature> features;
  /// Each feature's source ("osm:way/123", "cityjson:...", "synth:..."), by id; empty unless
  /// the load was asked for them (SceneLoadOptions): the view reads none.
  std::vector<SceneString> source_ids;
  std::shared_ptr<SceneText> text = std::make_shared<SceneText>();  ///< the features' strings
  std::vector<SceneLabel> labels;
  std::vector<SceneTile> tiles;
  GlyphAtlas atlas;

  /// A feature's text.
  std::string_view kind(const SceneFeature& f) const { return text->kind(f.kind_index); }
  std::string_view name(const SceneFeature& f) const { return text->view(f.name_text); }
  std::string_view source_id(const SceneFeature& f) const {
    return f.id < source_ids.size() ? text->view(source_ids[f.id]) : std::string_view();
  }
};

}  // namespace berann
