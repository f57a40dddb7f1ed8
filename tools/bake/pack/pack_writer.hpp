// Writing a scene pack folder: scene.json (format version, origin, bounds, LoA list, glyph
// atlas), index.bin (tiles with bounds and quantization, feature table, labels; version 1:
// these in scene.json) and one Draco file per
// tile (position, normal, feature id, feature class). Position quantization bits are chosen
// per tile from the tolerance: the smallest count whose step (tile extent / (2^bits - 1))
// is at most the tolerance, so every decoded position is within tolerance / 2.
// Format: docs/scene_pack.md. Does not build meshes (scene_builder.hpp) or glyphs (labels/).
#pragma once

#include <cstdint>
#include <string>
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

}  // namespace berann::bake
