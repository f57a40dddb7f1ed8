// FaceTriangulator: planar-ish 3D faces of city models (an outer ring and holes) -> triangles,
// through the GLU tessellator (the one libcitygml uses too), which handles holes, concave and
// self-touching rings and slightly non-planar faces. Triangles are oriented counter-clockwise
// around the outer ring's normal, so a model's outward faces stay outward.
// Not a footprint triangulator for the bake's 2D polygons (that is the geometry stage's).
#pragma once

#include <deque>
#include <vector>

#include <glm/vec3.hpp>

#include "bake/model.hpp"

struct GLUtesselator;

namespace berann::bake {

using Ring3 = std::vector<glm::dvec3>;  // closed, without the closing duplicate point

struct Face3 {
  Ring3 outer;
  std::vector<Ring3> holes;
};

// Newell's normal of a ring: direction of the ring's counter-clockwise normal, length twice
// its area (zero for a degenerate ring).
glm::dvec3 newell_normal(const Ring3& ring);

class FaceTriangulator {
 public:
  FaceTriangulator();
  ~FaceTriangulator();
  FaceTriangulator(const FaceTriangulator&) = delete;
  FaceTriangulator& operator=(const FaceTriangulator&) = delete;

  // Appends the face's triangles to `out`. Returns false (appending nothing) for a face with
  // no area or one the tessellator rejects.
  bool triangulate(const Face3& face, std::vector<Triangle>& out);

 private:
  friend struct TessCallbacks;
  GLUtesselator* tess_ = nullptr;
  std::deque<glm::dvec3> vertices_;         // stable addresses handed to GLU
  std::vector<const glm::dvec3*> corners_;  // the current face's triangle corners
  bool failed_ = false;
};

}  // namespace berann::bake
