/// @file
/// The scene pack's on-disk constants, shared by the writer (berann-bake) and the loader:
/// the format version, file names and the Draco attribute layout of every tile. The format is
/// described in docs/scene_pack.md. Change kScenePackVersion with any incompatible change.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace berann::scene_pack {

inline constexpr int kVersion = 1;
inline constexpr const char* kFormatName = "berann-scene-pack";
inline constexpr const char* kSceneFile = "scene.json";
inline constexpr const char* kTileFolder = "tiles";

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
