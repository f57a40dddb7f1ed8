#include "bake/citymodel/face_triangulator.hpp"

#include <GL/glu.h>

#include <glm/geometric.hpp>

#include <berann/core/check.hpp>

namespace berann::bake {

glm::dvec3 newell_normal(const Ring3& ring) {
  glm::dvec3 n(0.0);
  const std::size_t count = ring.size();
  for (std::size_t i = 0; i < count; ++i) {
    const glm::dvec3& a = ring[i];
    const glm::dvec3& b = ring[(i + 1) % count];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

struct TessCallbacks {
  static void vertex(void* vertex, void* self) {
    static_cast<FaceTriangulator*>(self)->corners_.push_back(
        static_cast<const glm::dvec3*>(vertex));
  }
  static void combine(GLdouble coords[3], void* /*neighbours*/[4], GLfloat /*weights*/[4],
                      void** out, void* self) {
    auto* t = static_cast<FaceTriangulator*>(self);
    t->vertices_.emplace_back(coords[0], coords[1], coords[2]);
    *out = &t->vertices_.back();
  }
  static void error(GLenum /*code*/, void* self) {
    static_cast<FaceTriangulator*>(self)->failed_ = true;
  }
  // Registering an edge-flag callback makes GLU emit independent triangles only.
  static void edge_flag(GLboolean /*flag*/, void* /*self*/) {}
};

namespace {
template <typename F>
_GLUfuncptr glu_callback(F* f) {
  return reinterpret_cast<_GLUfuncptr>(reinterpret_cast<void (*)()>(f));
}
}  // namespace

FaceTriangulator::FaceTriangulator() : tess_(gluNewTess()) {
  BERANN_CHECK(tess_ != nullptr, "gluNewTess failed (out of memory)");
  gluTessCallback(tess_, GLU_TESS_VERTEX_DATA, glu_callback(&TessCallbacks::vertex));
  gluTessCallback(tess_, GLU_TESS_COMBINE_DATA, glu_callback(&TessCallbacks::combine));
  gluTessCallback(tess_, GLU_TESS_ERROR_DATA, glu_callback(&TessCallbacks::error));
  gluTessCallback(tess_, GLU_TESS_EDGE_FLAG_DATA, glu_callback(&TessCallbacks::edge_flag));
  gluTessProperty(tess_, GLU_TESS_WINDING_RULE, GLU_TESS_WINDING_ODD);
}

FaceTriangulator::~FaceTriangulator() {
  gluDeleteTess(tess_);
}

bool FaceTriangulator::triangulate(const Face3& face, std::vector<Triangle>& out) {
  const glm::dvec3 normal = newell_normal(face.outer);
  const double length = glm::length(normal);
  if (face.outer.size() < 3 || !(length > 1e-9)) return false;
  const glm::dvec3 unit = normal / length;

  vertices_.clear();
  corners_.clear();
  failed_ = false;
  gluTessNormal(tess_, unit.x, unit.y, unit.z);
  gluTessBeginPolygon(tess_, this);
  auto contour = [&](const Ring3& ring) {
    gluTessBeginContour(tess_);
    for (const glm::dvec3& p : ring) {
      vertices_.push_back(p);
      glm::dvec3& stored = vertices_.back();
      gluTessVertex(tess_, &stored.x, &stored);
    }
    gluTessEndContour(tess_);
  };
  contour(face.outer);
  for (const Ring3& hole : face.holes) contour(hole);
  gluTessEndPolygon(tess_);

  if (failed_ || corners_.size() % 3 != 0 || corners_.empty()) return false;
  for (std::size_t i = 0; i < corners_.size(); i += 3) {
    Triangle t{*corners_[i], *corners_[i + 1], *corners_[i + 2]};
    if (glm::dot(glm::cross(t.b - t.a, t.c - t.a), unit) < 0.0) std::swap(t.b, t.c);
    out.push_back(t);
  }
  return true;
}

}  // namespace berann::bake
