/// @file
/// The feature classes of a scene: one declaration list, expanded where a list is needed
/// (names, colours, counts; the renderer's day and night palettes read the colour columns). Values
/// are stable: they are stored in scene packs.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace berann {

//  X(enum name, id, display name, (day colour RGB), (night colour RGB))
#define BERANN_FEATURE_CLASSES(X)                                                         \
  X(none, 0, "none", (0.70f, 0.70f, 0.70f), (0.30f, 0.30f, 0.30f))                        \
  X(ground, 1, "ground", (0.86f, 0.84f, 0.78f), (0.13f, 0.14f, 0.17f))                    \
  X(building, 2, "building", (0.93f, 0.88f, 0.80f), (0.27f, 0.28f, 0.33f))                \
  X(street, 3, "street", (0.99f, 0.96f, 0.86f), (0.52f, 0.49f, 0.40f))                    \
  X(water, 4, "water", (0.56f, 0.74f, 0.90f), (0.10f, 0.17f, 0.28f))                      \
  X(green, 5, "green", (0.64f, 0.80f, 0.55f), (0.14f, 0.22f, 0.16f))                      \
  X(terrain, 6, "terrain", (0.80f, 0.78f, 0.68f), (0.18f, 0.18f, 0.17f))                  \
  X(landmark, 7, "landmark", (0.95f, 0.62f, 0.40f), (0.85f, 0.55f, 0.30f))                \
  X(railway, 8, "railway", (0.55f, 0.52f, 0.55f), (0.38f, 0.36f, 0.40f))                  \
  X(route, 9, "route", (0.15f, 0.45f, 0.95f), (0.25f, 0.62f, 1.00f))                      \
  X(marker, 10, "marker", (1.00f, 0.00f, 1.00f), (1.00f, 0.00f, 1.00f))                   \
  X(route_travelled, 11, "route_travelled", (0.50f, 0.58f, 0.72f), (0.32f, 0.38f, 0.50f)) \
  X(vehicle, 12, "vehicle", (0.85f, 0.12f, 0.12f), (1.00f, 0.30f, 0.25f))

enum class FeatureClass : std::uint8_t {
#define BERANN_X(name, id, text, day, night) name = id,
  BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
};

inline constexpr std::size_t kFeatureClassCount = 0
#define BERANN_X(name, id, text, day, night) +1
    BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
    ;

constexpr std::string_view feature_class_name(FeatureClass c) {
  switch (c) {
#define BERANN_X(name, id, text, day, night) \
  case FeatureClass::name:                   \
    return text;
    BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
  }
  return "unknown";
}

constexpr std::optional<FeatureClass> feature_class_from_name(std::string_view s) {
#define BERANN_X(name, id, text, day, night) \
  if (s == text) return FeatureClass::name;
  BERANN_FEATURE_CLASSES(BERANN_X)
#undef BERANN_X
  return std::nullopt;
}

}  // namespace berann
