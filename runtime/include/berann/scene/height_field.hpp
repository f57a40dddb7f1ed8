/// @file
/// HeightField: ground heights sampled from a scene's terrain meshes on a regular grid, for
/// what the runtime must place on the ground without the GPU (the chase camera's target,
/// labels). Built once at load; queries are bilinear and never fail inside the grid (cells
/// without terrain take their nearest neighbour's height). Not a mesh intersector.
#pragma once

#include <optional>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/aabb.hpp>
#include <berann/scene/feature_class.hpp>
#include <berann/scene/mesh.hpp>

namespace berann {

class HeightField {
 public:
  HeightField() = default;
  /// Averages the z of every vertex of `feature_class` into cells of cell_m; empty when no
  /// mesh has such vertices. With `clip`, only the vertices inside its ground rectangle count
  /// (one tile's share of a street that runs across the city).
  static HeightField from_meshes(const std::vector<const Mesh*>& meshes, FeatureClass feature_class,
                                 double cell_m, const Aabb* clip = nullptr);

  bool empty() const { return columns_ == 0; }
  /// Height at (x, y) ENU, clamped to the grid's edge; nullopt when the field is empty.
  std::optional<double> height_at(double x_m, double y_m) const;
  // Whether (x, y) lies on the grid (within half a cell of its samples), not clamped to it.
  bool covers(double x_m, double y_m) const;
  std::size_t bytes() const { return heights_.size() * sizeof(double); }

 private:
  glm::dvec2 origin_{0.0};
  double cell_m_ = 1.0;
  int columns_ = 0, rows_ = 0;
  std::vector<double> heights_;
};

}  // namespace berann
