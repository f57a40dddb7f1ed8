#include "nav_window.hpp"

#include "kms/kms_display.hpp"
#include "wayland/wayland_window.hpp"

namespace berann::nav {

Result<std::unique_ptr<NavOutput>> NavOutput::open(const Options& options, int& exit_code) {
  const std::string& kind = options.kind;
  std::unique_ptr<NavOutput> out(new NavOutput);
  if (kind == "none") {
    auto device = create_egl_device(options.egl);
    if (!device) return exit_code = 3, device.error();
    out->device_ = std::move(device).value();
  } else if (kind == "wayland") {
    WaylandWindowOptions o;
    o.size = options.size;
    o.title = "Berann navigation";
    o.fullscreen = options.fullscreen;
    auto window = WaylandWindow::open(o);
    if (!window) return exit_code = 3, window.error();
    out->window_ = window->get();
    out->device_ = std::move(window).value();
  } else if (kind == "kms") {
    KmsOptions o;
    o.device = options.drm_device;
    auto display = KmsDisplay::open(o);
    if (!display) return exit_code = 3, display.error();
    out->kms_ = display->get();
    out->device_ = std::move(display).value();
  } else {
    exit_code = 2;
    return Error{"--window " + kind + ": expected none, wayland or kms"};
  }
  return out;
}

NavOutput::~NavOutput() = default;

Result<bool> NavOutput::next_frame(const volatile std::sig_atomic_t& stop) {
  if (kms_) {
    while (!stop) {
      Result<bool> due = kms_->wait_for_frame(0.25);  // wakes to look at `stop`
      if (!due) return due.error();
      if (*due) return true;
    }
    return false;
  }
  if (!window_) return !stop;
  while (!stop) {
    Result<bool> due = window_->wait_for_frame(0.25);  // wakes to look at `stop`
    if (!due) return due.error();
    if (*due) return true;
    if (window_->closed()) return false;
  }
  return false;
}

std::string NavOutput::summary() const {
  if (kms_) {
    const KmsCounts& c = kms_->counts();
    return "kms " + kms_->output_name() + ": " + std::to_string(c.presents) + " presents, " +
           std::to_string(c.flips) + " page flips";
  }
  if (!window_) return {};
  const WaylandCounts& c = window_->counts();
  return "window: " + std::to_string(c.frame_callbacks) + " frame callbacks, " +
         std::to_string(c.presents) + " presents, " + std::to_string(c.configures) +
         " configures, " + std::to_string(c.resizes) + " resizes" +
         (window_->closed() ? ", closed by the compositor" : "");
}

}  // namespace berann::nav
