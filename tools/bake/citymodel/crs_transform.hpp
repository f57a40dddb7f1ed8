// CrsTransform: a city model's CRS (EPSG:7415 RD New + NAP, EPSG:28992, 2056, 25833, 6697,
// any PROJ-known code or definition) to WGS84 latitude/longitude, through PROJ.
// Horizontal only: a compound CRS is split and its height (NAP, LHN95, ...) is kept as the
// altitude, the same orthometric convention as SRTM, so buildings and terrain agree.
// Not a geodesy library: WGS84 <-> local ENU is berann::LocalFrame's job.
#pragma once

#include <memory>
#include <string>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>

namespace berann::bake {

// The spellings city models use for a CRS ("https://www.opengis.net/def/crs/EPSG/0/7415",
// "urn:ogc:def:crs:EPSG::28992", "EPSG:2056", "epsg:6697") -> "EPSG:<code>"; anything else is
// returned unchanged (PROJ may still know it: WKT, PROJJSON, "+proj=...").
std::string normalize_crs_name(const std::string& crs);

class CrsTransform {
 public:
  // Fails with "unknown CRS '<crs>': <PROJ's reason>" when PROJ cannot build it.
  static Result<CrsTransform> create(const std::string& crs);

  CrsTransform(CrsTransform&&) noexcept;
  CrsTransform& operator=(CrsTransform&&) noexcept;
  ~CrsTransform();

  const std::string& crs() const { return crs_; }  // normalised name
  // Easting/northing (x, y) in the source CRS, height z kept: lat/lon in degrees, alt = z.
  // A point PROJ cannot transform comes back with NaN coordinates (validate() rejects it).
  GeoPoint to_wgs84(double x, double y, double z) const;

 private:
  struct Impl;
  explicit CrsTransform(std::unique_ptr<Impl> impl, std::string crs);
  std::unique_ptr<Impl> impl_;
  std::string crs_;
};

}  // namespace berann::bake
