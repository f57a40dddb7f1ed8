/// @file
/// LocalFrame: WGS84 latitude/longitude/altitude <-> local ENU metres around a fixed origin
/// (GeographicLib LocalCartesian). The scene origin, the pose filter and the bake share it.
/// Not a projection library: CRS reprojection of city models is PROJ's job in the bake.
#pragma once

#include <memory>

#include <glm/vec3.hpp>

#include <berann/core/result.hpp>

namespace berann {

struct GeoPoint {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = 0.0;
};

/// Rejects NaN, latitude outside [-90, 90] and longitude outside [-180, 180].
Status validate(const GeoPoint& p);

class LocalFrame {
 public:
  explicit LocalFrame(const GeoPoint& origin);  ///< origin must validate (checked)
  ~LocalFrame();
  LocalFrame(const LocalFrame& other);
  LocalFrame& operator=(const LocalFrame& other);

  const GeoPoint& origin() const { return origin_; }
  glm::dvec3 to_enu(const GeoPoint& p) const;
  GeoPoint to_geo(const glm::dvec3& enu) const;

 private:
  struct Impl;
  GeoPoint origin_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace berann
