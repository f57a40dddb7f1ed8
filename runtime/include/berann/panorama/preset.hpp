/// @file
/// Panorama presets P_i = (curve C_i, start s_i, end e_i, view angle phi_i) and preset sets
/// loaded from JSON (schema in the README, "Preset files"). interpolate(set, alpha) gives the
/// configuration for the current view angle (DESIGN §3), linear between neighbouring presets
/// and clamped outside. Does not build LUTs or deform points (panorama_config.hpp does).
#pragma once

#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/angle.hpp>
#include <berann/core/result.hpp>

namespace berann::panorama {

struct Preset {
  std::vector<glm::dvec2> control_points;  ///< (forward, up), first (0,0), second with up = 0
  double start_m = 0.0;                    ///< s: distance ahead where the bend starts
  double end_m = 0.0;                      ///< e: where it ends (e > s)
  Degrees view_angle{0.0};                 ///< phi in [0, 90]
};

struct PresetSet {
  std::string name;
  std::vector<Preset> presets;  ///< sorted by view_angle, strictly increasing, same point count
  /// Max curvature (1/m) over every preset's curve scaled to its e - s: what tessellation must
  /// follow for the tightest shipped bend.
  double max_curvature_per_m() const;
};

/// The interpolated configuration for one frame.
struct PanoramaConfig {
  std::vector<glm::dvec2> control_points;
  double start_m = 0.0;
  double end_m = 0.0;
};

/// Parses a preset set from JSON text; `source` names the file in error messages
/// ("routes/presets/x.json: presets[1].end_m: must be greater than start_m (40 <= 60)").
Result<PresetSet> parse_preset_set(const std::string& json_text, const std::string& source);
Result<PresetSet> load_preset_set(const std::string& path);

/// Linear interpolation of control points, s and e between the presets around alpha;
/// alpha outside [phi_0, phi_n] (or NaN) clamps to the nearest end preset.
PanoramaConfig interpolate(const PresetSet& set, Degrees alpha);

}  // namespace berann::panorama
