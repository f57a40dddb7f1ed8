// Where berann-nav's frames go (--window): `none` renders offscreen (EGL surfaceless or
// pbuffer, --egl) as fast as the clock allows; `wayland` opens a toplevel on the running
// compositor and draws a frame only when the compositor asks for one (frame callbacks), until
// the window is closed or the run ends. Errors are one line: an unknown --window (exit 2), no
// compositor or GPU (exit 3), a compositor that goes away (exit 4, from next_frame).
#pragma once

#include <csignal>
#include <memory>
#include <string>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>
#include <berann/render/gpu_device.hpp>
#include "egl/egl_device.hpp"

namespace berann {
class WaylandWindow;
}

namespace berann::nav {

class NavOutput {
 public:
  // kind: none or wayland. `egl` is used for none; `size` is the window asked for, or the
  // whole output with `fullscreen`.
  static Result<std::unique_ptr<NavOutput>> open(const std::string& kind, const EglOptions& egl,
                                                 glm::ivec2 size, bool fullscreen, int& exit_code);
  ~NavOutput();
  GpuDevice& device() { return *device_; }
  bool windowed() const { return window_ != nullptr; }
  // Waits until the next frame should be drawn: true to draw, false when the window was
  // closed or `stop` was raised. An error when the compositor went away.
  Result<bool> next_frame(const volatile std::sig_atomic_t& stop);
  // "window wayland-1: 240 frame callbacks, 239 presents, 1 configures, 0 resizes"; empty
  // without a window.
  std::string summary() const;

 private:
  NavOutput() = default;
  std::unique_ptr<GpuDevice> device_;
  WaylandWindow* window_ = nullptr;  // device_, when it is a window
};

}  // namespace berann::nav
