// Writing a scene pack folder: scene.json (format version, origin, bounds, LoA list, glyph
// atlas), index.bin (tiles with bounds and quantization, feature table, labels; version 1:
// these in scene.json) and one Draco file per
// tile (position, normal, feature id, feature class). Position quantization bits are chosen
// per tile from the tolerance: the smallest count whose step (tile extent / (2^bits - 1))
// is at most the tolerance, so every decoded position is within tolerance / 2.
// Format: docs/scene_pack.md. Does not build meshes (scene_builder.hpp) or glyphs (labels/).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include <berann/scene/mesh.hpp>
#include <berann/scene/scene.hpp>
#include "bake/scene/scene_builder.hpp"

namespace berann::bake {

struct PackOptions {
  double tolerance_m = 0.02;
  int encoder_speed = 5;  // Draco 0 (smallest) .. 10 (fastest)
  // true: format version 2, the feature table, labels and tile entries in index.bin; false:
  // version 1, all in scene.json (what older packs are; the loader's tests write both).
  bool binary_index = true;
  int threads = 0;  // tiles encoded in parallel on this many threads (0: every core)
};

struct PackSummary {
  std::size_t tiles = 0;
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::size_t tile_bytes = 0;
  std::size_t json_bytes = 0;
  std::size_t index_bytes = 0;  // index.bin (0: a version 1 pack)
  std::size_t atlas_bytes = 0;
  // What the same meshes take as the runtime's MeshVertex + uint32 indices, uncompressed.
  std::size_t raw_bytes = 0;
  std::size_t total_bytes() const { return tile_bytes + json_bytes + index_bytes + atlas_bytes; }
};

// Smallest bits in [8, 30] with extent_m / (2^bits - 1) <= tolerance_m.
int position_bits_for(double extent_m, double tolerance_m);
// Max position error of Draco quantization with `bits` over `extent_m`.
double position_error_m(double extent_m, int bits);

// class_params: one per vertex, or empty (no class parameter attribute).
Result<std::vector<std::uint8_t>> encode_scene_tile(const Mesh& mesh,
                                                    const std::vector<float>& class_params,
                                                    int position_bits, int encoder_speed);

// The tile files of a pack and their index entries, in the scene's tile order.
struct PackTiles {
  std::vector<SceneTile> entries;
  std::vector<std::pair<int, int>> cells;  // per entry: the tile's ix, iy
  PackSummary summary;                     // tiles, vertices, triangles, tile and raw bytes
};
// Encodes every tile of `scene` (on options.threads) and writes it into dir/tiles. The bytes
// are the same on any thread count.
Result<PackTiles> write_scene_tiles(const BakedScene& scene, const std::string& dir,
                                    const PackOptions& options);
// scene.json and index.bin for tiles already written (write_scene_tiles, or a merge of jobs'
// tiles): the scene's features, labels, LoAs and far ground, `tiles.entries` as its tiles.
// `atlas` may be empty (no labels baked); its image is already written into `dir`.
Result<PackSummary> write_pack_index(const BakedScene& scene, const PackTiles& tiles,
                                     const GeoPoint& origin, const GlyphAtlas& atlas,
                                     const std::string& dir, const PackOptions& options);
// Both of the above.
Result<PackSummary> write_scene_pack(const BakedScene& scene, const GeoPoint& origin,
                                     const GlyphAtlas& atlas, const std::string& dir,
                                     const PackOptions& options);

// index.bin written row by row, none of the rows held (a table larger than memory: the plan's,
// plan_table.hpp; the merge's tiles): the features', tiles' and labels' records go to
// DIR/index.bin.features, .tiles and .labels as they come, with the dictionaries gathered,
// then finish() writes index.bin (header, dictionaries, then those records) and removes them.
// The bytes are those of write_pack_index for a scene of the same rows: it writes through one.
class PackIndexStream {
 public:
  explicit PackIndexStream(std::string dir);  // made where it is not there
  ~PackIndexStream();                         // the records' files removed
  PackIndexStream(const PackIndexStream&) = delete;
  PackIndexStream& operator=(const PackIndexStream&) = delete;
  // The next feature (its id the count before it, plus one): f's class, landmark flag,
  // centroid, area and height. An error (naming the folder) is the stream's from then on.
  Status feature(const SceneFeature& f, std::string_view kind, std::string_view name,
                 std::string_view source);
  Status label(const SceneLabel& l);  // its feature among those given, as the labels' order
  // The next tile of the pack's order, its layer the base, the far base or one of `loas`.
  Status tile(const SceneTile& t, const std::vector<SceneLoa>& loas);
  std::size_t features() const { return features_; }
  std::size_t tiles() const { return tiles_; }
  // The tiles' bounds together (all zero: no tile).
  Aabb tile_bounds() const;
  // index.bin: its bytes; the stream is spent.
  Result<std::size_t> finish();

 private:
  struct Part;
  Status failed(const Error& e);
  std::array<Part*, 3> parts() const {
    return {features_part_.get(), tiles_part_.get(), labels_part_.get()};
  }
  std::string dir_;
  std::unique_ptr<Part> features_part_, tiles_part_, labels_part_;
  std::map<std::string, std::uint16_t, std::less<>> class_index_, kind_index_;
  std::vector<std::string> classes_, kinds_;
  std::size_t features_ = 0, tiles_ = 0, labels_ = 0;
  Aabb tile_bounds_{glm::dvec3(1e300), glm::dvec3(-1e300)};
  std::string error_;
};
// scene.json and index.bin for the rows of `rows` (spent), with the table's LoAs and far
// ground terms, and `tiles` as write_pack_index's (after those `rows` was given).
Result<PackSummary> write_pack_index(PackIndexStream& rows, const std::vector<SceneLoa>& loas,
                                     const BakedScene::FarBase& far_base, const PackTiles& tiles,
                                     const GeoPoint& origin, const GlyphAtlas& atlas,
                                     const std::string& dir, const PackOptions& options);

}  // namespace berann::bake
