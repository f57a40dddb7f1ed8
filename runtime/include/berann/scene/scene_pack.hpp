/// @file
/// Loading a scene pack folder (scene.json + Draco tiles) into a Scene. Validates the format
/// version, bounds and the feature table (ids contiguous, classes known, tile feature ids in
/// range). A missing, truncated or corrupt tile is an error in the LoadReport naming the file;
/// the tile is kept with loaded = false and the rest of the scene still loads. An unreadable
/// or invalid scene.json is the Result's error. Decodes with the Draco decoder only.
/// Does not upload to the GPU (the renderer does) or deform anything.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/scene/scene.hpp>

namespace berann {

struct LoadReport {
  std::size_t tiles_loaded = 0;
  std::size_t tiles_failed = 0;
  std::vector<std::string> errors;  ///< one per failed tile, naming the file
};

/// A table's rows handed over one at a time instead of kept (SceneLoadOptions::rows): each
/// feature in id order with its kind, name and source (with SceneLoadOptions::source_ids,
/// else ""; views valid during the call), then
/// each label. An error a call returns ends the load: it is the Result's.
struct SceneIndexRows {
  std::function<Status(const SceneFeature& f, std::string_view kind, std::string_view name,
                       std::string_view source)>
      feature;
  std::function<Status(const SceneLabel& l)> label;
};

/// What a load keeps beyond what the view needs.
struct SceneLoadOptions {
  /// Each feature's source id (Scene::source_ids), for the bake's checks: the view reads none,
  /// and they are most of a city's text (the 10x city: 3.5 MB of 3.7).
  bool source_ids = false;
  /// Set: the features and labels are handed to it, not kept (Scene::features holds the
  /// "none" entry alone, Scene::labels nothing): a bake's merge of a table larger than
  /// memory; load_scene_index only (load_scene_pack refuses it). The same checks.
  const SceneIndexRows* rows = nullptr;
};

Result<Scene> load_scene_pack(const std::string& dir, LoadReport& report,
                              SceneLoadOptions options = {});

/// scene.json alone: the same checks and the same Scene, with every tile's entry (file, layer,
/// bounds, bytes) but no tile read or decoded (loaded = false, meshes empty). What a streamer
/// starts from (tile_streamer.hpp); read_scene_tile() decodes one tile later.
Result<Scene> load_scene_index(const std::string& dir, SceneLoadOptions options = {});

/// One tile of a pack read from disk and decoded: the mesh with the tile's origin, its class
/// parameters, and what reading it cost. Errors name the file (missing, truncated against
/// tile.bytes, corrupt).
struct TileRead {
  Mesh mesh;
  std::vector<float> class_params;
  std::size_t file_bytes = 0;
  double read_ms = 0.0;    // reading the file
  double decode_ms = 0.0;  // decoding it
};
Result<TileRead> read_scene_tile(const std::string& dir, const SceneTile& tile,
                                 std::size_t feature_count);

/// Decodes one Draco tile into a Mesh (origin left at zero). `name` is used in messages.
/// feature_count > 0: every vertex's feature id must be below it. class_params (optional)
/// receives the per-vertex class parameter, or is left empty when the tile has none.
Result<Mesh> decode_scene_tile(const std::uint8_t* data, std::size_t size, const std::string& name,
                               std::size_t feature_count,
                               std::vector<float>* class_params = nullptr);

}  // namespace berann
