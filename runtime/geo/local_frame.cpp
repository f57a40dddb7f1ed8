#include <berann/geo/local_frame.hpp>

#include <cmath>
#include <string>

#include <GeographicLib/LocalCartesian.hpp>

#include <berann/core/check.hpp>

namespace berann {

Status validate(const GeoPoint& p) {
  if (!std::isfinite(p.lat_deg) || !std::isfinite(p.lon_deg) || !std::isfinite(p.alt_m))
    return Error{"geo point has a non-finite coordinate"};
  if (p.lat_deg < -90.0 || p.lat_deg > 90.0)
    return Error{"latitude " + std::to_string(p.lat_deg) + " outside [-90, 90]"};
  if (p.lon_deg < -180.0 || p.lon_deg > 180.0)
    return Error{"longitude " + std::to_string(p.lon_deg) + " outside [-180, 180]"};
  return ok_status();
}

struct LocalFrame::Impl {
  GeographicLib::LocalCartesian lc;
};

LocalFrame::LocalFrame(const GeoPoint& origin) : origin_(origin) {
  BERANN_CHECK(validate(origin).ok(), "LocalFrame origin must be a valid WGS84 point");
  impl_ = std::make_unique<Impl>(Impl{GeographicLib::LocalCartesian(
      origin.lat_deg, origin.lon_deg, origin.alt_m, GeographicLib::Geocentric::WGS84())});
}
LocalFrame::~LocalFrame() = default;
LocalFrame::LocalFrame(const LocalFrame& other)
    : origin_(other.origin_), impl_(std::make_unique<Impl>(*other.impl_)) {}
LocalFrame& LocalFrame::operator=(const LocalFrame& other) {
  if (this != &other) {
    origin_ = other.origin_;
    impl_ = std::make_unique<Impl>(*other.impl_);
  }
  return *this;
}

glm::dvec3 LocalFrame::to_enu(const GeoPoint& p) const {
  glm::dvec3 enu;
  impl_->lc.Forward(p.lat_deg, p.lon_deg, p.alt_m, enu.x, enu.y, enu.z);
  return enu;
}

GeoPoint LocalFrame::to_geo(const glm::dvec3& enu) const {
  GeoPoint p;
  impl_->lc.Reverse(enu.x, enu.y, enu.z, p.lat_deg, p.lon_deg, p.alt_m);
  return p;
}

}  // namespace berann
