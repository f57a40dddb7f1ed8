// SRTM DEM import: SRTM3 (1201 x 1201) and SRTM1 (3601 x 3601) .hgt tiles, plain or zipped
// (.hgt.zip); big-endian int16 metres above the geoid, row 0 at the north edge, the SW corner
// from the tile name (N43E007). Voids (-32768) are filled: layer by layer from the valid
// neighbours (inverse-distance weights), then relaxed (Laplace) so the patch is smooth; each is
// counted ("dem:void_filled"). import_srtm() resamples the tile (bilinear) onto a regular ENU
// grid over [min_enu, max_enu]; heights are LocalFrame ENU z, like every other bake input.
// Not done: mosaics of several tiles (points outside the one tile clamp to its edge and are
// counted "dem:outside_tile"), GeoTIFF or other DEM formats.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include "bake/dem/terrain_grid.hpp"
#include "bake/import_report.hpp"
#include "bake/model.hpp"

namespace berann::bake {

inline constexpr std::int16_t kSrtmVoid = -32768;

struct SrtmTile {
  std::string name;       // "N43E007"
  int south_lat_deg = 0;  // SW corner
  int west_lon_deg = 0;
  int samples = 0;                // per row and per column: 1201 (3") or 3601 (1")
  std::vector<std::int16_t> raw;  // as in the file, voids included; row 0 = north edge
  std::vector<float> filled_m;    // the same samples, voids filled
  std::size_t void_count = 0;
  double step_deg() const { return 1.0 / (samples - 1); }
};

// Reads and void-fills a tile. Errors name the file: unreadable, a zip without a .hgt entry,
// a size that is neither 2,884,802 (SRTM3) nor 25,934,402 bytes (SRTM1), a name that is not
// like N43E007, a tile with no valid sample.
Result<SrtmTile> read_srtm_tile(const std::string& path);

// The raw sample nearest to (lat, lon): row round((north - lat) / step), column
// round((lon - west) / step), clamped to the tile; kSrtmVoid where the file has a void.
std::int16_t srtm_sample(const SrtmTile& tile, double lat_deg, double lon_deg);

// Bilinear over the filled samples, clamped at the tile's edges.
double srtm_height_at(const SrtmTile& tile, double lat_deg, double lon_deg);

struct SrtmOptions {
  double spacing_m = 0.0;  // grid spacing; 0 = the tile's east-west sample spacing there
};

// Limits import_srtm() checks before it allocates: a spacing below kMinSpacing_m (other than
// 0) or a grid of more than kMaxGridPoints samples (4096 x 4096, 64 MiB of heights) is an error.
inline constexpr double kMinSpacing_m = 0.1;
inline constexpr std::size_t kMaxGridPoints = 4096u * 4096u;

// The tile resampled onto a TerrainGrid whose first sample is min_enu and last max_enu.
// Counts "dem:sample" (tile samples), "dem:void_filled", "dem:outside_tile" (grid points
// clamped to the tile's edge, with one warning) and "terrain_grid_point".
Result<TerrainGrid> import_srtm(const std::string& path, const LocalFrame& frame,
                                const glm::dvec2& min_enu, const glm::dvec2& max_enu,
                                ImportReport& report, const SrtmOptions& options = {});

}  // namespace berann::bake
