#include <berann/render/draw_list.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

namespace berann {

bool outside_frustum(const glm::dmat4& view_projection, const glm::dvec3& camera_enu,
                     const Aabb& box) {
  int out[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 p((i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                       (i & 4) ? box.max.z : box.min.z);
    const glm::dvec4 c = view_projection * glm::dvec4(p - camera_enu, 1.0);
    out[0] += c.x < -c.w;
    out[1] += c.x > c.w;
    out[2] += c.y < -c.w;
    out[3] += c.y > c.w;
    out[4] += c.z < -c.w;
    out[5] += c.z > c.w;
  }
  return std::any_of(std::begin(out), std::end(out), [](int k) { return k == 8; });
}

std::pair<double, double> ahead_range(const Aabb& box, glm::dvec2 camera_xy, glm::dvec2 forward) {
  double d0 = INFINITY, d1 = -INFINITY;
  for (int c = 0; c < 4; ++c) {
    const glm::dvec2 p((c & 1) ? box.max.x : box.min.x, (c & 2) ? box.max.y : box.min.y);
    const double d = glm::dot(p - camera_xy, forward);
    d0 = std::min(d0, d);
    d1 = std::max(d1, d);
  }
  return {d0, d1};
}

void DrawList::build(const std::vector<Aabb>& bounds, const panorama::Deformation& deformation,
                     const Camera& camera, bool cull, std::span<const std::uint8_t> enabled,
                     const DrawZones& zones, std::span<const std::vector<Aabb>> chunk_bounds,
                     std::span<const std::uint8_t> ground) {
  items_.clear();
  culled_ = zoned_ = out_of_zone_ = chunks_culled_ = 0;
  const bool zoning = zones.zones != nullptr && zones.zones->count > 0;
  const glm::dvec3 cam = camera.position_enu;
  const glm::dmat4 vp = camera.view_projection();
  const bool bend = deformation.enabled();
  auto outside = [&](const Aabb& box) {
    return cull && outside_frustum(vp, cam, bend ? deformation.bent_bounds(box) : box);
  };
  auto distance2 = [&](const Aabb& box) {
    const glm::dvec3 centre = 0.5 * (box.min + box.max) - cam;
    return glm::dot(centre, centre);
  };
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    const Aabb& box = bounds[i];
    if (box.empty() || (i < enabled.size() && enabled[i] == 0)) continue;
    bool zoned = false;
    const int layer = i < zones.layers.size() ? zones.layers[i] : DrawZones::kAlwaysDrawn;
    if (zoning && layer != DrawZones::kAlwaysDrawn) {
      const auto [d0, d1] = ahead_range(box, glm::dvec2(cam), zones.forward);
      const bool forced = i < enabled.size() && enabled[i] == 2;
      if (!forced && !zones.zones->reaches(layer, d0, d1)) {
        ++out_of_zone_;
        continue;
      }
      zoned = forced || !zones.zones->inside_core(layer, d0, d1);
    }
    if (outside(box)) {
      ++culled_;
      continue;
    }
    zoned_ += zoned;
    const bool flat = i < ground.size() && ground[i] != 0;
    const bool chunked = i < chunk_bounds.size() && chunk_bounds[i].size() > 1;
    if (!chunked) {
      items_.push_back({i, DrawItem::kWhole, distance2(box), zoned, flat});
      continue;
    }
    for (std::uint32_t k = 0; k < chunk_bounds[i].size(); ++k) {
      const Aabb& chunk = chunk_bounds[i][k];
      if (outside(chunk)) {
        ++chunks_culled_;
        continue;
      }
      items_.push_back({i, k, distance2(chunk), zoned, flat});
    }
  }
  std::sort(items_.begin(), items_.end(), [](const DrawItem& a, const DrawItem& b) {
    if (a.ground != b.ground) return b.ground;
    if (a.distance2_m2 != b.distance2_m2) return a.distance2_m2 < b.distance2_m2;
    return a.mesh < b.mesh || (a.mesh == b.mesh && a.chunk < b.chunk);
  });
}

namespace {

struct ChunkSplit {
  const Mesh& mesh;
  std::size_t max_triangles;
  std::vector<glm::vec2> centroid;   // per triangle, xy
  std::vector<std::uint32_t> order;  // triangle ids, grouped chunk by chunk
  MeshChunks out;

