#include <berann/view/display_profile.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace berann {

Result<DisplayProfile> display_profile(std::string_view name, std::optional<glm::ivec2> size) {
  const auto size_text = [](glm::ivec2 s) {
    return std::to_string(s.x) + "x" + std::to_string(s.y);
  };
  DisplayProfile p;
  p.name = std::string(name);
  if (name == "car") {
    p.size = size.value_or(glm::ivec2(1280, 720));
  } else if (name == "phone") {
    p.size = size.value_or(glm::ivec2(1080, 2340));
    if (p.size.x > 0 && p.size.y > 0 && p.size.x >= p.size.y)
      return Error{"profile phone: " + size_text(p.size) +
                   " is not portrait (width < height, e.g. 1080x2340 or 720x1600)"};
    p.dpi = p.size.x / (kPhoneWidthMm / 25.4);
    p.touch_target_mm = kPhoneTouchTargetMm;
    p.skip_unchanged_frames = true;
  } else {
    return Error{"profile " + std::string(name) + ": expected car or phone"};
  }
  if (p.size.x <= 0 || p.size.y <= 0)
    return Error{"profile " + p.name + ": size " + size_text(p.size) + " must be positive"};
  const double half = 0.5 * Degrees(kMinHorizontalFovDeg).radians().value;
  const double fov = 2.0 * std::atan(std::tan(half) * p.size.y / p.size.x);
  p.vertical_fov = Degrees(std::max(50.0, Radians(fov).degrees().value));
  if (p.size.y > p.size.x) {
    // The vehicle kPortraitVehicleY down: theta below the view axis, seen from the eye at
    // alpha; the camera looks 1 - tan(alpha) / tan(alpha + theta) of its distance ahead of it.
    const double theta =
        std::atan((2.0 * kPortraitVehicleY - 1.0) * std::tan(0.5 * p.vertical_fov.radians().value));
    const double alpha = Degrees(30.0).radians().value;
    p.frame_ahead_fraction = 1.0 - std::tan(alpha) / std::tan(alpha + theta);
  }
  return p;
}

void apply_display_profile(const DisplayProfile& profile, ViewOptions& o) {
  o.size = profile.size;
  o.camera.placement.vertical_fov = profile.vertical_fov;
  o.camera.frame_ahead_fraction = profile.frame_ahead_fraction;
  o.pick_radius_px = profile.pick_radius_px();
  o.skip_unchanged_frames = profile.skip_unchanged_frames;
  const double k = profile.dp_scale();
  if (k == 1.0) return;
  o.route_style.min_width_px *= k;
  o.route_style.vehicle_min_px *= k;
  o.route_style.manoeuvre_min_px *= k;
  if (!o.labels) return;
  StreetLabelStyle& st = o.labels->streets;
  for (double* px : {&st.min_px, &st.max_px, &st.padding_px, &st.repeat_px, &st.halo_px}) *px *= k;
  LandmarkStyle& lm = o.labels->landmarks;
  lm.min_height_px *= k;
  lm.name_px *= k;
  lm.imposter_px *= k;
}

}  // namespace berann
