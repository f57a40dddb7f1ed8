/// @file
/// The scene pack's on-disk constants, shared by the writer (berann-bake) and the loader:
/// the format version, file names and the Draco attribute layout of every tile. The format is
/// described in docs/scene_pack.md. Change kScenePackVersion with any incompatible change.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace berann::scene_pack {

/// Version 2: the feature table, the labels and the tiles' entries are in the binary index
/// (kIndexFile) that scene.json names; version 1 (still read): all of them in scene.json.
inline constexpr int kVersion = 2;
inline constexpr int kJsonIndexVersion = 1;
inline constexpr const char* kFormatName = "berann-scene-pack";
inline constexpr const char* kSceneFile = "scene.json";
inline constexpr const char* kIndexFile = "index.bin";

/// The binary index (docs/scene_pack.md): little-endian, read front to back. Strings are a
/// u32 byte count and UTF-8 bytes; lengths, heights, areas and positions that scene.json
/// rounds to centimetres are integer centimetres (i32; areas i64), tile origins float64.
inline constexpr char kIndexMagic[8] = {'B', 'E', 'R', 'A', 'N', 'N', 'I', 'X'};
inline constexpr std::uint32_t kIndexVersion = 1;
/// A section's end marker ("FEAT", "TILE", "LABL" as little-endian u32), so that a count
/// that does not match its records is caught where the section ends.
inline constexpr std::uint32_t kIndexFeaturesEnd = 0x54414546u;
inline constexpr std::uint32_t kIndexTilesEnd = 0x454c4954u;
inline constexpr std::uint32_t kIndexLabelsEnd = 0x4c42414cu;
/// The tile layer code: 0 the base layer, k the k-th LoA of scene.json's loas (1-based),
/// 0xFFFFFFFF the far ground (kFarBaseLayer).
inline constexpr std::uint32_t kIndexBaseLayer = 0;
inline constexpr std::uint32_t kIndexFarBaseLayer = 0xFFFFFFFFu;
inline constexpr const char* kTileFolder = "tiles";

/// A file the pack names (a tile, the index) must stay inside the pack folder: no "..".
inline constexpr bool stays_inside_pack(std::string_view file) {
  return file.find("..") == std::string_view::npos;
}

/// Draco attribute unique ids in each tile (the encoder writes them in this order).
inline constexpr int kPositionAttribute = 0;      ///< float32 x3, metres from the tile origin
inline constexpr int kNormalAttribute = 1;        ///< float32 x3, unit
inline constexpr int kFeatureIdAttribute = 2;     ///< uint32 x1, index into the feature table
inline constexpr int kFeatureClassAttribute = 3;  ///< uint8 x1, FeatureClass
/// float32 x1, per class: buildings metres above their base, ribbons (streets, railways,
/// waterways) -1 at the left edge .. +1 at the right, areas and terrain 0. Optional.
inline constexpr int kClassParamAttribute = 4;
/// Over a tile's range: 0.3 m steps for a 300 m tower; ribbon edges -1 / +1 stay exact.
inline constexpr int kClassParamQuantizationBits = 10;

inline constexpr int kNormalQuantizationBits = 10;

/// What one tile may claim: read from its Draco header before it is decoded, so that a few
/// hundred bytes cannot make the decoder allocate for millions of faces, and checked by the
/// writer, so the loader never refuses a baked tile. At most kMaxTileFaces faces (the largest
/// baked tile seen, a Monaco base tile with terrain, has 459k), and beyond the first
/// kFreeTileFaces no more than kMaxFacesPerByte faces per byte of the file (Draco's best seen:
/// 2.6 faces per byte, a flat ground grid). A tile has at most 3 points per face.
inline constexpr std::uint64_t kMaxTileFaces = std::uint64_t{1} << 22;
inline constexpr std::uint64_t kFreeTileFaces = std::uint64_t{1} << 16;
inline constexpr std::uint64_t kMaxFacesPerByte = 64;
inline constexpr std::uint64_t max_tile_faces(std::size_t tile_bytes) {
  return std::min(kMaxTileFaces, kFreeTileFaces + kMaxFacesPerByte * tile_bytes);
}
inline constexpr std::uint64_t max_tile_points(std::size_t tile_bytes) {
  return 3 * max_tile_faces(tile_bytes);
}

}  // namespace berann::scene_pack
