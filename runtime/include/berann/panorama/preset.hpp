/// @file
/// Panorama presets P_i = (curve C_i, start s_i, end e_i, view angle phi_i) and preset sets
/// loaded from JSON (schema in the README, "Preset files"). interpolate(set, alpha) gives the
/// configuration for the current view angle (DESIGN §3), linear between neighbouring presets
/// and clamped outside. Does not build LUTs or deform points (panorama_config.hpp does).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/angle.hpp>
#include <berann/core/result.hpp>

namespace berann::panorama {

/// Stylization zones (paper §3.3): S_i = (T_i, T_{i+1}, G_j) with tag points T = (t, delta) on
/// the curve parameter: t = 0 at the bend start s, 1 at its end e (t < 0 before the bend, in
/// the planar near zone; the distance ahead is s + t (e - s) >= 0), delta the half width of the
/// blend between the neighbouring zones, also in curve parameter. The first zone starts at the
/// camera, the last runs to the horizon; neighbouring zones share their tag (no overlap, no
/// gap) and each is at least as long as the blends at its two ends (2 delta <= its length).
inline constexpr std::size_t kMaxZones = 6;

struct ZoneTag {
  double t = 0.0;
  double delta = 0.0;
};

/// The zones of one frame in metres ahead of the camera (PanoramaConfig::zones), for the
/// renderer (which LoA draws where, with a screen-door blend) and the view (which LoA of a tile
/// is needed). Fixed size: building it per frame allocates nothing.
struct StylizationZones {
  int count = 0;                                     ///< 0: no zones
  std::array<int, kMaxZones> loa{};                  ///< LoA per zone (PresetSet::zone_loas index)
  std::array<double, kMaxZones - 1> edge_m{};        ///< zone k ends / k + 1 starts here
  std::array<double, kMaxZones - 1> half_blend_m{};  ///< the blend across edge k: edge +- this
  /// The continuous zone coordinate at distance d ahead: k inside zone k, rising linearly to
  /// k + 1 across the blend at edge k; in [0, count - 1]. The shader's copy: geometry_main.glsl.
  double coordinate(double d_m) const;
  /// Whether a zone of LoA `loa` (or the blend into one) reaches distances [d0, d1] ahead.
  bool reaches(int loa, double d0_m, double d1_m) const;
  /// Whether [d0, d1] lies inside the core of one zone of `loa` (no blend): drawn whole there.
  bool inside_core(int loa, double d0_m, double d1_m) const;
};

struct Preset {
  std::vector<glm::dvec2> control_points;  ///< (forward, up), first (0,0), second with up = 0
  double start_m = 0.0;                    ///< s: distance ahead where the bend starts
  double end_m = 0.0;                      ///< e: where it ends (e > s)
  Degrees view_angle{0.0};                 ///< phi in [0, 90]
  std::vector<ZoneTag> zone_tags;          ///< the tags between zones (zone_loas.size() - 1)
};

struct PresetSet {
  std::string name;
  std::vector<Preset> presets;  ///< sorted by view_angle, strictly increasing, same point count
  /// The LoA of each stylization zone, near to far ("G0", "G1", "G2"), the same for every preset
  /// of the set (their tags interpolate); empty: no zones, one LoA for the whole frame.
  std::vector<std::string> zone_loas;
  /// Relevance at or above which the city stays at the first LoA whatever its zone
  /// ("zone_override_relevance", default 0.9; 1 keeps only r = 1, above 1 never).
  double zone_override_relevance = 0.9;
  /// Max curvature (1/m) over every preset's curve scaled to its e - s: what tessellation must
  /// follow for the tightest shipped bend.
  double max_curvature_per_m() const;
};

/// The interpolated configuration for one frame.
struct PanoramaConfig {
  std::vector<glm::dvec2> control_points;
  double start_m = 0.0;
  double end_m = 0.0;
  StylizationZones zones;  ///< LoA indices into PresetSet::zone_loas
};

/// Parses a preset set from JSON text; `source` names the file in error messages
/// ("routes/presets/x.json: presets[1].end_m: must be greater than start_m (40 <= 60)").
Result<PresetSet> parse_preset_set(const std::string& json_text, const std::string& source);
Result<PresetSet> load_preset_set(const std::string& path);

/// Linear interpolation of control points, s, e and the zone tags between the presets around
/// alpha (zones in metres: edge s + t (e - s), half blend delta (e - s));
/// alpha outside [phi_0, phi_n] (or NaN) clamps to the nearest end preset.
PanoramaConfig interpolate(const PresetSet& set, Degrees alpha);
/// The same into `out`, reusing its storage (the frame loop: no allocation once warm).
void interpolate(const PresetSet& set, Degrees alpha, PanoramaConfig& out);

}  // namespace berann::panorama
