#include <berann/scene/procedural_city.hpp>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace berann {
namespace {

// splitmix64: a small, portable, seeded generator (the same city on every platform).
struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }
};

int cells(double length, double max_edge) {
  return std::max(1, static_cast<int>(std::ceil(length / max_edge)));
}

// The river's centreline: y = f(x), a gentle meander.
double river_y(double x) {
  return 180.0 * std::sin(x / 700.0) + 60.0;
}
constexpr double kRiverHalfWidth = 28.0;

}  // namespace

void append_quad_grid(Mesh& mesh, const glm::vec3& corner, const glm::vec3& edge_u,
                      const glm::vec3& edge_v, int nu, int nv, std::uint32_t feature_id,
                      FeatureClass feature_class) {
  const glm::vec3 normal = glm::normalize(glm::cross(edge_u, edge_v));
  const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      MeshVertex v;
      v.position = corner + edge_u * (float(i) / nu) + edge_v * (float(j) / nv);
      v.normal = normal;
      v.feature_id = feature_id;
      v.feature_class = static_cast<std::uint8_t>(feature_class);
      mesh.vertices.push_back(v);
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t a = base + std::uint32_t(j * (nu + 1) + i), b = a + 1;
      const std::uint32_t c = a + std::uint32_t(nu + 1), d = c + 1;
      mesh.indices.insert(mesh.indices.end(), {a, b, d, a, d, c});
    }
  }
}

