#include "render/gpu_mesh.hpp"

#include <berann/render/draw_list.hpp>
#include <berann/scene/feature_class.hpp>
#include "render/gl_layout.hpp"

namespace berann {
namespace {

void set_attributes() {
  const GLsizei stride = sizeof(MeshVertex);
  using namespace gl_layout;
  glEnableVertexAttribArray(kAttrPosition);
  glVertexAttribPointer(kAttrPosition, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(MeshVertex, position)));
  glEnableVertexAttribArray(kAttrNormal);
  glVertexAttribPointer(kAttrNormal, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(MeshVertex, normal)));
  glEnableVertexAttribArray(kAttrFeatureId);
  glVertexAttribIPointer(kAttrFeatureId, 1, GL_UNSIGNED_INT, stride,
                         reinterpret_cast<const void*>(offsetof(MeshVertex, feature_id)));
  glEnableVertexAttribArray(kAttrFeatureClass);
  glVertexAttribIPointer(kAttrFeatureClass, 1, GL_UNSIGNED_BYTE, stride,
                         reinterpret_cast<const void*>(offsetof(MeshVertex, feature_class)));
}

// Bit c: some vertex of FeatureClass c.
std::uint32_t classes_of(const Mesh& mesh) {
  std::uint32_t classes = 0;
  for (const MeshVertex& v : mesh.vertices) classes |= 1u << (v.feature_class & 31u);
  return classes;
}

// The classes drawn flat on the ground: nothing of them stands up to hide what lies behind.
constexpr std::uint32_t kGroundClasses =
    1u << int(FeatureClass::ground) | 1u << int(FeatureClass::street) |
    1u << int(FeatureClass::water) | 1u << int(FeatureClass::green) |
    1u << int(FeatureClass::terrain) | 1u << int(FeatureClass::railway);

void write(GpuMesh& g, const Mesh& mesh, GLenum usage, std::size_t chunk_triangles) {
  g.origin = mesh.origin_enu;
  g.index_count = static_cast<GLsizei>(mesh.indices.size());
  g.vertex_count = mesh.vertices.size();
  g.bounds = g.index_count > 0 ? mesh.bounds_enu() : Aabb{glm::dvec3(1.0), glm::dvec3(0.0)};
  g.chunk_first.clear();
  g.chunk_bounds.clear();
  g.classes = classes_of(mesh);
  g.ground = g.classes != 0 && (g.classes & ~kGroundClasses) == 0;
  if (g.index_count == 0) return;
  MeshChunks chunks;
  if (chunk_triangles > 0) chunks = chunk_mesh(mesh, chunk_triangles);
  const std::vector<std::uint32_t>& indices = chunk_triangles > 0 ? chunks.indices : mesh.indices;
  if (chunk_triangles > 0) {
    g.chunk_first = std::move(chunks.first);
    g.chunk_bounds = std::move(chunks.bounds);
  } else {
    g.chunk_first = {0, static_cast<std::uint32_t>(g.index_count)};
    g.chunk_bounds = {g.bounds};
  }
  if (g.vao == 0) {
    glGenVertexArrays(1, &g.vao);
    glGenBuffers(1, &g.vbo);
    glGenBuffers(1, &g.ibo);
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
    set_attributes();
  } else {
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
  }
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(mesh.vertices.size() * sizeof(MeshVertex)),
               mesh.vertices.data(), usage);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(std::uint32_t)),
               indices.data(), usage);
  glBindVertexArray(0);
}

}  // namespace

GpuMesh upload_gpu_mesh(const Mesh& mesh, GLenum usage) {
  GpuMesh g;
  write(g, mesh, usage, usage == GL_STATIC_DRAW ? kChunkTriangles : 0);
  return g;
}

void update_gpu_mesh(GpuMesh& gpu, const Mesh& mesh) {
  write(gpu, mesh, GL_DYNAMIC_DRAW, 0);
}

void release_gpu_mesh(GpuMesh& g) {
  glDeleteVertexArrays(1, &g.vao);
  glDeleteBuffers(1, &g.vbo);
  glDeleteBuffers(1, &g.ibo);
  g = GpuMesh{};
}

}  // namespace berann
