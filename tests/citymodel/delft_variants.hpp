// City models no shipped file is: Delft's CityJSON (../shared/data/citymodel/delft.city.json,
// EPSG:7415, 160 LoD1 buildings) raised to a real altitude, thinned out and spread over
// kilometres, or moved to Tokyo and written in geographic CRSs (EPSG:6697 as PLATEAU writes
// it, 4979, 4326) with either axis order, as CityGML 2.0 or CityJSON. Written at test time into
// a temporary folder; never committed.
#pragma once

#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <nlohmann/json.hpp>

#include <berann/geo/local_frame.hpp>

namespace berann::test {

// Delft's CityJSON document.
nlohmann::json read_delft(const std::string& path);

// Every height raised by `dz_m` (the transform's z translation and the declared extent).
nlohmann::json raised(nlohmann::json delft, double dz_m);

// Only the first offsets.size() buildings, building i moved by offsets[i] (metres east,
// north in RD New); every other object dropped.
nlohmann::json spread(nlohmann::json delft, const std::vector<glm::dvec2>& offsets);

// Where Delft's buildings go: the same local ENU offsets from `to` as they have from
// delft_origin() (city_model_fixtures.hpp), so shapes and sizes are kept; heights raised by
// `dz_m`.
struct Move {
  GeoPoint to;
  double dz_m = 0.0;
};

enum class AxisOrder { lat_lon, lon_lat };

// CityGML 2.0 of the moved buildings as lod1Solids, srsName `srs` (e.g.
// "http://www.opengis.net/def/crs/EPSG/0/6697"), coordinates in `order` and the height.
std::string moved_citygml(const nlohmann::json& delft, const Move& move, const std::string& srs,
                          AxisOrder order);
// The same as CityJSON 2.0 (no transform), referenceSystem `srs`.
std::string moved_cityjson(const nlohmann::json& delft, const Move& move, const std::string& srs,
                           AxisOrder order);

}  // namespace berann::test
