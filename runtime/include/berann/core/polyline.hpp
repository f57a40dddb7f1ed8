/// @file
/// Small 2D polyline geometry for tests and benchmarks that check where things landed on
/// screen (label glyphs against a projected street): the distance from a point to a polyline.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace berann {

/// The distance from p to the nearest point of the polyline; infinity for fewer than 2 points.
inline double distance_to_polyline(std::span<const glm::dvec2> line, glm::dvec2 p) {
  double best = INFINITY;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const glm::dvec2 a = line[i], d = line[i + 1] - a;
    const double len2 = glm::dot(d, d);
    const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, glm::length(p - (a + t * d)));
  }
  return best;
}

}  // namespace berann