  Aabb triangle_bounds(std::size_t begin, std::size_t end, bool* landmark) const {
    Aabb box{glm::dvec3(INFINITY), glm::dvec3(-INFINITY)};
    for (std::size_t t = begin; t < end; ++t)
      for (int c = 0; c < 3; ++c) {
        const MeshVertex& v = mesh.vertices[mesh.indices[3 * std::size_t(order[t]) + c]];
        box.min = glm::min(box.min, glm::dvec3(v.position));
        box.max = glm::max(box.max, glm::dvec3(v.position));
        *landmark =
            *landmark || v.feature_class == static_cast<std::uint8_t>(FeatureClass::landmark);
      }
    return {box.min + mesh.origin_enu, box.max + mesh.origin_enu};
  }

  void emit(std::size_t begin, std::size_t end) {
    std::sort(order.begin() + std::ptrdiff_t(begin), order.begin() + std::ptrdiff_t(end));
    bool landmark = false;
    const Aabb box = triangle_bounds(begin, end, &landmark);
    out.bounds.push_back(landmark ? mesh.bounds_enu() : box);
    out.first.push_back(static_cast<std::uint32_t>(out.indices.size()));
    for (std::size_t t = begin; t < end; ++t)
      for (int c = 0; c < 3; ++c)
        out.indices.push_back(mesh.indices[3 * std::size_t(order[t]) + c]);
  }

  void split(std::size_t begin, std::size_t end) {
    if (end - begin <= max_triangles) return emit(begin, end);
    glm::vec2 lo(INFINITY), hi(-INFINITY);
    for (std::size_t t = begin; t < end; ++t) {
      lo = glm::min(lo, centroid[order[t]]);
      hi = glm::max(hi, centroid[order[t]]);
    }
    const int axis = hi.x - lo.x >= hi.y - lo.y ? 0 : 1;
    const std::size_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + std::ptrdiff_t(begin), order.begin() + std::ptrdiff_t(mid),
                     order.begin() + std::ptrdiff_t(end), [&](std::uint32_t a, std::uint32_t b) {
                       return centroid[a][axis] < centroid[b][axis];
                     });
    split(begin, mid);
    split(mid, end);
  }
};

}  // namespace

MeshChunks chunk_mesh(const Mesh& mesh, std::size_t max_triangles) {
  ChunkSplit s{mesh, std::max<std::size_t>(max_triangles, 1), {}, {}, {}};
  const std::size_t triangles = mesh.indices.size() / 3;
  const bool valid = std::all_of(mesh.indices.begin(), mesh.indices.end(),
                                 [&](std::uint32_t i) { return i < mesh.vertices.size(); });
  if (!valid || triangles <= s.max_triangles) {  // one chunk: the mesh as it is
    s.out.indices = mesh.indices;
    s.out.first = {0, static_cast<std::uint32_t>(mesh.indices.size())};
    s.out.bounds = {mesh.bounds_enu()};
    return std::move(s.out);
  }
  s.centroid.resize(triangles);
  s.order.resize(triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    glm::vec2 sum(0.0f);
    for (int c = 0; c < 3; ++c) sum += glm::vec2(mesh.vertices[mesh.indices[3 * t + c]].position);
    s.centroid[t] = sum / 3.0f;
    s.order[t] = static_cast<std::uint32_t>(t);
  }
  s.split(0, triangles);
  s.out.first.push_back(static_cast<std::uint32_t>(s.out.indices.size()));
  return std::move(s.out);
}

}  // namespace berann
