// FNV-1a 64, what the bake hashes with: the plan's checksums of files (jobs/bake_plan.cpp,
// jobs/plan_folder.cpp) and the features' keys and shapes (scene_builder.cpp). Not for
// anything adversarial.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>

namespace berann::bake::fnv {

inline constexpr std::uint64_t kOffset = 14695981039346656037ull;
inline constexpr std::uint64_t kPrime = 1099511628211ull;

inline void bytes(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * kPrime;
}
template <typename T>
void value(std::uint64_t& h, const T& v) {
  bytes(h, &v, sizeof v);
}
inline void text(std::uint64_t& h, std::string_view s) {
  value(h, s.size());
  bytes(h, s.data(), s.size());
}
// A line or ring: its point count, then every coordinate.
inline void points(std::uint64_t& h, const std::vector<glm::dvec2>& line) {
  value(h, line.size());
  bytes(h, line.data(), line.size() * sizeof(glm::dvec2));
}

}  // namespace berann::bake::fnv
