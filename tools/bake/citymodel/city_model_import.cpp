#include <algorithm>
#include <cmath>
#include <fstream>

#include "bake/citymodel/city_model_common.hpp"
#include "bake/citymodel/crs_transform.hpp"

namespace berann::bake {

Result<std::string> resolve_crs(const std::string& declared, const std::string& path,
                                const CityModelOptions& options) {
  if (!options.crs_override.empty()) return options.crs_override;
  if (!declared.empty()) return declared;
  if (!options.crs_if_missing.empty()) return options.crs_if_missing;
  return Error{path +
               ": the file names no CRS; give it (berann-bake --citymodel-crs EPSG:28992, "
               "CityModelOptions::crs_if_missing)"};
}

namespace {
// The CRS's transform, its axis order chosen from the box of the file's coordinates.
Result<CrsTransform> transform_for(const std::string& crs, const SourceBounds& data,
                                   const std::string& path, const CityModelOptions& options,
                                   CrsTransform::AxisChoice& choice) {
  Result<CrsTransform> transform = CrsTransform::create(crs);
  if (!transform) return Error{path + ": " + transform.error().message};
  auto chosen = transform->choose_axis_order(data.min.x, data.max.x, data.min.y, data.max.y,
                                             options.axis_order);
  if (!chosen) return Error{path + ": " + chosen.error().message};
  choice = *chosen;
  return transform;
}
}  // namespace

Result<Reprojector> make_reprojector(const std::string& declared, const std::string& path,
                                     const CityModelOptions& options, const LocalFrame& frame,
                                     const SourceBounds& data, ImportReport& report) {
  Result<std::string> crs = resolve_crs(declared, path, options);
  if (!crs) return crs.error();
  CrsTransform::AxisChoice choice;
  Result<CrsTransform> transform = transform_for(*crs, data, path, options, choice);
  if (!transform) return transform.error();
  if (choice.against_authority && options.axis_order.empty()) {
    report.count("crs:axis_order_from_data");
    report.warn(path + ": " + transform->crs() + " puts the other axis first, but the first " +
                "coordinates cannot be latitudes; read as " + choice.order);
  }
  return Reprojector(std::move(*transform), frame);
}

Result<GeoExtent> extent_from_bounds(const SourceBounds& bounds, const std::string& path,
                                     const CityModelOptions& options) {
  CrsTransform::AxisChoice choice;
  Result<CrsTransform> transform = transform_for(bounds.crs, bounds, path, options, choice);
  if (!transform) return transform.error();
  GeoExtent extent;
  extent.crs = transform->crs();
  extent.min_lat_deg = extent.min_lon_deg = 1e9;
  extent.max_lat_deg = extent.max_lon_deg = -1e9;
  extent.min_alt_m = bounds.min.z;
  extent.max_alt_m = bounds.max.z;
  for (double fx : {0.0, 0.5, 1.0}) {
    for (double fy : {0.0, 0.5, 1.0}) {
      const GeoPoint p =
          transform->to_wgs84(bounds.min.x + fx * (bounds.max.x - bounds.min.x),
                              bounds.min.y + fy * (bounds.max.y - bounds.min.y), bounds.min.z);
      if (!validate(p).ok())
        return Error{path + ": extent corner (" + std::to_string(bounds.min.x) + ", " +
                     std::to_string(bounds.min.y) + ") does not transform from " + extent.crs +
                     " to WGS84 (wrong CRS for these coordinates?)"};
      extent.min_lat_deg = std::min(extent.min_lat_deg, p.lat_deg);
      extent.max_lat_deg = std::max(extent.max_lat_deg, p.lat_deg);
      extent.min_lon_deg = std::min(extent.min_lon_deg, p.lon_deg);
      extent.max_lon_deg = std::max(extent.max_lon_deg, p.lon_deg);
    }
  }
  return extent;
}

namespace {
enum class Format { cityjson, citygml, unknown };
Format sniff(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char c = 0;
  while (in.get(c)) {
    if (c == '{') return Format::cityjson;
    if (c == '<') return Format::citygml;
    if (!std::isspace(static_cast<unsigned char>(c)) && c != '\xEF' && c != '\xBB' && c != '\xBF')
      return Format::unknown;
  }
  return Format::unknown;
}
Error unknown_format(const std::string& path) {
  if (!std::ifstream(path)) return Error{"cannot open " + path};
  return Error{path + ": neither CityJSON (a JSON object) nor CityGML (XML)"};
}
}  // namespace

Result<std::vector<Building>> import_city_model(const std::string& path, const LocalFrame& frame,
                                                ImportReport& report,
                                                const CityModelOptions& options) {
  switch (sniff(path)) {
    case Format::cityjson:
      return import_cityjson(path, frame, report, options);
    case Format::citygml:
      return import_citygml(path, frame, report, options);
    case Format::unknown:
      break;
  }
  return unknown_format(path);
}

Result<GeoExtent> city_model_extent(const std::string& path, const CityModelOptions& options) {
  Result<SourceBounds> bounds = Error{};
  switch (sniff(path)) {
    case Format::cityjson:
      bounds = cityjson_bounds(path, options);
      break;
    case Format::citygml:
      bounds = citygml_bounds(path, options);
      break;
    case Format::unknown:
      return unknown_format(path);
  }
  if (!bounds) return bounds.error();
  return extent_from_bounds(*bounds, path, options);
}

}  // namespace berann::bake
