// Where berann-nav's frames go (--window): `none` renders offscreen (EGL surfaceless or
// pbuffer, --egl) as fast as the clock allows; `wayland` opens a toplevel on the running
// compositor and draws a frame only when the compositor asks for one (frame callbacks), until
// the window is closed or the run ends; `kms` drives a bare display (--drm-device, else the
// first card) and draws a frame once the last page flip has landed (vblank). Errors are one
// line: an unknown --window (exit 2), no compositor, DRM device or GPU (exit 3), a compositor
// or device that goes away (exit 4, from next_frame).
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
class KmsDisplay;
}  // namespace berann

namespace berann::nav {

class NavOutput {
 public:
  struct Options {
    std::string kind = "none";   // none, wayland or kms
    EglOptions egl;              // none: the offscreen surface
    glm::ivec2 size{1280, 720};  // wayland: the window asked for
    bool fullscreen = false;     // wayland: the whole output instead
    std::string drm_device;      // kms: the card; empty: the first that opens
  };
  static Result<std::unique_ptr<NavOutput>> open(const Options& options, int& exit_code);
  ~NavOutput();
  GpuDevice& device() { return *device_; }
  bool windowed() const { return window_ != nullptr || kms_ != nullptr; }
  // Waits until the next frame should be drawn: true to draw, false when the window was
  // closed or `stop` was raised. An error when the compositor or the device went away.
  Result<bool> next_frame(const volatile std::sig_atomic_t& stop);
  // "window: 240 frame callbacks, 239 presents, 1 configures, 0 resizes" or "kms /dev/dri/card0
  // HDMI-A-1 1920x1080@60: 240 presents, 239 page flips"; empty offscreen.
  std::string summary() const;

 private:
  NavOutput() = default;
  std::unique_ptr<GpuDevice> device_;
  WaylandWindow* window_ = nullptr;  // device_, when it is a window
  KmsDisplay* kms_ = nullptr;        // device_, when it is a KMS display
};

}  // namespace berann::nav
