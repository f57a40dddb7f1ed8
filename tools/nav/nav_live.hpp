// The live vehicle path of berann-nav: a GNSS receiver on a serial port (or gpsd), a SocketCAN
// interface (or an already open CAN descriptor) and GPIO lines (day/night, reverse, view
// button), each optional, pumped without blocking into one PoseSession — the same code path
// as a replayed drive — and the pose predicted to each step's time on the steady clock (the
// clock the sources stamp with). A source that fails while running (a device unplugged, a
// bus gone) is reported, counted and closed, then opened again once a second until it comes
// back (an adopted CAN descriptor stays closed); the others carry on and the view
// dead-reckons meanwhile. Opening at start is where a missing device is an error. It does not sleep
// or render; FramePacer paces the host's loop.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/pose/pose_session.hpp>
#include <berann/render/camera.hpp>
#include "gpio/gpio_inputs.hpp"
#include "nav_paths.hpp"

namespace berann::nav {

struct LiveOptions {
  std::string gnss_device;  // a tty (NMEA 0183); empty: no GNSS
  int gnss_baud = 115200;
  std::string gpsd;           // or gpsd's socket, "host:port" (gpsd's JSON reports); empty: none
  std::string can_interface;  // a SocketCAN interface ("can0"); empty: none
  int can_fd = -1;            // or an open SocketCAN-style descriptor to adopt (tests)
  std::string gpio_chip;      // a gpiochip name or path; empty: no GPIO
  std::vector<GpioLineConfig> gpio_lines;
  std::string vehicle_path;  // vehicle.json and vehicle.dbc: both (CAN decoding) or neither
  std::string dbc_path;
  std::string route_path;  // optional: the session matches the pose against it
};

// "day_night=17,reverse=27:low,view=22": a line offset per role, ":low" for active-low lines.
Result<std::vector<GpioLineConfig>> parse_gpio_lines(const std::string& text);

struct LiveCounts {
  std::uint64_t gnss_bytes = 0;
  std::uint64_t fixes = 0;
  std::uint64_t bad_sentences = 0;  // bad or missing checksum, malformed fields
  std::uint64_t can_frames = 0;
  std::uint64_t can_errors = 0;  // error frames and partial records (the bus still runs)
  std::uint64_t gpio_events = 0;
  std::uint64_t sources_failed = 0;    // errors that closed a source (a vanished device)
  std::uint64_t sources_reopened = 0;  // ... and the times it came back
  std::uint64_t gpsd_disconnects = 0;  // gpsd went away (it is reconnected every second)
  std::uint64_t gpsd_reconnects = 0;
};

class LivePath : public VehiclePath {
 public:
  // Always true: a live path is over when the host says so.
  bool step(double t_s, NavigationView& view) override = 0;
  virtual LiveCounts counts() const = 0;
  // The pose of the last step.
  virtual const PoseEstimate& pose() const = 0;
  // One line: each source and its counts, and why it stopped when it did.
  virtual std::string summary() const = 0;
};

// Opens the sources (errors name the device and the call, or the file). The session's ENU
// frame is `scene_origin` when there is one, else the route's first point, else the first fix.
// start_time_s() is steady_now_s() at open.
Result<std::unique_ptr<LivePath>> live_path(const LiveOptions& options,
                                            const std::optional<GeoPoint>& scene_origin);

// What the live summary says about the camera: how far it moved since the first fix, and where
// the vehicle is from it in the last frame (ahead, on its axis, while the camera follows).
class FollowLog {
 public:
  void add(const Camera& camera, const PoseEstimate& pose);  // a frame with a valid pose
  std::string summary() const;

 private:
  std::optional<glm::dvec3> first_camera_enu_;
  Camera last_camera_;
  glm::dvec2 last_vehicle_enu_{0.0};
};

// Paces a live frame loop on the steady clock at `fps`: next() sleeps until the next frame is
// due and returns the steady time to draw it at. A late frame is not made up for: the
// schedule moves on from it.
class FramePacer {
 public:
  FramePacer(double start_s, double fps) : due_s_(start_s), period_s_(1.0 / fps) {}
  double next();

 private:
  double due_s_;
  double period_s_;
};

}  // namespace berann::nav
