// WaylandWindow without Wayland (BERANN_WITH_WAYLAND=OFF or no EGL): one clear error.
#include "wayland/wayland_window.hpp"

namespace berann {

Result<std::unique_ptr<WaylandWindow>> WaylandWindow::open(const WaylandWindowOptions&) {
  return Error{"--window wayland: this build has no Wayland support (BERANN_WITH_WAYLAND=OFF)"};
}

}  // namespace berann
