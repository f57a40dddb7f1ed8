/// @file
/// Display profiles: what a kind of screen asks of the view beyond its pixel count — its
/// density, which sizes touch targets and the pixel sizes of text and markers, and whether a
/// frame is drawn only when something visible changed (battery). `car` is the landscape
/// in-vehicle screen the shipped styles are tuned for (their pixel sizes are dp there); `phone`
/// is a portrait smartphone, 1080x2340 by default or any portrait size (720x1600), taken to be
/// 68 mm wide (a 6.4-inch phone: 403 dpi at 1080 px, 269 dpi at 720 px). Both render through
/// the GLES 3.0 renderer as it is: nothing in it needs 3.1 (tests/view/phone_gltest.cpp
/// checks the shaders, the GL calls and the size limits against the 3.0 spec). No GL here.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>
#include <berann/view/navigation_view.hpp>

namespace berann {

struct DisplayProfile {
  std::string name;              ///< "car", "phone"
  glm::ivec2 size{1280, 720};    ///< pixels
  double dpi = 160.0;            ///< physical pixels per inch
  double touch_target_mm = 0.0;  ///< pick radius; 0: the tapped pixel only
  bool skip_unchanged_frames = false;
  /// The camera's vertical field of view: 50 degrees, more on a portrait screen so that it
  /// still spans kMinHorizontalFov across (a 1080x2340 phone: 91 degrees).
  Degrees vertical_fov{50.0};
  /// FollowParams::frame_ahead_fraction: the car's 0.3 puts the vehicle a little below the
  /// middle; a portrait screen puts it at kPortraitVehicleY of the height (at a 30 degree view
  /// angle), the route and the city above it.
  double frame_ahead_fraction = 0.3;
  /// Pixels per density-independent pixel (160 dpi = 1).
  double dp_scale() const { return dpi / 160.0; }
  /// touch_target_mm in pixels at this density.
  double pick_radius_px() const { return touch_target_mm / 25.4 * dpi; }
};

/// The phone profile's touch target: a pick radius of 7 mm (about 44 dp).
inline constexpr double kPhoneTouchTargetMm = 7.0;
/// What a portrait screen still spans across, degrees (a landscape 16:9 one spans 79).
inline constexpr double kMinHorizontalFovDeg = 50.0;
/// Where a portrait screen shows the vehicle: this share of the height from the top.
inline constexpr double kPortraitVehicleY = 0.72;
/// The phone's width the density is taken from.
inline constexpr double kPhoneWidthMm = 68.0;

/// The profile `name` ("car", "phone") at `size` (none: the profile's own). Errors: an unknown
/// name, a non-positive size, a phone size that is not portrait.
Result<DisplayProfile> display_profile(std::string_view name,
                                       std::optional<glm::ivec2> size = std::nullopt);

/// Sets what the profile decides in `options`: the size, the field of view, the pick radius,
/// frame skipping and
/// every pixel size of the route overlay, labels and landmarks scaled by dp_scale() (the car
/// profile leaves them as they are).
void apply_display_profile(const DisplayProfile& profile, ViewOptions& options);

}  // namespace berann
