// A mesh on the GPU: vertex array, buffers, index count, its origin (camera-relative offset
// computed in double each frame) and its undeformed bounds. Static meshes are uploaded once,
// their triangles regrouped into chunks the draw list culls and orders one by one
// (chunk_mesh); dynamic ones (the route ribbon, the vehicle marker) are one chunk, rewritten in
// place with update(). Requires a current context.
#pragma once

#include <GLES3/gl3.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include <berann/core/aabb.hpp>
#include <berann/scene/mesh.hpp>

namespace berann {

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei index_count = 0;
  std::size_t vertex_count = 0;
  glm::dvec3 origin{0.0};
  Aabb bounds{glm::dvec3(1.0), glm::dvec3(0.0)};  // empty until it has triangles
  std::vector<std::uint32_t> chunk_first;  // chunk k: indices [chunk_first[k], chunk_first[k + 1])
  std::vector<Aabb> chunk_bounds;          // per chunk, undeformed ENU
  std::uint32_t classes = 0;               // bit c: some vertex of FeatureClass c
  bool ground = false;  // every vertex of a class that lies on the ground (DrawList::build)
};

// Triangles a static mesh's chunk holds at most: small enough that a tile partly in view is
// culled piece by piece and drawn near to far, large enough that draw calls stay few.
inline constexpr std::size_t kChunkTriangles = 2048;

GpuMesh upload_gpu_mesh(const Mesh& mesh, GLenum usage = GL_STATIC_DRAW);
// Rewrites the mesh's buffers with `mesh` (creating them on first use).
void update_gpu_mesh(GpuMesh& gpu, const Mesh& mesh);
void release_gpu_mesh(GpuMesh& gpu);

}  // namespace berann
