#include "citymodel/city_model_fixtures.hpp"

#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

#include "bake/geometry/polygon_math.hpp"

namespace berann::test {

namespace {
const char* kBoxVertices =
    "[[0,0,0],[10000,0,0],[10000,10000,0],[0,10000,0],"
    "[0,0,10000],[10000,0,10000],[10000,10000,10000],[0,10000,10000]]";

const char* kBoxObjects = R"({"box": {"type": "Building", "attributes": {"name": "Box"},
  "geometry": [{"type": "Solid", "lod": "1.2",
    "boundaries": [[[[0,3,2,1]], [[4,5,6,7]], [[0,1,5,4]], [[1,2,6,5]], [[2,3,7,6]], [[3,0,4,7]]]],
    "semantics": {"surfaces": [{"type": "GroundSurface"}, {"type": "RoofSurface"},
                               {"type": "WallSurface"}],
                  "values": [[0, 1, 2, 2, 2, 2]]}}]}})";

// GML corner list of one face of the box: corners given as (x, y, z) offsets in metres.
std::string gml_ring(std::initializer_list<glm::dvec3> corners) {
  std::string pos;
  auto add = [&](const glm::dvec3& c) {
    char text[96];
    std::snprintf(text, sizeof(text), "%.3f %.3f %.3f ", kBoxX + c.x, kBoxY + c.y, c.z);
    pos += text;
  };
  for (const glm::dvec3& c : corners) add(c);
  add(*corners.begin());
  return "<gml:Polygon><gml:exterior><gml:LinearRing><gml:posList srsDimension=\"3\">" + pos +
         "</gml:posList></gml:LinearRing></gml:exterior></gml:Polygon>";
}

std::string gml_surface(const std::string& type, const std::string& ring) {
  return "<bldg:boundedBy><bldg:" + type +
         "><bldg:lod2MultiSurface><gml:MultiSurface>"
         "<gml:surfaceMember>" +
         ring +
         "</gml:surfaceMember></gml:MultiSurface>"
         "</bldg:lod2MultiSurface></bldg:" +
         type + "></bldg:boundedBy>";
}
}  // namespace

std::string box_cityjson(const std::string& header, const std::string& objects,
                         const std::string& vertices) {
  return std::string(R"({"type": "CityJSON", )") + header + R"(, "CityObjects": )" +
         (objects.empty() ? kBoxObjects : objects) + R"(, "vertices": )" +
         (vertices.empty() ? kBoxVertices : vertices) + "}";
}

std::string box_citygml(const std::string& version, bool with_srs, bool with_envelope) {
  const std::string ns = version == "1.0" ? "1.0" : "2.0";
  const std::string gml = "http://www.opengis.net/gml";
  const std::string srs = with_srs ? R"( srsName="urn:ogc:def:crs:EPSG::28992")" : "";
  const std::string envelope = "<gml:boundedBy><gml:Envelope" + srs +
                               "><gml:lowerCorner>85000 447500 0</gml:lowerCorner>"
                               "<gml:upperCorner>85010 447510 10</gml:upperCorner>"
                               "</gml:Envelope></gml:boundedBy>";
  using V = glm::dvec3;
  const std::string surfaces =
      gml_surface("GroundSurface", gml_ring({V(0, 0, 0), V(0, 10, 0), V(10, 10, 0), V(10, 0, 0)})) +
      gml_surface("RoofSurface",
                  gml_ring({V(0, 0, 10), V(10, 0, 10), V(10, 10, 10), V(0, 10, 10)})) +
      gml_surface("WallSurface", gml_ring({V(0, 0, 0), V(10, 0, 0), V(10, 0, 10), V(0, 0, 10)})) +
      gml_surface("WallSurface",
                  gml_ring({V(10, 0, 0), V(10, 10, 0), V(10, 10, 10), V(10, 0, 10)})) +
      gml_surface("WallSurface",
                  gml_ring({V(10, 10, 0), V(0, 10, 0), V(0, 10, 10), V(10, 10, 10)})) +
      gml_surface("WallSurface", gml_ring({V(0, 10, 0), V(0, 0, 0), V(0, 0, 10), V(0, 10, 10)}));
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<core:CityModel xmlns:core="http://www.opengis.net/citygml/)" +
         ns + R"("
  xmlns:bldg="http://www.opengis.net/citygml/building/)" +
         ns + R"("
  xmlns:gml=")" +
         gml + R"(">
  )" + (with_envelope ? envelope : "") +
         R"(
  <core:cityObjectMember>
    <bldg:Building gml:id="box">)" +
         surfaces + R"(</bldg:Building>
  </core:cityObjectMember>
</core:CityModel>
)";
}

double footprint_area_m2(const bake::Building& b) {
  double area = 0.0;
  for (const bake::BuildingPart& p : b.parts) area += bake::polygon_area(p.footprint);
  return area;
}

glm::dvec2 footprint_centroid(const bake::Building& b) {
  glm::dvec2 moment(0.0);
  for (const bake::BuildingPart& p : b.parts)
    moment += bake::polygon_area(p.footprint) * bake::polygon_centroid(p.footprint);
  return moment / footprint_area_m2(b);
}

double surface_area_m2(const bake::Building& b) {
  double area = 0.0;
  for (const bake::Triangle& t : b.surfaces)
    area += 0.5 * glm::length(glm::cross(t.b - t.a, t.c - t.a));
  return area;
}

}  // namespace berann::test
