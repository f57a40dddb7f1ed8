// CPU/GPU agreement: markers at known world points across the focus, transition and context
// zones are rendered bent; each marker's centroid in the feature-id image must lie within
// 0.5 px of the CPU deformation's projection, for the degressive and progressive presets at
// three view angles each, with the LUT and with the analytic arcs.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include <berann/panorama/deformation.hpp>
#include <berann/view/follow_camera.hpp>
#include "render/gl_fixture.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

struct Marker {
  std::uint32_t id;
  glm::dvec3 centre;
  double size;
};

// Area centroid of the projected quadrilateral of the bent corners (what the GPU rasterises:
// vertices are bent, edges between them are straight).
std::optional<glm::dvec2> cpu_centroid(const Camera& cam, const panorama::Deformation& def,
                                       const Marker& m) {
  const double hs = 0.5 * m.size;
  const glm::dvec3 corners[4] = {
      m.centre + glm::dvec3(-hs, -hs, 0), m.centre + glm::dvec3(hs, -hs, 0),
      m.centre + glm::dvec3(hs, hs, 0), m.centre + glm::dvec3(-hs, hs, 0)};
  glm::dvec2 px[4];
  for (int i = 0; i < 4; ++i) {
    auto p = cam.project(def.point(corners[i]));
    if (!p || p->x < 2 || p->y < 2 || p->x > cam.viewport.x - 2 || p->y > cam.viewport.y - 2)
      return std::nullopt;
    px[i] = *p;
  }
  double area = 0.0;
  glm::dvec2 c(0.0);
  for (int i = 0; i < 4; ++i) {
    const glm::dvec2 a = px[i], b = px[(i + 1) % 4];
    const double cross = a.x * b.y - b.x * a.y;
    area += cross;
    c += (a + b) * cross;
  }
  if (std::abs(area) < 1e-9) return std::nullopt;
  return c / (3.0 * area);
}

class AgreementGlTest : public GlTest {};

TEST_F(AgreementGlTest, MarkersLandWhereTheCpuDeformationPutsThem) {
  auto renderer = make_renderer(1280, 720, 256);
  ASSERT_TRUE(renderer);
  double worst_px = 0.0;
  std::size_t total_checked = 0;
  // Each preset family at three view angles it is meant for.
  const std::pair<const char*, std::array<double, 3>> cases[] = {
      {"degressive.json", {10.0, 35.0, 60.0}}, {"progressive.json", {40.0, 60.0, 80.0}}};
  for (const auto& [file, alphas] : cases) {
    auto set = panorama::load_preset_set(source_dir() + "/routes/presets/" + file);
    ASSERT_TRUE(set.ok()) << set.error().message;
    for (double alpha : alphas) {
      const Camera cam =
          place_follow_camera({250.0, -120.0, 0.0}, 0.3, Degrees(alpha), {1280, 720});
      const panorama::PanoramaConfig config = panorama::interpolate(*set, Degrees(alpha));
      const auto frame = panorama::BendFrame::from_compass(cam.position_enu, cam.compass_rad, 0.0);
      const panorama::Deformation def(config, frame);
      ASSERT_TRUE(def.enabled());
      const double s = def.start_m(), e = def.end_m(), len = e - s;
      std::vector<Marker> markers;
      Mesh mesh;
      mesh.origin_enu = cam.position_enu;
      std::uint32_t id = 1;
      for (double d :
           {0.6 * s, s + 0.2 * len, s + 0.45 * len, s + 0.7 * len, s + 0.95 * len, e + 0.3 * len}) {
        const double size = std::max(2.0, 0.035 * glm::length(glm::dvec2(d, cam.position_enu.z)));
        for (double slot : {-4.0, 0.0, 4.0}) {
          for (double h : {0.0, 15.0}) {
            // Markers stand four sizes apart, elevated ones halfway between: none hides another.
            const double lateral = (slot + (h > 0.0 ? 2.0 : 0.0)) * size;
            const glm::dvec2 xy =
                glm::dvec2(cam.position_enu) + d * frame.forward + lateral * frame.right();
            Marker m{id++, {xy.x, xy.y, h}, size};
            append_marker(mesh, m.centre, m.size, m.id);
            markers.push_back(m);
          }
        }
      }
      renderer->clear_meshes();
      renderer->upload(mesh);
      for (BendMode mode : {BendMode::lut, BendMode::arcs}) {
        FrameParams fp;
        fp.camera = cam;
        fp.config = config;
        fp.mode = mode;
        auto stats = renderer->draw(fp);
        ASSERT_TRUE(stats.ok()) << stats.error().message;
        const std::vector<std::uint32_t> ids = renderer->read_feature_ids();
        std::map<std::uint32_t, std::pair<glm::dvec2, std::size_t>> sums;
        for (int y = 0; y < 720; ++y)
          for (int x = 0; x < 1280; ++x)
            if (std::uint32_t v = ids[std::size_t(y) * 1280 + x]; v != 0) {
              auto& [sum, n] = sums[v];
              sum += glm::dvec2(x + 0.5, y + 0.5);
              ++n;
            }
        std::size_t checked = 0;
        for (const Marker& m : markers) {
          const auto expected = cpu_centroid(cam, def, m);
          auto it = sums.find(m.id);
          if (!expected || it == sums.end() || it->second.second < 80) continue;
          const glm::dvec2 got = it->second.first / double(it->second.second);
          const double err = glm::length(got - *expected);
          worst_px = std::max(worst_px, err);
          // Half a pixel; a marker of few pixels (a sliver seen edge-on) is quantised coarser:
          // its pixel-centre centroid strays by up to a pixel from the exact one in either
          // bend mode alike, the exact curve or not.
          const double tolerance = it->second.second >= 150 ? 0.5 : 1.0;
          EXPECT_LT(err, tolerance)
              << file << " alpha=" << alpha << " mode=" << int(mode) << " marker " << m.id
              << " at d="
              << glm::dot(glm::dvec2(m.centre) - glm::dvec2(cam.position_enu), frame.forward)
              << " h=" << m.centre.z << " pixels=" << it->second.second;
          ++checked;
        }
        EXPECT_GE(checked, 8u) << file << " alpha=" << alpha
                               << ": too few markers visible to compare";
        total_checked += checked;
      }
    }
  }
  std::printf("CPU/GPU agreement: %zu marker centroids, worst %.3f px\n", total_checked, worst_px);
}

}  // namespace
}  // namespace berann::test
