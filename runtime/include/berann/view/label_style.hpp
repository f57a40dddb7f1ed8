/// @file
/// The label and landmark style file (routes/styles/labels.json, docs/view.md "Street labels
/// and landmarks"): how street names are sized, kept apart and faded, and how far landmarks
/// grow to stay legible. Read once through the checked JSON reader; every error reads
/// `file: json.path: reason`. Only data: the placement is street_labels.hpp, the scaling
/// landmark_scaling.hpp.
#pragma once

#include <cstddef>
#include <string>

#include <glm/vec3.hpp>

#include <berann/core/result.hpp>

namespace berann {

struct StreetLabelStyle {
  bool enabled = true;
  double text_height_m = 7.0;   ///< the letters' height on the street, before the pixel clamp
  double min_px = 12.0;         ///< text is never drawn smaller (nor placed where it would not fit)
  double max_px = 20.0;         ///< ... nor larger
  double max_turn_deg = 30.0;   ///< the most the baseline may turn under the text
  double keep_turn_deg = 45.0;  ///< hysteresis: a placed label keeps its place up to this turn
  double padding_px = 3.0;      ///< empty margin around every glyph box
  double repeat_px = 300.0;     ///< the same name is not placed again closer than this
  double max_distance_m = 2500.0;  ///< labels farther along the ground are culled first
  double densify_m = 8.0;          ///< the polyline is bent at points this far apart (the accuracy)
  double lift_m = 3.0;          ///< depth-tested against the scene from this high above the street
  int fade_frames = 8;          ///< a label fades in and out over this many frames
  std::size_t max_labels = 48;  ///< placed per frame at most
  glm::vec3 text_rgb{0.12f, 0.12f, 0.16f};
  glm::vec3 halo_rgb{1.0f, 1.0f, 0.97f};
  double halo_px = 1.6;     ///< the halo's width around the letters, at min_px text
  bool avoid_route = true;  ///< no text over the route ribbon ahead or the vehicle
};

struct LandmarkStyle {
  bool enabled = true;
  double min_height_px = 48.0;  ///< a landmark's screen height is kept at or above this
  double max_scale = 8.0;       ///< it grows at most this much
  bool names = true;            ///< named landmarks carry their name above them
  double name_px = 15.0;        ///< the name's text size
  /// A 2D imposter (its picture from its best-view direction, drawn at load) where a landmark
  /// would stay below min_height_px even at max_scale, or where its top is hidden; it fades in
  /// and out over imposter_fade_frames.
  bool imposters = true;
  double imposter_px = 44.0;  ///< the imposter's height on screen
  int imposter_fade_frames = 10;
};

struct LabelStyle {
  StreetLabelStyle streets;
  LandmarkStyle landmarks;
};

/// Reads the style file. Missing sections and members keep the defaults above; unknown
/// members, wrong types and out-of-range values are errors (min_px above max_px,
/// keep_turn_deg below max_turn_deg, ...).
Result<LabelStyle> load_label_style(const std::string& path);
Result<LabelStyle> parse_label_style(const std::string& json_text, const std::string& source);

}  // namespace berann
