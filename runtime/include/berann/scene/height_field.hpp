/// @file
/// HeightField: ground heights sampled from a scene's terrain meshes on a regular grid, for
/// what the runtime must place on the ground without the GPU (the chase camera's target,
/// labels). Built once at load; queries are bilinear and never fail inside the grid (cells
/// without terrain take their nearest neighbour's height). Not a mesh intersector.
#pragma once

#include <optional>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/scene/feature_class.hpp>
#include <berann/scene/mesh.hpp>

namespace berann {

class HeightField {
 public:
  HeightField() = default;
  /// Averages the z of every vertex of `feature_class` into cells of cell_m; empty when no
  /// mesh has such vertices.
  static HeightField from_meshes(const std::vector<const Mesh*>& meshes, FeatureClass feature_class,
                                 double cell_m);

  bool empty() const { return columns_ == 0; }
  /// Height at (x, y) ENU, clamped to the grid's edge; nullopt when the field is empty.
  std::optional<double> height_at(double x_m, double y_m) const;

 private:
  glm::dvec2 origin_{0.0};
  double cell_m_ = 1.0;
  int columns_ = 0, rows_ = 0;
  std::vector<double> heights_;
};

}  // namespace berann
