// A scene pack for tile streaming tests, written by the bake's pack writer: a kCells x kCells
// grid of 500 m cells, each with a base tile (a flat terrain quad at z = ix metres), a G0 tile
// (four 40 m buildings, 20 m high) and a G2 tile (one 400 m coarse cell). Feature ids per cell
// c = iy * kCells + ix: terrain 1 + 6c, the G0 buildings 2 + 6c .. 5 + 6c, the G2 cell 6 + 6c.
// With `far_from_m` > 0 each cell also has a far ground tile (kFarBaseLayer, the same terrain
// feature at z = ix + kFarGroundLiftM), drawn from far_from_m ahead.
#pragma once

#include <string>

#include <berann/core/check.hpp>
#include <berann/scene/scene.hpp>
#include "../bake/bake_test_support.hpp"
#include "bake/pack/pack_writer.hpp"

namespace berann::test {

inline constexpr int kCells = 8;
inline constexpr double kTileM = 500.0;
inline constexpr double kFarGroundLiftM = 0.5;

// A box of `size` m at (x, y) in the tile, `h` high, as feature `id` of `cls`.
inline void add_box(Mesh& m, glm::dvec2 at, double size, double h, std::uint32_t id,
                    FeatureClass cls) {
  const auto base = std::uint32_t(m.vertices.size());
  for (int k = 0; k < 8; ++k) {
    MeshVertex v;
    v.position =
        glm::vec3(at.x + ((k & 1) ? size : 0.0), at.y + ((k & 2) ? size : 0.0), (k & 4) ? h : 0.0);
    v.feature_id = id;
    v.feature_class = std::uint8_t(cls);
    m.vertices.push_back(v);
  }
  // Counter-clockwise seen from outside (back faces are culled).
  const std::uint32_t faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 7}, {4, 7, 6},
                                      {0, 1, 5}, {0, 5, 4}, {2, 7, 3}, {2, 6, 7},
                                      {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) m.indices.push_back(base + f[k]);
}

// Cell (ix, iy) spans [ix, ix + 1) x [iy, iy + 1) * 500 m; its ground is at z = ix metres.
inline bake::BakedScene grid_scene(double far_from_m = 0.0) {
  bake::BakedScene s;
  s.far_base.drawn_from_m = far_from_m;
  s.loas = {{"G0", "buildings"}, {"G2", "coarse cells"}};
  s.features.resize(1);
  auto feature = [&](FeatureClass cls, glm::dvec2 c) {
    SceneFeature f;
    f.id = std::uint32_t(s.features.size());
    f.feature_class = cls;
    f.centroid_enu = glm::vec3(c, 0.0);
    f.area_m2 = 100.0f;
    s.features.push_back(f);
    return f.id;
  };
  for (int iy = 0; iy < kCells; ++iy)
    for (int ix = 0; ix < kCells; ++ix) {
      const glm::dvec2 corner(ix * kTileM, iy * kTileM);
      const auto layer = [&](const char* name) -> Mesh& {
        s.tiles.push_back({name, ix, iy, Mesh{}, {}});
        s.tiles.back().mesh.origin_enu = glm::dvec3(corner, double(ix));
        return s.tiles.back().mesh;
      };
      const std::uint32_t terrain = feature(FeatureClass::terrain, corner + 250.0);
      add_box(layer(kBaseLayer), {0, 0}, kTileM, 0.0, terrain, FeatureClass::terrain);
      Mesh& g0 = layer("G0");
      for (int k = 0; k < 4; ++k)
        add_box(g0, {50.0 + 100 * k, 200.0}, 40.0, 20.0,
                feature(FeatureClass::building, corner + glm::dvec2(70.0 + 100 * k, 220.0)),
                FeatureClass::building);
      add_box(layer("G2"), {50.0, 200.0}, 400.0, 20.0,
              feature(FeatureClass::building, corner + 250.0), FeatureClass::building);
      if (far_from_m > 0.0) {
        Mesh& far = layer(kFarBaseLayer);  // the same origin: the same cell
        add_box(far, {0, 0}, kTileM, 0.0, terrain, FeatureClass::terrain);
        for (MeshVertex& v : far.vertices) v.position.z += float(kFarGroundLiftM);
      }
    }
  return s;
}

inline std::string write_grid_pack(const std::string& name, double far_from_m = 0.0) {
  const std::string dir = fresh_temp_dir(name);
  auto written =
      bake::write_scene_pack(grid_scene(far_from_m), {43.7, 7.4, 0.0}, GlyphAtlas{}, dir, {});
  BERANN_CHECK(written.ok(), "the grid pack writes");
  return dir;
}

inline std::uint32_t grid_feature(int ix, int iy, int k) {
  return std::uint32_t(1 + 6 * (iy * kCells + ix) + k);
}

}  // namespace berann::test
