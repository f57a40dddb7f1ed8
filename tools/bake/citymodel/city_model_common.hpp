// Internal to the city model importers: CRS choice and the declared/measured bounds of a
// file in its own CRS, turned into a WGS84 GeoExtent. Not a public API (city_model_import.hpp).
#pragma once

#include <string>

#include <glm/vec3.hpp>

#include <berann/core/result.hpp>
#include "bake/citymodel/building_assembly.hpp"
#include "bake/citymodel/city_model_import.hpp"

namespace berann::bake {

// The CRS to use: options.crs_override, else the file's `declared` one, else
// options.crs_if_missing; an error naming the file when none is known.
Result<std::string> resolve_crs(const std::string& declared, const std::string& path,
                                const CityModelOptions& options);

struct SourceBounds {
  glm::dvec3 min{0.0};
  glm::dvec3 max{0.0};
  std::string crs;  // resolved
};

// resolve_crs() and the PROJ transform to the frame, errors naming the file. `data` (the
// box of the file's coordinates) decides a geographic CRS's axis order with
// CrsTransform::choose_axis_order; when it goes against the CRS's own order, that is counted
// ("crs:axis_order_from_data") and warned about in `report`.
Result<Reprojector> make_reprojector(const std::string& declared, const std::string& path,
                                     const CityModelOptions& options, const LocalFrame& frame,
                                     const SourceBounds& data, ImportReport& report);

// Transforms the box's corners and edge midpoints to WGS84; errors name the file and CRS.
Result<GeoExtent> extent_from_bounds(const SourceBounds& bounds, const std::string& path,
                                     const CityModelOptions& options);

Result<SourceBounds> cityjson_bounds(const std::string& path, const CityModelOptions& options);
Result<SourceBounds> citygml_bounds(const std::string& path, const CityModelOptions& options);

// "Building", "BuildingPart": the CityJSON/CityGML type names of what the importers keep.
inline std::string skipped_key(const std::string& type) {
  return "skipped:" + type;
}

}  // namespace berann::bake
