#include "bake/citymodel/crs_transform.hpp"

#include <cctype>
#include <cmath>
#include <limits>
#include <regex>
#include <utility>

#include <proj.h>

namespace berann::bake {

std::string normalize_crs_name(const std::string& crs) {
  // "EPSG/0/7415" (OGC URL), "EPSG::7415" / "EPSG:7415" (URN, short form).
  static const std::regex epsg(R"(EPSG(?:/[0-9.]+/|::?|:[0-9.]+:)([0-9]+)\s*$)", std::regex::icase);
  std::smatch m;
  if (std::regex_search(crs, m, epsg)) return "EPSG:" + m[1].str();
  return crs;
}

namespace {
struct ContextDeleter {
  void operator()(PJ_CONTEXT* c) const { proj_context_destroy(c); }
};
struct PjDeleter {
  void operator()(PJ* p) const { proj_destroy(p); }
};
using ContextPtr = std::unique_ptr<PJ_CONTEXT, ContextDeleter>;
using PjPtr = std::unique_ptr<PJ, PjDeleter>;

// Whether the CRS's first axis points north (a latitude or northing first).
bool first_axis_north(PJ_CONTEXT* ctx, const PJ* crs) {
  PjPtr cs(proj_crs_get_coordinate_system(ctx, crs));
  const char* direction = nullptr;
  if (!cs ||
      proj_cs_get_axis_info(ctx, cs.get(), 0, nullptr, nullptr, &direction, nullptr, nullptr,
                            nullptr, nullptr) == 0 ||
      direction == nullptr)
    return false;
  return std::string(direction) == "north" || std::string(direction) == "North";
}

// Whether PROJ reads `name` as a code or a definition: "AUTH:CODE", an OGC URN or URL, WKT,
// PROJJSON or a "+proj=" string. Anything else proj_create looks up by name through its whole
// database (about a second per unknown name, nine under the sanitizers): not done.
bool proj_definition(const std::string& name) {
  static const std::regex code(R"(^[A-Za-z][A-Za-z0-9_]*:[A-Za-z0-9_.]+$)");
  static const std::regex ogc(R"(^(urn:ogc:def:|https?://www\.opengis\.net/def/))",
                              std::regex::icase);
  static const std::regex wkt(R"(^\s*[A-Z_0-9]+\s*\[)");
  static const std::regex proj_string(R"(^\s*\+?proj=)");
  const std::size_t first = name.find_first_not_of(" \t\r\n");
  return std::regex_search(name, code) || std::regex_search(name, ogc) ||
         std::regex_search(name, wkt) || std::regex_search(name, proj_string) ||
         (first != std::string::npos && name[first] == '{');
}

std::string proj_reason(PJ_CONTEXT* ctx) {
  const int err = proj_context_errno(ctx);
  const char* text = err != 0 ? proj_context_errno_string(ctx, err) : nullptr;
  return text != nullptr ? text : "not a CRS PROJ knows";
}
}  // namespace

struct CrsTransform::Impl {
  ContextPtr ctx;
  PjPtr transform;
};

CrsTransform::CrsTransform(std::unique_ptr<Impl> impl, std::string crs)
    : impl_(std::move(impl)), crs_(std::move(crs)) {}
CrsTransform::CrsTransform(CrsTransform&&) noexcept = default;
CrsTransform& CrsTransform::operator=(CrsTransform&&) noexcept = default;
CrsTransform::~CrsTransform() = default;

Result<CrsTransform> CrsTransform::create(const std::string& crs) {
  const std::string name = normalize_crs_name(crs);
  if (!proj_definition(name))
    return Error{"unknown CRS '" + crs +
                 "': expected an EPSG code (EPSG:7415), an OGC URN or URL, WKT, PROJJSON or a "
                 "+proj= string"};
  auto impl = std::make_unique<Impl>();
  impl->ctx.reset(proj_context_create());
  if (!impl->ctx) return Error{"PROJ: cannot create a context"};
  proj_log_level(impl->ctx.get(), PJ_LOG_NONE);  // errors are reported through Result
  PJ_CONTEXT* ctx = impl->ctx.get();

  PjPtr source(proj_create(ctx, name.c_str()));
  if (!source || proj_is_crs(source.get()) == 0)
    return Error{"unknown CRS '" + crs + "': " + proj_reason(ctx)};
  if (proj_get_type(source.get()) == PJ_TYPE_COMPOUND_CRS) {
    PjPtr horizontal(proj_crs_get_sub_crs(ctx, source.get(), 0));
    if (!horizontal) return Error{"CRS '" + crs + "': compound CRS without a horizontal part"};
    source = std::move(horizontal);
  }
  PjPtr target(proj_create(ctx, "EPSG:4326"));
  if (!target) return Error{"PROJ: EPSG:4326 unavailable (is proj.db installed?)"};
  PjPtr raw(proj_create_crs_to_crs_from_pj(ctx, source.get(), target.get(), nullptr, nullptr));
  if (!raw) return Error{"CRS '" + crs + "': no transformation to WGS84: " + proj_reason(ctx)};
  impl->transform.reset(proj_normalize_for_visualization(ctx, raw.get()));  // lon, lat order
  if (!impl->transform) return Error{"CRS '" + crs + "': " + proj_reason(ctx)};
  const PJ_TYPE type = proj_get_type(source.get());
  const bool geographic = type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_GEOGRAPHIC_3D_CRS;
  const bool lat_first = geographic && first_axis_north(ctx, source.get());
  CrsTransform t(std::move(impl), name);
  t.geographic_ = geographic;
  t.authority_lat_first_ = t.lat_first_ = lat_first;
  return t;
}

Result<CrsTransform::AxisChoice> CrsTransform::choose_axis_order(double min_first, double max_first,
                                                                 double min_second,
                                                                 double max_second,
                                                                 const std::string& order) {
  if (order != "" && order != "lat,lon" && order != "lon,lat")
    return Error{"axis order '" + order + "': expected \"lat,lon\" or \"lon,lat\""};
  if (!geographic_) return AxisChoice{};
  const auto latitudes = [](double lo, double hi) { return lo >= -90.0 && hi <= 90.0; };
  if (order.empty()) {
    lat_first_ = authority_lat_first_;
    if (lat_first_ && !latitudes(min_first, max_first) && latitudes(min_second, max_second))
      lat_first_ = false;
    if (!lat_first_ && !latitudes(min_second, max_second) && latitudes(min_first, max_first))
      lat_first_ = true;
  } else {
    lat_first_ = order == "lat,lon";
  }
  return AxisChoice{lat_first_ ? "lat,lon" : "lon,lat", lat_first_ != authority_lat_first_};
}

GeoPoint CrsTransform::to_wgs84(double x, double y, double z) const {
  if (lat_first_) std::swap(x, y);  // the transform takes longitude, latitude
  const PJ_COORD out = proj_trans(impl_->transform.get(), PJ_FWD, proj_coord(x, y, 0.0, 0.0));
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  if (!std::isfinite(out.lp.lam) || !std::isfinite(out.lp.phi) || out.lp.lam == HUGE_VAL)
    return GeoPoint{nan, nan, nan};
  return GeoPoint{out.xy.y, out.xy.x, z};
}

}  // namespace berann::bake
