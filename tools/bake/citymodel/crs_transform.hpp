// CrsTransform: a city model's CRS (EPSG:7415 RD New + NAP, EPSG:28992, 2056, 25833, 6697,
// 4979, 4326, any PROJ-known code or definition) to WGS84 latitude/longitude, through PROJ.
// Horizontal only: a compound CRS is split and its height (NAP, LHN95, JGD2011 height, ...) is
// kept as the altitude, the same orthometric convention as SRTM, so buildings and terrain
// agree. Projected CRSs take (easting, northing). Geographic ones (EPSG:6697's JGD2011,
// 4979, 4326) take their authority's axis order (latitude first for EPSG codes, as GML and
// PLATEAU write them) unless the data say otherwise (choose_axis_order).
// Not a geodesy library: WGS84 <-> local ENU is berann::LocalFrame's job.
#pragma once

#include <memory>
#include <string>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>

namespace berann::bake {

// The spellings city models use for a CRS ("https://www.opengis.net/def/crs/EPSG/0/7415",
// "urn:ogc:def:crs:EPSG::28992", "EPSG:2056", "epsg:6697") -> "EPSG:<code>"; anything else is
// returned unchanged (PROJ may still know it: another AUTH:CODE, WKT, PROJJSON, "+proj=...").
std::string normalize_crs_name(const std::string& crs);

class CrsTransform {
 public:
  // Fails with "unknown CRS '<crs>': <PROJ's reason>" when PROJ cannot build it, and at once
  // for a name that is no code or definition (PROJ would search its database for it).
  static Result<CrsTransform> create(const std::string& crs);

  CrsTransform(CrsTransform&&) noexcept;
  CrsTransform& operator=(CrsTransform&&) noexcept;
  ~CrsTransform();

  const std::string& crs() const { return crs_; }  // normalised name
  bool geographic() const { return geographic_; }

  // For a geographic CRS: which of the file's first two coordinates is the latitude. The
  // authority's order, unless the coordinates' box (min, max of the first two) rules it out:
  // values beyond +-90 can only be longitudes. `order` "lat,lon" / "lon,lat" forces it, ""
  // decides so. Returns the order used ("lat,lon" or "lon,lat"; "" for a projected CRS) and
  // whether it differs from the authority's; an unknown `order` is an error.
  struct AxisChoice {
    std::string order;
    bool against_authority = false;
  };
  Result<AxisChoice> choose_axis_order(double min_first, double max_first, double min_second,
                                       double max_second, const std::string& order = "");
  // Easting/northing (x, y) in the source CRS, height z kept: lat/lon in degrees, alt = z.
  // A point PROJ cannot transform comes back with NaN coordinates (validate() rejects it).
  GeoPoint to_wgs84(double x, double y, double z) const;

 private:
  struct Impl;
  explicit CrsTransform(std::unique_ptr<Impl> impl, std::string crs);
  std::unique_ptr<Impl> impl_;
  std::string crs_;
  bool geographic_ = false;
  bool authority_lat_first_ = false;
  bool lat_first_ = false;  // the file's first coordinate is the latitude
};

}  // namespace berann::bake
