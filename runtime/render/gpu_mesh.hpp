// A mesh on the GPU: vertex array, buffers, index count, its origin (camera-relative offset
// computed in double each frame) and its undeformed bounds. Static meshes are uploaded once;
// dynamic ones (the route ribbon, the vehicle marker) are rewritten in place with update().
// Requires a current context.
#pragma once

#include <GLES3/gl3.h>

#include <cstddef>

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
};

GpuMesh upload_gpu_mesh(const Mesh& mesh, GLenum usage = GL_STATIC_DRAW);
// Rewrites the mesh's buffers with `mesh` (creating them on first use).
void update_gpu_mesh(GpuMesh& gpu, const Mesh& mesh);
void release_gpu_mesh(GpuMesh& gpu);

}  // namespace berann
