// Frame skipping for battery-powered hosts (the phone profile): a frame is drawn only when
// something it shows would differ from the last frame drawn — the camera (position, heading,
// view angle, field of view), the vehicle marker, the route progress and manoeuvre, the
// palette's day/night blend, a label still fading, or a host change (scene, route, regions of
// interest, view-angle override) that bumps `generation`. Motion counts from half a pixel on
// screen: a turn of the camera by half a pixel's angle, a move of it by that angle at the
// nearest ground it sees (its height), a move of the vehicle or of the route's split by that
// angle at the vehicle's distance, a turn of the marker that moves its tip by half a pixel;
// the palette from 1e-3 of its blend. It is measured against the last frame *drawn*, so a slow
// drift still redraws once it adds up. Pure; private to berann_view
// (NavigationView::render_frame).
#pragma once

#include <cstdint>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/render/camera.hpp>
#include <berann/view/street_labels.hpp>

namespace berann {

struct FrameInputs {
  Camera camera;            // view_angle: the policy's alpha of the frame
  double ground_z_m = 0.0;  // the reference plane: the nearest ground is the eye's height away
  bool vehicle_valid = false;
  glm::dvec3 vehicle_enu{0.0};   // on the ground
  double marker_half_px = 14.0;  // the vehicle marker's half length on screen, at least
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
