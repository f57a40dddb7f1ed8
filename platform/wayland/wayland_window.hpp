// WaylandWindow: a GpuDevice on an xdg-shell toplevel of the Wayland compositor named by
// WAYLAND_DISPLAY (wayland-client, wayland-egl, EGL's Wayland platform, a GLES 3.0 context).
// The host paces its loop with wait_for_frame(): it dispatches the compositor's events and
// returns once the compositor asks for a frame (a wl_surface frame callback, requested with
// each present), so nothing is drawn that would not be shown. The compositor's configure
// sizes the window (a tiling or kiosk shell, a user's resize): surface_size() follows it and
// the renderer's frame is scaled into it. The close button ends the loop (closed()); a
// compositor that goes away is an error of wait_for_frame (one line naming the call), never a
// hang. Errors name the call ("wl_display_connect(wayland-1): No such file or directory").
// Built without Wayland (BERANN_WITH_WAYLAND=OFF), open() fails with one line saying so.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>
#include <berann/render/gpu_device.hpp>

namespace berann {

struct WaylandWindowOptions {
  glm::ivec2 size{1280, 720};  // asked for; the compositor may configure another
  std::string title = "Berann";
  std::string app_id = "berann";
  bool fullscreen = false;  // ask the shell for the whole output (an in-car display)
};

struct WaylandCounts {
  std::uint64_t frame_callbacks = 0;  // frames the compositor asked for
  std::uint64_t presents = 0;
  std::uint64_t configures = 0;  // xdg_surface configure events acknowledged
  std::uint64_t resizes = 0;     // configures that changed the size
};

class WaylandWindow : public GpuDevice {
 public:
  static Result<std::unique_ptr<WaylandWindow>> open(const WaylandWindowOptions& options);
  // Dispatches events until the compositor asks for the next frame (true), the window is
  // closed (false), or timeout_s passes (false; nothing was asked for). An error when the
  // compositor is gone.
  virtual Result<bool> wait_for_frame(double timeout_s) = 0;
  virtual bool closed() const = 0;
  virtual const WaylandCounts& counts() const = 0;
};

}  // namespace berann
