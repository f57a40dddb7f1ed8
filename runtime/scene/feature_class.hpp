// The feature classes of a scene: one declaration list, expanded where a list is needed
// (names, colours, counts). Values are stable: they are stored in scene packs.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace berann {

//  X(enum name, id, display name)
#define BERANN_FEATURE_CLASSES(X) \
  X(none, 0, "none")              \
  X(ground, 1, "ground")          \
  X(building, 2, "building")      \
  X(street, 3, "street")          \
  X(water, 4, "water")            \
  X(green, 5, "green")            \
  X(terrain, 6, "terrain")        \
  X(landmark, 7, "landmark")      \
  X(railway, 8, "railway")        \
  X(route, 9, "route")            \
  X(marker, 10, "marker")

enum class FeatureClass : std::uint8_t {
#define BERANN_X(name, id, text) name = id,
  BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
};

inline constexpr std::size_t kFeatureClassCount = 0
#define BERANN_X(name, id, text) +1
    BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
    ;

constexpr std::string_view feature_class_name(FeatureClass c) {
  switch (c) {
#define BERANN_X(name, id, text) \
  case FeatureClass::name:       \
    return text;
    BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
  }
  return "unknown";
}

constexpr std::optional<FeatureClass> feature_class_from_name(std::string_view s) {
#define BERANN_X(name, id, text) \
  if (s == text) return FeatureClass::name;
  BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
  return std::nullopt;
}

}  // namespace berann