ProceduralCity build_procedural_city(const ProceduralCityOptions& o) {
  ProceduralCity city;
  city.feature_classes.push_back(FeatureClass::none);
  auto new_feature = [&city](FeatureClass c) {
    city.feature_classes.push_back(c);
    return static_cast<std::uint32_t>(city.feature_classes.size() - 1);
  };
  Rng rng{o.seed};
  const double half = 0.5 * o.extent_m;
  const int tiles_per_side = std::max(1, static_cast<int>(std::ceil(o.extent_m / o.tile_m)));
  city.tiles.resize(std::size_t(tiles_per_side) * tiles_per_side);
  for (int ty = 0; ty < tiles_per_side; ++ty) {
    for (int tx = 0; tx < tiles_per_side; ++tx) {
      Mesh& tile = city.tiles[std::size_t(ty) * tiles_per_side + tx];
      tile.origin_enu =
          glm::dvec3(-half + (tx + 0.5) * o.tile_m, -half + (ty + 0.5) * o.tile_m, 0.0);
    }
  }
  auto tile_at = [&](double x, double y) -> Mesh& {
    const int tx = std::clamp(static_cast<int>((x + half) / o.tile_m), 0, tiles_per_side - 1);
    const int ty = std::clamp(static_cast<int>((y + half) / o.tile_m), 0, tiles_per_side - 1);
    return city.tiles[std::size_t(ty) * tiles_per_side + tx];
  };
  auto local = [](const Mesh& m, double x, double y, double z) {
    return glm::vec3(glm::dvec3(x, y, z) - m.origin_enu);
  };

  // Ground: one feature, a grid per tile.
  const std::uint32_t ground = new_feature(FeatureClass::ground);
  for (Mesh& tile : city.tiles) {
    const double x0 = tile.origin_enu.x - 0.5 * o.tile_m, y0 = tile.origin_enu.y - 0.5 * o.tile_m;
    const int n = cells(o.tile_m, o.max_edge_m);
    append_quad_grid(tile, local(tile, x0, y0, 0.0), glm::vec3(o.tile_m, 0, 0),
                     glm::vec3(0, o.tile_m, 0), n, n, ground, FeatureClass::ground);
  }

  // Streets: a grid of ribbons, one feature per street line, pieces per tile.
  const int blocks = std::max(1, static_cast<int>(o.extent_m / o.block_m));
  const double w = o.street_width_m;
  for (int k = 0; k <= blocks; ++k) {
    const double c = -half + k * o.block_m;
    for (int axis = 0; axis < 2; ++axis) {
      const std::uint32_t id = new_feature(FeatureClass::street);
      for (double s = -half; s < half - 1e-6; s += o.tile_m) {
        const double len = std::min(o.tile_m, half - s);
        const double x = axis == 0 ? s : c - 0.5 * w, y = axis == 0 ? c - 0.5 * w : s;
        Mesh& tile = tile_at(axis == 0 ? s + 0.5 * len : c, axis == 0 ? c : s + 0.5 * len);
        const glm::vec3 along = axis == 0 ? glm::vec3(len, 0, 0) : glm::vec3(0, len, 0);
        const glm::vec3 across = axis == 0 ? glm::vec3(0, w, 0) : glm::vec3(w, 0, 0);
        const double z = 0.15 + 0.05 * axis;  // crossing streets do not z-fight
        if (axis == 0)
          append_quad_grid(tile, local(tile, x, y, z), along, across, cells(len, o.max_edge_m), 1,
                           id, FeatureClass::street);
        else
          append_quad_grid(tile, local(tile, x, y, z), across, along, 1, cells(len, o.max_edge_m),
                           id, FeatureClass::street);
      }
    }
  }

  // The river: a meandering ribbon, pieces of max_edge length.
  const std::uint32_t river = new_feature(FeatureClass::water);
  for (double x = -half; x < half - 1e-6; x += o.max_edge_m) {
    const double x1 = std::min(x + o.max_edge_m, half);
    Mesh& tile = tile_at(0.5 * (x + x1), river_y(0.5 * (x + x1)));
    const auto base = static_cast<std::uint32_t>(tile.vertices.size());
    for (double xs : {x, x1}) {
      for (double side : {-1.0, 1.0}) {
        MeshVertex v;
        v.position = local(tile, xs, river_y(xs) + side * kRiverHalfWidth, 0.25);
        v.feature_id = river;
        v.feature_class = static_cast<std::uint8_t>(FeatureClass::water);
        tile.vertices.push_back(v);
      }
    }
    tile.indices.insert(tile.indices.end(), {base, base + 2, base + 3, base, base + 3, base + 1});
  }

  // A park: a 3 x 2 block rectangle north-east of the centre.
  const double park_x0 = 2 * o.block_m, park_y0 = 3 * o.block_m;
  const double park_w = 3 * o.block_m, park_h = 2 * o.block_m;
  const std::uint32_t park = new_feature(FeatureClass::green);
  for (double px = park_x0; px < park_x0 + park_w - 1e-6; px += o.block_m) {
    for (double py = park_y0; py < park_y0 + park_h - 1e-6; py += o.block_m) {
      Mesh& tile = tile_at(px + 0.5 * o.block_m, py + 0.5 * o.block_m);
      const double inner = o.block_m - w;
      append_quad_grid(tile, local(tile, px + 0.5 * w, py + 0.5 * w, 0.3), glm::vec3(inner, 0, 0),
                       glm::vec3(0, inner, 0), cells(inner, o.max_edge_m),
                       cells(inner, o.max_edge_m), park, FeatureClass::green);
    }
  }
  auto in_park = [&](double x, double y) {
    return x > park_x0 && x < park_x0 + park_w && y > park_y0 && y < park_y0 + park_h;
  };

  // Buildings: lots in every block, boxes with split roofs and walls.
  for (int by = 0; by < blocks; ++by) {
    for (int bx = 0; bx < blocks; ++bx) {
      const double x0 = -half + bx * o.block_m + 0.5 * w + 4.0;
      const double y0 = -half + by * o.block_m + 0.5 * w + 4.0;
      const double inner = o.block_m - w - 8.0;
      const int lots = 2 + static_cast<int>(rng.next() % 2);
      const double lot = inner / lots;
      const double centre_dist = std::hypot(x0 + 0.5 * inner, y0 + 0.5 * inner);
      for (int ly = 0; ly < lots; ++ly) {
        for (int lx = 0; lx < lots; ++lx) {
          const double fx = x0 + lx * lot + rng.uniform(1.0, 4.0);
          const double fy = y0 + ly * lot + rng.uniform(1.0, 4.0);
          const double fw = lot - rng.uniform(3.0, 8.0), fd = lot - rng.uniform(3.0, 8.0);
          const double cx = fx + 0.5 * fw, cy = fy + 0.5 * fd;
          if (std::abs(cy - river_y(cx)) < kRiverHalfWidth + 0.5 * fd + 6.0 || in_park(cx, cy))
            continue;
          // Taller towards the centre, with a few towers.
          double height = rng.uniform(6.0, 24.0) +
                          50.0 * std::exp(-centre_dist / 500.0) * rng.uniform(0.0, 1.0);
          if (rng.uniform(0.0, 1.0) < 0.03) height += rng.uniform(40.0, 110.0);
          const std::uint32_t id = new_feature(FeatureClass::building);
          ++city.building_count;
          Mesh& tile = tile_at(cx, cy);
          const float h = static_cast<float>(height);
          const glm::vec3 c0 = local(tile, fx, fy, 0.0);
          const glm::vec3 ex(float(fw), 0, 0), ey(0, float(fd), 0), ez(0, 0, h);
          const int nx = cells(fw, o.max_edge_m), ny = cells(fd, o.max_edge_m);
          append_quad_grid(tile, c0 + ez, ex, ey, nx, ny, id, FeatureClass::building);  // roof
          append_quad_grid(tile, c0, ex, ez, nx, 1, id, FeatureClass::building);        // south
          append_quad_grid(tile, c0 + ex + ey, -ex, ez, nx, 1, id,
                           FeatureClass::building);                                     // north
          append_quad_grid(tile, c0 + ey, -ey, ez, ny, 1, id, FeatureClass::building);  // west
          append_quad_grid(tile, c0 + ex, ey, ez, ny, 1, id, FeatureClass::building);   // east
        }
      }
    }
  }
  return city;
}

}  // namespace berann
