// Building assembly, shared by the CityJSON and CityGML importers: a city object's faces,
// already in local ENU, -> one berann::bake::Building: its faces triangulated into `surfaces`
// and its footprint(s) as BuildingParts: the ground faces projected to the plane (without
// ground semantics the downward faces, then the roof faces) and merged by a Clipper union,
// heights measured from the building's lowest point, whose ENU z is kept in tags["base_z_m"].
// Not a parser: the importers read their formats and hand over SourceBuildings.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <berann/geo/local_frame.hpp>
#include "bake/citymodel/crs_transform.hpp"
#include "bake/citymodel/face_triangulator.hpp"
#include "bake/import_report.hpp"
#include "bake/model.hpp"

namespace berann::bake {

enum class SurfaceKind : std::uint8_t { unknown, ground, wall, roof, other };

// "GroundSurface", "RoofSurface", "WallSurface", ... (CityJSON semantics, CityGML boundary
// surfaces) -> SurfaceKind.
SurfaceKind surface_kind_from_name(std::string_view type);

struct SourceFace {
  Face3 face;  // ENU metres
  SurfaceKind kind = SurfaceKind::unknown;
};

// One CityObject with geometry: the Building itself or one of its BuildingParts.
struct SourcePart {
  std::string id;
  std::vector<SourceFace> faces;
};

struct SourceBuilding {
  std::string source_id;  // "cityjson:<id>", "citygml:<gml:id>"
  std::string name;
  std::vector<SourcePart> parts;
  std::map<std::string, std::string> tags;
};

// Source CRS -> WGS84 -> the scene's local ENU.
class Reprojector {
 public:
  Reprojector(CrsTransform transform, const LocalFrame& frame)
      : transform_(std::move(transform)), frame_(&frame) {}
  // NaN components where the point cannot be transformed.
  glm::dvec3 to_enu(double x, double y, double z) const;
  const std::string& crs() const { return transform_.crs(); }

 private:
  CrsTransform transform_;
  const LocalFrame* frame_;
};

// Builds the Building or, when nothing usable is left, returns nullopt after counting
// "rejected:building:no_geometry" and warning "<file>: <id>: ...". Counts "building",
// "footprint", "surface_triangle", "rejected:face:degenerate".
std::optional<Building> assemble_building(const SourceBuilding& source, const std::string& file,
                                          FaceTriangulator& triangulator, ImportReport& report);

// Drops consecutive duplicate points (closer than 1 mm) and a closing duplicate.
Ring3 clean_ring(const Ring3& ring);

}  // namespace berann::bake
