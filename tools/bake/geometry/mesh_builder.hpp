// MeshBuilder: appends vertices and triangles to a berann::Mesh (positions relative to the
// mesh's origin_enu, the layout the renderer draws), stamping the current feature id and
// class on every vertex, and optionally each vertex's per-class parameter into a parallel
// array (buildings: metres above the building's base; ribbons: -1 left edge .. +1 right edge;
// areas and terrain: 0), which the pack stores as a fifth Draco attribute. Also the shapes the bake
// makes: extruded building parts, flat polygons draped on the ground, street ribbons, LoD2 triangle
// surfaces (extrude.cpp). Does not decide heights, classes or which LoA a shape goes to
// (scene_builder.hpp does).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/core/result.hpp>
#include <berann/scene/mesh.hpp>
#include "bake/geometry/triangulate.hpp"
#include "bake/model.hpp"

namespace berann::bake {

// Ground height (m) under an ENU point; returns 0 without terrain.
using GroundHeight = std::function<double(const glm::dvec2&)>;

class MeshBuilder {
 public:
  explicit MeshBuilder(Mesh& mesh, std::vector<float>* class_params = nullptr)
      : mesh_(mesh), class_params_(class_params) {}

  void set_feature(std::uint32_t feature_id, FeatureClass feature_class) {
    feature_id_ = feature_id;
    feature_class_ = static_cast<std::uint8_t>(feature_class);
  }
  std::uint32_t add_vertex(const glm::dvec3& pos_enu, const glm::vec3& normal,
                           float class_param = 0.0f) {
    if (class_params_ != nullptr) class_params_->push_back(class_param);
    MeshVertex v;
    v.position = glm::vec3(pos_enu - mesh_.origin_enu);
    v.normal = normal;
    v.feature_id = feature_id_;
    v.feature_class = feature_class_;
    mesh_.vertices.push_back(v);
    return static_cast<std::uint32_t>(mesh_.vertices.size() - 1);
  }
  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    mesh_.indices.insert(mesh_.indices.end(), {a, b, c});
  }
  std::size_t vertex_count() const { return mesh_.vertices.size(); }
  Mesh& mesh() { return mesh_; }

 private:
  Mesh& mesh_;
  std::vector<float>* class_params_;
  std::uint32_t feature_id_ = 0;
  std::uint8_t feature_class_ = 0;
};

// A prism from base_z_m + part.min_height_m to base_z_m + part.height_m: flat roof cap
// (refined to max_edge_m), walls with outward normals, a bottom cap when min_height > 0.
// Returns the roof cap's area (the baked footprint).
Result<double> add_extruded_part(const BuildingPart& part, double base_z_m, double max_edge_m,
                                 MeshBuilder& out, TessellationStats* stats);

// A prism that follows the ground (a block cell on a slope): the roof at ground(p) +
// height_m at every vertex of its triangulation (refined to max_edge_m), the walls from
// sink_m below the ground (so the terrain between two wall vertices never shows under them)
// to the roof. Returns the roof's area.
Result<double> add_draped_prism(const Polygon& footprint, const GroundHeight& ground,
                                double height_m, double sink_m, double max_edge_m, MeshBuilder& out,
                                TessellationStats* stats);

// A flat polygon (water, green, block cells' ground) draped on the ground: every vertex at
// ground(p) + z_offset_m, normal up. Returns its triangulated area.
Result<double> add_draped_polygon(const Polygon& polygon, const GroundHeight& ground,
                                  double z_offset_m, double max_edge_m, MeshBuilder& out,
                                  TessellationStats* stats);

// A ribbon of width_m along a polyline (mitred joins, limited at sharp turns), draped on the
// ground at z_offset_m (bridges pass a larger offset), split to max_edge_m along its length.
void add_ribbon(const std::vector<glm::dvec2>& centerline, double width_m,
                const GroundHeight& ground, double z_offset_m, double max_edge_m, MeshBuilder& out,
                TessellationStats* stats);

// Triangles as given (LoD2 models) with face normals, shifted up by z_offset_m; each split
// into k x k similar triangles where its longest edge exceeds max_edge_m (<= 0: as given).
void add_surfaces(const std::vector<Triangle>& surfaces, double z_offset_m, double max_edge_m,
                  MeshBuilder& out, TessellationStats* stats);

}  // namespace berann::bake
