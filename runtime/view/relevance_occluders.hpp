// The relevance model's occluder term (relevance.hpp, "Occluder"), private to berann_view:
// sight lines from the eye to route samples just ahead, and the buildings standing in them,
// found through a uniform grid over the features with a height and tested against the bent
// sheet through a per-frame table of the CPU deformation. Also the feature table and the route
// as the model keeps them. No allocation per frame once built.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/panorama/deformation.hpp>
#include <berann/render/camera.hpp>
#include <berann/view/relevance.hpp>

#include "view/relevance_grid.hpp"

namespace berann::relevance {

// Per feature, index = id (0 is "none"): floats, as the scene's feature table holds them (a
// city's hundreds of thousands of features), read as doubles.
struct FeatureTable {
  std::vector<glm::vec2> pos_f;      // ground centroid; (0, 0) where not placed
  std::vector<std::uint8_t> placed;  // 1: a finite centroid
  std::vector<float> rho_f;          // footprint radius sqrt(area / pi), capped
  std::vector<float> height_f;       // >= 0, capped
  std::size_t size() const { return pos_f.size(); }
  glm::dvec2 pos(std::size_t j) const { return glm::dvec2(pos_f[j]); }
  double rho(std::size_t j) const { return static_cast<double>(rho_f[j]); }
  double height(std::size_t j) const { return static_cast<double>(height_f[j]); }
};

// The route as the model keeps it: finite points, s non-decreasing; a one-point route is that
// point twice; fewer than 2 points: no route.
struct RouteLine {
  std::vector<glm::dvec2> pos;
  std::vector<double> s;
  bool empty() const { return pos.size() < 2; }
  double length() const { return s.back(); }
  glm::dvec2 at(double s_m) const;  // clamped to the ends
};

// The bent sheet's profile for one frame, sampled from the CPU deformation's bend_plane()
// every step_m from the bend start: at(d, h) is bend_plane(d, h) to within the table's
// interpolation error (millimetres), exact before the bend start (identity), and the
// deformation itself beyond the table.
class BendProfile {
 public:
  static constexpr double kStepM = 5.0;
  void reserve(std::size_t samples) { table_.reserve(samples); }
  void build(const panorama::Deformation& bend, double d_max);
  // (forward, height above R) of the point at ground distance d ahead and height h.
  glm::dvec2 at(double d, double h) const {
    if (!enabled_ || !(d >= start_)) return {d, h};
    const double x = (d - start_) / kStepM;
    if (!(x + 1.0 < static_cast<double>(table_.size()))) return bend_->bend_plane(d, h);
    const auto k = static_cast<std::size_t>(x);
    const double f = x - static_cast<double>(k);
    const Sample& a = table_[k];
    const Sample& b = table_[k + 1];
    return a.point + f * (b.point - a.point) + h * (a.normal + f * (b.normal - a.normal));
  }
  // Max |forward component of the normal| over [d0, d1]: a roof of height h leans by h times
  // this along the forward axis; 1 where the table does not reach.
  double max_lean(double d0, double d1) const;

 private:
  struct Sample {
    glm::dvec2 point;
    glm::dvec2 normal;
  };
  const panorama::Deformation* bend_ = nullptr;
  bool enabled_ = false;
  double start_ = 0.0;
  std::vector<Sample> table_;  // reserved once
};

class OccluderSearch {
 public:
  // The grid over the features with a height; scratch sized for `features`.
  void build(const FeatureTable& features, const RelevanceParams::Occlusion& params);
  // Sets out[j].occluder = o_j for this frame (out has features.size() entries; the rest of
  // it untouched) and the stats' sight lines, candidates and occluders. `camera` is the eye
  // and decides which samples are on screen; `bend` is the sheet (its frame: forward axis,
  // ground plane).
  void find(const FeatureTable& features, const RouteLine& route, const Camera& camera,
            const panorama::Deformation& bend, double progress_m, std::span<FeatureAppearance> out,
            RelevanceModel::FrameStats& stats);

 private:
  struct SightLine {
    double d = 0.0, l = 0.0;  // the route sample, unbent, in the bend frame
  };
  RelevanceParams::Occlusion params_;
  UniformGrid grid_;
  double max_height_ = 0.0;
  // Per feature: the sight line that last tested it, modulo 256 (a byte per feature: all are
  // cleared as the count wraps).
  std::vector<std::uint8_t> stamp_;
  std::uint8_t stamp_now_ = 0;
  BendProfile profile_;
  std::vector<SightLine> lines_;
};

}  // namespace berann::relevance
