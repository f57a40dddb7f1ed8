#include "citymodel/delft_variants.hpp"

#include <fstream>
#include <map>

#include <glm/vec3.hpp>

#include <berann/core/check.hpp>
#include <berann/core/text_fields.hpp>
#include "bake/citymodel/crs_transform.hpp"
#include "citymodel/city_model_fixtures.hpp"

namespace berann::test {

namespace {

using nlohmann::json;

// Calls fn(index) for each vertex index of a Solid's boundaries (shells, surfaces, rings).
template <typename Fn>
void for_each_solid_index(json& boundaries, const Fn& fn) {
  for (json& shell : boundaries)
    for (json& surface : shell)
      for (json& ring : surface)
        for (json& index : ring) fn(index);
}

std::vector<std::string> building_ids(const json& delft) {
  std::vector<std::string> ids;
  for (const auto& [id, object] : delft.at("CityObjects").items())
    if (object["type"] == "Building") ids.push_back(id);
  return ids;
}

// Every vertex of the file, moved: RD New + NAP -> WGS84 -> ENU at delft_origin() -> the same
// ENU (raised) at move.to -> WGS84.
std::vector<GeoPoint> moved_vertices(const json& delft, const Move& move) {
  auto rd = bake::CrsTransform::create("EPSG:7415");
  BERANN_CHECK(rd.ok(), "PROJ knows EPSG:7415");
  const LocalFrame from(delft_origin()), to(move.to);
  const json& scale = delft.at("transform").at("scale");
  const json& translate = delft.at("transform").at("translate");
  std::vector<GeoPoint> out;
  for (const json& v : delft.at("vertices")) {
    glm::dvec3 p;
    for (int k = 0; k < 3; ++k)
      p[k] = v.at(k).get<double>() * scale.at(k).get<double>() + translate.at(k).get<double>();
    const glm::dvec3 enu = from.to_enu(rd->to_wgs84(p.x, p.y, p.z)) + glm::dvec3(0, 0, move.dz_m);
    out.push_back(to.to_geo(enu));
  }
  return out;
}

void append_coordinates(std::string& out, const GeoPoint& g, AxisOrder order) {
  const bool lat_first = order == AxisOrder::lat_lon;
  text::append_fixed(out, lat_first ? g.lat_deg : g.lon_deg, 10);
  out += ' ';
  text::append_fixed(out, lat_first ? g.lon_deg : g.lat_deg, 10);
  out += ' ';
  text::append_fixed(out, g.alt_m, 4);
  out += ' ';
}

}  // namespace

json read_delft(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

json raised(json delft, double dz_m) {
  delft["transform"]["translate"][2] = delft["transform"]["translate"][2].get<double>() + dz_m;
  json& extent = delft["metadata"]["geographicalExtent"];
  for (const int k : {2, 5}) extent[k] = extent[k].get<double>() + dz_m;
  return delft;
}

json spread(json delft, const std::vector<glm::dvec2>& offsets) {
  const std::vector<std::string> ids = building_ids(delft);
  BERANN_CHECK(offsets.size() <= ids.size(), "spread: Delft has 160 buildings");
  const json& scale = delft["transform"]["scale"];
  json objects = json::object();
  json vertices = json::array();
  for (std::size_t b = 0; b < offsets.size(); ++b) {
    json building = delft["CityObjects"][ids[b]];
    std::map<std::int64_t, std::int64_t> renumbered;  // each building gets its own vertices
    for (json& geometry : building["geometry"]) {
      for_each_solid_index(geometry["boundaries"], [&](json& index) {
        const std::int64_t old = index.get<std::int64_t>();
        auto [it, fresh] = renumbered.emplace(old, static_cast<std::int64_t>(vertices.size()));
        if (fresh) {
          json v = delft["vertices"][static_cast<std::size_t>(old)];
          for (int k = 0; k < 2; ++k)
            v[k] = v[k].get<std::int64_t>() +
                   static_cast<std::int64_t>(offsets[b][k] / scale[k].get<double>());
          vertices.push_back(v);
        }
        index = it->second;
      });
    }
    objects[ids[b]] = std::move(building);
  }
  delft["CityObjects"] = std::move(objects);
  delft["vertices"] = std::move(vertices);
  delft["metadata"].erase("geographicalExtent");  // the extent comes from the vertices
  return delft;
}

std::string moved_citygml(const json& delft, const Move& move, const std::string& srs,
                          AxisOrder order) {
  const std::vector<GeoPoint> geo = moved_vertices(delft, move);
  std::string gml = R"(<?xml version="1.0" encoding="UTF-8"?>
<core:CityModel xmlns:core="http://www.opengis.net/citygml/2.0"
  xmlns:bldg="http://www.opengis.net/citygml/building/2.0" xmlns:gml="http://www.opengis.net/gml">
<gml:boundedBy><gml:Envelope srsName=")" +
                    srs + R"(" srsDimension="3"><gml:lowerCorner>)";
  GeoPoint lo{90, 180, 1e9}, hi{-90, -180, -1e9};
  for (const GeoPoint& g : geo) {
    lo = {std::min(lo.lat_deg, g.lat_deg), std::min(lo.lon_deg, g.lon_deg),
          std::min(lo.alt_m, g.alt_m)};
    hi = {std::max(hi.lat_deg, g.lat_deg), std::max(hi.lon_deg, g.lon_deg),
          std::max(hi.alt_m, g.alt_m)};
  }
  append_coordinates(gml, lo, order);
  gml += "</gml:lowerCorner><gml:upperCorner>";
  append_coordinates(gml, hi, order);
  gml += "</gml:upperCorner></gml:Envelope></gml:boundedBy>\n";
  for (const std::string& id : building_ids(delft)) {
    json building = delft.at("CityObjects").at(id);
    gml += "<core:cityObjectMember><bldg:Building gml:id=\"" + id +
           "\"><bldg:lod1Solid><gml:Solid><gml:exterior><gml:CompositeSurface>\n";
    for (json& shell : building["geometry"][0]["boundaries"]) {
      for (json& surface : shell) {
        gml += "<gml:surfaceMember><gml:Polygon>";
        for (std::size_t r = 0; r < surface.size(); ++r) {
          const char* side = r == 0 ? "exterior" : "interior";
          gml += std::string("<gml:") + side + "><gml:LinearRing><gml:posList srsDimension=\"3\">";
          for (const json& index : surface[r])
            append_coordinates(gml, geo[index.get<std::size_t>()], order);
          append_coordinates(gml, geo[surface[r][0].get<std::size_t>()], order);  // closed
          gml += std::string("</gml:posList></gml:LinearRing></gml:") + side + ">";
        }
        gml += "</gml:Polygon></gml:surfaceMember>\n";
      }
    }
    gml +=
        "</gml:CompositeSurface></gml:exterior></gml:Solid></bldg:lod1Solid>"
        "</bldg:Building></core:cityObjectMember>\n";
  }
  return gml + "</core:CityModel>\n";
}

std::string moved_cityjson(const json& delft, const Move& move, const std::string& srs,
                           AxisOrder order) {
  json out = delft;
  json vertices = json::array();
  for (const GeoPoint& g : moved_vertices(delft, move)) {
    const bool lat_first = order == AxisOrder::lat_lon;
    vertices.push_back(
        {lat_first ? g.lat_deg : g.lon_deg, lat_first ? g.lon_deg : g.lat_deg, g.alt_m});
  }
  out["vertices"] = std::move(vertices);
  out.erase("transform");
  out["metadata"] = {{"referenceSystem", srs}};
  return out.dump();
}

}  // namespace berann::test
