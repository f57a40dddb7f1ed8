// Frame skipping for battery-powered hosts (the phone profile): a frame is drawn only when
// something it shows would differ from the last frame drawn — the camera (position, heading,
// view angle, field of view), the vehicle marker, the route progress and manoeuvre, the
// palette's day/night blend, a label still fading, or a host change (scene, route, regions of
// interest, view-angle override) that bumps `generation`. Differences below what a pixel can
// show (1 cm, 1e-4 rad, 1e-3 of the palette blend) do not count, and are measured against the
// last frame *drawn*, so a slow drift still redraws once it adds up. Pure; private to
// berann_view (NavigationView::render_frame).
#pragma once

#include <cstdint>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/render/camera.hpp>
#include <berann/view/street_labels.hpp>

namespace berann {

struct FrameInputs {
  Camera camera;  // view_angle: the policy's alpha of the frame
  bool vehicle_valid = false;
  glm::dvec2 vehicle_enu{0.0};
  double vehicle_yaw_enu_rad = 0.0;
  double route_progress_m = 0.0;
  bool has_next_turn = false;
  double next_turn_s_m = 0.0;
  int pose_status = -1;  // PoseStatus, as a number
  double night = 0.0;
  bool labels_fading = false;  // the last drawn frame had a label between faded in and out
  std::uint64_t generation = 0;
};

// Whether a frame with `next` would show something `drawn` (the last frame drawn) did not.
bool frame_differs(const FrameInputs& drawn, const FrameInputs& next);

// Whether any label of the frame is still fading in or out (it changes on the next frame).
bool labels_fading(const StreetLabelFrame& frame);

}  // namespace berann
