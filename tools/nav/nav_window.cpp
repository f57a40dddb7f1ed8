#include "nav_window.hpp"

#include "wayland/wayland_window.hpp"

namespace berann::nav {

Result<std::unique_ptr<NavOutput>> NavOutput::open(const std::string& kind, const EglOptions& egl,
                                                   glm::ivec2 size, bool fullscreen,
                                                   int& exit_code) {
  std::unique_ptr<NavOutput> out(new NavOutput);
  if (kind == "none") {
    auto device = create_egl_device(egl);
    if (!device) return exit_code = 3, device.error();
    out->device_ = std::move(device).value();
  } else if (kind == "wayland") {
    WaylandWindowOptions o;
    o.size = size;
    o.title = "Berann navigation";
    o.fullscreen = fullscreen;
    auto window = WaylandWindow::open(o);
    if (!window) return exit_code = 3, window.error();
    out->window_ = window->get();
    out->device_ = std::move(window).value();
  } else {
    exit_code = 2;
    return Error{"--window " + kind + ": expected none or wayland"};
  }
  return out;
}

NavOutput::~NavOutput() = default;

Result<bool> NavOutput::next_frame(const volatile std::sig_atomic_t& stop) {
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
  if (!window_) return {};
  const WaylandCounts& c = window_->counts();
  return "window: " + std::to_string(c.frame_callbacks) + " frame callbacks, " +
         std::to_string(c.presents) + " presents, " + std::to_string(c.configures) +
         " configures, " + std::to_string(c.resizes) + " resizes" +
         (window_->closed() ? ", closed by the compositor" : "");
}

}  // namespace berann::nav
