// City model importers: CityJSON (0.6 .. 2.0: transform/scale, "CRS", metadata.crs.epsg,
// metadata.referenceSystem) and CityGML 1.0/2.0 (libcitygml) buildings -> berann::bake::Building.
// Building and BuildingPart objects, the highest LoD each has (LoD1/LoD2 Solid, MultiSurface,
// CompositeSurface, MultiSolid, CompositeSolid); faces triangulated (holes kept) into
// `surfaces`, ground faces as footprint BuildingParts with heights above the building's lowest
// point (its ENU z in tags["base_z_m"]). Coordinates go source CRS -> WGS84 (PROJ, horizontal;
// heights kept as the file's orthometric heights) -> LocalFrame ENU.
// Not imported: roads, vegetation, land use, water, terrain (TIN), textures, materials,
// implicit geometry (templates); they are counted as "skipped:<type>".
#pragma once

#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include "bake/import_report.hpp"
#include "bake/model.hpp"

namespace berann::bake {

struct CityModelOptions {
  // The CRS of a file that names none (Den Haag's CityJSON 0.8): "EPSG:28992". Empty: such a
  // file is an error that says to set it (berann-bake --citymodel-crs).
  std::string crs_if_missing;
  // Ignore the file's CRS and use this one.
  std::string crs_override;
  // A geographic CRS's axis order in the file, "lat,lon" or "lon,lat"; empty: the CRS's own
  // (latitude first for EPSG:4326, 4979, 6697), unless the coordinates rule it out (a first
  // coordinate beyond +-90 is a longitude), which is counted and warned about.
  std::string axis_order = "";
};

// WGS84 bounds of a city model, to choose a LocalFrame origin before importing.
struct GeoExtent {
  double min_lat_deg = 0.0;
  double min_lon_deg = 0.0;
  double max_lat_deg = 0.0;
  double max_lon_deg = 0.0;
  double min_alt_m = 0.0;
  double max_alt_m = 0.0;
  std::string crs;  // the source CRS, normalised ("EPSG:7415")
  GeoPoint center() const {
    return GeoPoint{0.5 * (min_lat_deg + max_lat_deg), 0.5 * (min_lon_deg + max_lon_deg),
                    min_alt_m};
  }
};

// Errors (whole file unusable) name the file: unreadable, not JSON (with line and column),
// not CityJSON, unsupported version, no or unknown CRS. Bad parts of a good file (an
// out-of-range vertex index, a degenerate face, an object without geometry) are counted in
// `report` with a warning naming the object, and the rest is imported.
Result<std::vector<Building>> import_cityjson(const std::string& path, const LocalFrame& frame,
                                              ImportReport& report,
                                              const CityModelOptions& options = {});

Result<std::vector<Building>> import_citygml(const std::string& path, const LocalFrame& frame,
                                             ImportReport& report,
                                             const CityModelOptions& options = {});

// By content: a file starting with '{' is CityJSON, one starting with '<' is CityGML.
Result<std::vector<Building>> import_city_model(const std::string& path, const LocalFrame& frame,
                                                ImportReport& report,
                                                const CityModelOptions& options = {});

// The file's CRS and WGS84 bounds, from its declared extent (CityJSON
// metadata.geographicalExtent, the CityGML gml:Envelope) or, without one, from its vertices.
Result<GeoExtent> city_model_extent(const std::string& path, const CityModelOptions& options = {});

}  // namespace berann::bake
