#include "bake/citymodel/building_assembly.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include <berann/core/text_fields.hpp>
#include "bake/geometry/clipper_paths.hpp"
#include "bake/geometry/polygon_math.hpp"

namespace berann::bake {

SurfaceKind surface_kind_from_name(std::string_view type) {
  if (type == "GroundSurface" || type == "OuterFloorSurface") return SurfaceKind::ground;
  if (type == "RoofSurface") return SurfaceKind::roof;
  if (type == "WallSurface") return SurfaceKind::wall;
  if (type.empty()) return SurfaceKind::unknown;
  return SurfaceKind::other;
}

glm::dvec3 Reprojector::to_enu(double x, double y, double z) const {
  const GeoPoint geo = transform_.to_wgs84(x, y, z);
  if (!validate(geo).ok()) return glm::dvec3(std::numeric_limits<double>::quiet_NaN());
  return frame_->to_enu(geo);
}

Ring3 clean_ring(const Ring3& ring) {
  constexpr double kMinStep2 = 1e-6;  // (1 mm)^2
  Ring3 out;
  out.reserve(ring.size());
  for (const glm::dvec3& p : ring) {
    if (out.empty() || glm::dot(p - out.back(), p - out.back()) > kMinStep2) out.push_back(p);
  }
  while (out.size() > 1 &&
         glm::dot(out.front() - out.back(), out.front() - out.back()) <= kMinStep2)
    out.pop_back();
  return out;
}

namespace {

constexpr double kMinFootprintArea_m2 = 0.01;

Ring to_plane(const Ring3& ring3) {
  Ring ring;
  ring.reserve(ring3.size());
  for (const glm::dvec3& p : ring3) ring.emplace_back(p.x, p.y);
  return ring;
}

// The footprint faces projected to the ground plane and merged (Clipper union), so an LoD1
// block's triangulated bottom or a ground surface in pieces becomes one polygon with holes.
// Walls seen from above and slivers (< 0.01 m^2) drop out.
std::vector<Polygon> footprint_polygons(const std::vector<const Face3*>& faces) {
  ClipperLib::Clipper clipper;
  for (const Face3* face : faces) {
    Polygon piece;
    piece.outer = to_plane(face->outer);
    for (const Ring3& hole : face->holes) piece.holes.push_back(to_plane(hole));
    if (!normalize_polygon(piece) || std::abs(signed_area(piece.outer)) < kMinFootprintArea_m2)
      continue;
    clipper.AddPaths(clip::to_paths(piece), ClipperLib::ptSubject, true);
  }
  ClipperLib::PolyTree tree;
  clipper.Execute(ClipperLib::ctUnion, tree, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  std::vector<Polygon> merged;
  for (Polygon& p : clip::to_polygons(tree)) {
    if (std::abs(signed_area(p.outer)) < kMinFootprintArea_m2) continue;
    std::erase_if(p.holes,
                  [](const Ring& h) { return std::abs(signed_area(h)) < kMinFootprintArea_m2; });
    merged.push_back(std::move(p));
  }
  return merged;
}

enum class Facing { down, up, side };
Facing facing(const Face3& face) {
  const glm::dvec3 n = newell_normal(face.outer);
  const double length = glm::length(n);
  if (!(length > 0.0)) return Facing::side;
  if (n.z < -0.7 * length) return Facing::down;
  if (n.z > 0.7 * length) return Facing::up;
  return Facing::side;
}

// The faces whose projection is the part's footprint, best evidence first: ground
// semantics, then faces looking down (an LoD1 block's bottom), then roofs or faces looking up.
std::vector<const Face3*> footprint_faces(const SourcePart& part) {
  std::vector<const Face3*> ground, down, up;
  for (const SourceFace& f : part.faces) {
    if (f.kind == SurfaceKind::ground) ground.push_back(&f.face);
    const Facing side = facing(f.face);
    if (side == Facing::down) down.push_back(&f.face);
    if (side == Facing::up && f.kind != SurfaceKind::wall) up.push_back(&f.face);
  }
  if (!ground.empty()) return ground;
  if (!down.empty()) return down;
  return up;
}

std::string format_metres(double v) {
  std::string text;
  text::append_fixed(text, v, 3);
  return text;
}

}  // namespace

std::optional<Building> assemble_building(const SourceBuilding& source, const std::string& file,
                                          FaceTriangulator& triangulator, ImportReport& report) {
  Building building;
  building.source_id = source.source_id;
  building.name = source.name;
  building.tags = source.tags;
  building.height_source = HeightSource::model;

  struct PartFootprint {
    std::vector<Polygon> polygons;
    double min_z = std::numeric_limits<double>::infinity();
    double max_z = -std::numeric_limits<double>::infinity();
  };
  std::vector<PartFootprint> footprints;
  double base_z = std::numeric_limits<double>::infinity();
  std::size_t degenerate = 0;

  for (const SourcePart& part : source.parts) {
    PartFootprint fp;
    for (const SourceFace& f : part.faces) {
      if (!triangulator.triangulate(f.face, building.surfaces)) {
        ++degenerate;
        continue;
      }
      for (const glm::dvec3& p : f.face.outer) {
        fp.min_z = std::min(fp.min_z, p.z);
        fp.max_z = std::max(fp.max_z, p.z);
      }
    }
    if (!(fp.min_z <= fp.max_z)) continue;  // no usable face in this part
    fp.polygons = footprint_polygons(footprint_faces(part));
    base_z = std::min(base_z, fp.min_z);
    footprints.push_back(std::move(fp));
  }
  if (degenerate > 0) report.count("rejected:face:degenerate", degenerate);

  for (const PartFootprint& fp : footprints) {
    for (const Polygon& polygon : fp.polygons) {
      BuildingPart part;
      part.footprint = polygon;
      part.min_height_m = fp.min_z - base_z;
      part.height_m = fp.max_z - base_z;
      building.parts.push_back(std::move(part));
    }
  }
  if (building.parts.empty()) {
    report.count("rejected:building:no_geometry");
    report.warn(file + ": " + source.source_id + ": no usable faces or footprint, dropped" +
                (degenerate > 0 ? " (" + std::to_string(degenerate) + " degenerate faces)" : ""));
    return std::nullopt;
  }
  building.tags["base_z_m"] = format_metres(base_z);
  report.count("building");
  report.count("footprint", building.parts.size());
  report.count("surface_triangle", building.surfaces.size());
  return building;
}

}  // namespace berann::bake
