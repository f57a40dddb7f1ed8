#include "wayland/wayland_window.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
#include <poll.h>
#include <wayland-client.h>
#include <wayland-egl.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include <berann/core/log.hpp>
#include <berann/pose/input_sources.hpp>
#include "egl/egl_config.hpp"
#include "egl/egl_device.hpp"
#include "xdg-shell-client-protocol.h"

namespace berann {
namespace {

class WaylandEglWindow final : public WaylandWindow {
 public:
  static Result<std::unique_ptr<WaylandWindow>> open(const WaylandWindowOptions& o);
  ~WaylandEglWindow() override;

  Status make_current() override {
    if (!eglMakeCurrent(egl_display_, egl_surface_, egl_surface_, context_))
      return Error{egl_fail("eglMakeCurrent")};
    return ok_status();
  }
  glm::ivec2 surface_size() const override { return size_; }
  Status present() override;
  std::string description() const override;
  Result<bool> wait_for_frame(double timeout_s) override;
  bool closed() const override { return closed_; }
  const WaylandCounts& counts() const override { return counts_; }

 private:
  WaylandEglWindow() = default;
  Status connect(const WaylandWindowOptions& o);
  Status create_egl();
  // Flushes requests, dispatches what is queued, waits up to timeout_ms for more.
  Status dispatch(int timeout_ms);
  Error lost(const char* call) const {
    const int e = errno;
    if (display_ && wl_display_get_error(display_) == EPROTO) {  // it closed on us: why
      const wl_interface* iface = nullptr;
      std::uint32_t id = 0;
      const std::uint32_t code = wl_display_get_protocol_error(display_, &iface, &id);
      return Error{"wayland " + name_ + ": " + call + ": protocol error " + std::to_string(code) +
                   " on " + (iface ? iface->name : "?") + "@" + std::to_string(id)};
    }
    return Error{"wayland " + name_ + ": " + call + ": " + std::strerror(e) +
                 " (the compositor went away)"};
  }

  static void on_global(void* data, wl_registry* r, std::uint32_t name, const char* iface,
                        std::uint32_t version) {
    auto* w = static_cast<WaylandEglWindow*>(data);
    if (std::strcmp(iface, wl_compositor_interface.name) == 0)
      w->compositor_ = static_cast<wl_compositor*>(
          wl_registry_bind(r, name, &wl_compositor_interface, std::min(version, 4u)));
    else if (std::strcmp(iface, xdg_wm_base_interface.name) == 0)
      w->wm_base_ = static_cast<xdg_wm_base*>(
          wl_registry_bind(r, name, &xdg_wm_base_interface, std::min(version, 2u)));
  }
  static void on_global_remove(void*, wl_registry*, std::uint32_t) {}
  static void on_ping(void*, xdg_wm_base* base, std::uint32_t serial) {
    xdg_wm_base_pong(base, serial);
  }
  static void on_surface_configure(void* data, xdg_surface* s, std::uint32_t serial) {
    auto* w = static_cast<WaylandEglWindow*>(data);
    xdg_surface_ack_configure(s, serial);
    ++w->counts_.configures;
    w->configured_ = true;
    if (w->pending_size_.x > 0 && w->pending_size_.y > 0 && w->pending_size_ != w->size_) {
      w->size_ = w->pending_size_;
      if (w->egl_window_) wl_egl_window_resize(w->egl_window_, w->size_.x, w->size_.y, 0, 0);
      ++w->counts_.resizes;
    }
  }
  // 0 x 0: the client chooses (it keeps its size).
  static void on_toplevel_configure(void* data, xdg_toplevel*, std::int32_t width,
                                    std::int32_t height, wl_array*) {
    static_cast<WaylandEglWindow*>(data)->pending_size_ = {width, height};
  }
  static void on_toplevel_bounds(void*, xdg_toplevel*, std::int32_t, std::int32_t) {}
  static void on_toplevel_capabilities(void*, xdg_toplevel*, wl_array*) {}
  static void on_toplevel_close(void* data, xdg_toplevel*) {
    static_cast<WaylandEglWindow*>(data)->closed_ = true;
  }
  static void on_frame_done(void* data, wl_callback* cb, std::uint32_t) {
    auto* w = static_cast<WaylandEglWindow*>(data);
    wl_callback_destroy(cb);
    w->frame_callback_ = nullptr;
    w->frame_due_ = true;
    ++w->counts_.frame_callbacks;
  }

  static constexpr wl_registry_listener kRegistry{&on_global, &on_global_remove};
  static constexpr xdg_wm_base_listener kWmBase{&on_ping};
  static constexpr xdg_surface_listener kXdgSurface{&on_surface_configure};
  static constexpr xdg_toplevel_listener kToplevel{&on_toplevel_configure, &on_toplevel_close,
                                                   &on_toplevel_bounds, &on_toplevel_capabilities};
  static constexpr wl_callback_listener kFrame{&on_frame_done};

  std::string name_;
  wl_display* display_ = nullptr;
  wl_registry* registry_ = nullptr;
  wl_compositor* compositor_ = nullptr;
  xdg_wm_base* wm_base_ = nullptr;
  wl_surface* surface_ = nullptr;
  xdg_surface* xdg_surface_ = nullptr;
  xdg_toplevel* toplevel_ = nullptr;
  wl_callback* frame_callback_ = nullptr;
  wl_egl_window* egl_window_ = nullptr;
  EGLDisplay egl_display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  EGLSurface egl_surface_ = EGL_NO_SURFACE;
  glm::ivec2 size_{0};
  glm::ivec2 pending_size_{0};  // the toplevel's configure, applied on the surface's
  bool configured_ = false;
  bool frame_due_ = true;  // the first frame needs no callback
  bool closed_ = false;
  WaylandCounts counts_;
};

Result<std::unique_ptr<WaylandWindow>> WaylandEglWindow::open(const WaylandWindowOptions& o) {
  std::unique_ptr<WaylandEglWindow> w(new WaylandEglWindow);
  if (Status st = w->connect(o); !st.ok()) return st.error();
  if (Status st = w->create_egl(); !st.ok())
    return Error{"wayland " + w->name_ + ": " + st.error().message};
  return std::unique_ptr<WaylandWindow>(std::move(w));
}

Status WaylandEglWindow::connect(const WaylandWindowOptions& o) {
  const char* env = std::getenv("WAYLAND_DISPLAY");
  name_ = env && *env ? env : "wayland-0";
  display_ = wl_display_connect(nullptr);
  if (!display_)
    return Error{"wl_display_connect(" + name_ + "): " + std::strerror(errno) +
                 " (no Wayland compositor: is WAYLAND_DISPLAY/XDG_RUNTIME_DIR set?)"};
  registry_ = wl_display_get_registry(display_);
  wl_registry_add_listener(registry_, &kRegistry, this);
  if (wl_display_roundtrip(display_) < 0) return lost("wl_display_roundtrip");
  if (!compositor_ || !wm_base_)
    return Error{"wayland " + name_ + ": the compositor offers no " +
                 (compositor_ ? "xdg_wm_base (xdg-shell)" : "wl_compositor")};
  xdg_wm_base_add_listener(wm_base_, &kWmBase, this);
  surface_ = wl_compositor_create_surface(compositor_);
  xdg_surface_ = xdg_wm_base_get_xdg_surface(wm_base_, surface_);
  xdg_surface_add_listener(xdg_surface_, &kXdgSurface, this);
  toplevel_ = xdg_surface_get_toplevel(xdg_surface_);
  xdg_toplevel_add_listener(toplevel_, &kToplevel, this);
  xdg_toplevel_set_title(toplevel_, o.title.c_str());
  xdg_toplevel_set_app_id(toplevel_, o.app_id.c_str());
  if (o.fullscreen) xdg_toplevel_set_fullscreen(toplevel_, nullptr);
  size_ = o.size;
  wl_surface_commit(surface_);  // no buffer yet: asks for the first configure
  for (int i = 0; i < 100 && !configured_ && !closed_; ++i)
    if (wl_display_roundtrip(display_) < 0) return lost("wl_display_roundtrip");
  if (!configured_) return Error{"wayland " + name_ + ": no xdg_surface configure"};
  return ok_status();
}

Status WaylandEglWindow::create_egl() {
  auto egl_display = egl_platform_display(EGL_PLATFORM_WAYLAND_KHR, display_, "wayland");
  if (!egl_display) return egl_display.error();
  egl_display_ = *egl_display;
  // RGBA, although the frames are opaque (alpha 1 everywhere): Mesa 22.3's llvmpipe shows an
  // alpha-less (XRGB) window buffer as white on weston 10 (tests/tools/nav_wayland.sh).
  const auto config_attribs = gles3_config_attribs(EGL_WINDOW_BIT, 8, 0);
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (!eglChooseConfig(egl_display_, config_attribs.data(), &config, 1, &count))
    return Error{egl_fail("eglChooseConfig")};
  if (count == 0) return Error{"eglChooseConfig: no GLES 3 window config on this display"};
  auto context = egl_gles30_context(egl_display_, config);
  if (!context) return context.error();
  context_ = *context;
  egl_window_ = wl_egl_window_create(surface_, size_.x, size_.y);
  if (!egl_window_) return Error{"wl_egl_window_create: failed"};
  egl_surface_ = eglCreateWindowSurface(
      egl_display_, config, reinterpret_cast<EGLNativeWindowType>(egl_window_), nullptr);
  if (egl_surface_ == EGL_NO_SURFACE) return Error{egl_fail("eglCreateWindowSurface")};
  if (Status st = make_current(); !st.ok()) return st;
  // Frame callbacks pace the loop; eglSwapBuffers must not wait for them a second time.
  if (!eglSwapInterval(egl_display_, 0)) return Error{egl_fail("eglSwapInterval")};
  return ok_status();
}

WaylandEglWindow::~WaylandEglWindow() {
  if (egl_display_ != EGL_NO_DISPLAY) {
    eglMakeCurrent(egl_display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (egl_surface_ != EGL_NO_SURFACE) eglDestroySurface(egl_display_, egl_surface_);
    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(egl_display_, context_);
    eglTerminate(egl_display_);
  }
  if (egl_window_) wl_egl_window_destroy(egl_window_);
  if (frame_callback_) wl_callback_destroy(frame_callback_);
  if (toplevel_) xdg_toplevel_destroy(toplevel_);
  if (xdg_surface_) xdg_surface_destroy(xdg_surface_);
  if (surface_) wl_surface_destroy(surface_);
  if (wm_base_) xdg_wm_base_destroy(wm_base_);
  if (compositor_) wl_compositor_destroy(compositor_);
  if (registry_) wl_registry_destroy(registry_);
  if (display_) wl_display_disconnect(display_);
}

Status WaylandEglWindow::present() {
  // Ask for the next frame before the swap commits the surface.
  if (!frame_callback_) {
    frame_callback_ = wl_surface_frame(surface_);
    wl_callback_add_listener(frame_callback_, &kFrame, this);
  }
  frame_due_ = false;
  if (!eglSwapBuffers(egl_display_, egl_surface_)) {
    std::string egl = egl_fail("eglSwapBuffers");
    if (const int e = wl_display_get_error(display_); e != 0) {  // the connection is gone
      errno = e;
      return lost("eglSwapBuffers");
    }
    return Error{egl};
  }
  ++counts_.presents;
  if (wl_display_flush(display_) < 0 && errno != EAGAIN) return lost("wl_display_flush");
  return ok_status();
}

std::string WaylandEglWindow::description() const {
  const char* version = eglQueryString(egl_display_, EGL_VERSION);
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return "Wayland " + name_ + ", EGL " + (version ? version : "?") + ", " +
         (renderer ? renderer : "?");
}

Status WaylandEglWindow::dispatch(int timeout_ms) {
  while (wl_display_prepare_read(display_) != 0)
    if (wl_display_dispatch_pending(display_) < 0) return lost("wl_display_dispatch_pending");
  if (wl_display_flush(display_) < 0 && errno != EAGAIN) {
    wl_display_cancel_read(display_);
    return lost("wl_display_flush");
  }
  pollfd p{wl_display_get_fd(display_), POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready > 0 && (p.revents & (POLLERR | POLLHUP)) && !(p.revents & POLLIN)) {
    wl_display_cancel_read(display_);
    errno = EPIPE;
    return lost("poll");
  }
  if (ready > 0) {
    if (wl_display_read_events(display_) < 0) return lost("wl_display_read_events");
  } else {
    wl_display_cancel_read(display_);
  }
  if (wl_display_dispatch_pending(display_) < 0) return lost("wl_display_dispatch_pending");
  return ok_status();
}

Result<bool> WaylandEglWindow::wait_for_frame(double timeout_s) {
  const double until = steady_now_s() + timeout_s;
  while (!frame_due_ && !closed_) {
    const double left_s = until - steady_now_s();
    if (left_s <= 0.0) return false;
    if (Status st = dispatch(std::max(1, int(std::ceil(left_s * 1000.0)))); !st.ok())
      return st.error();
  }
  if (Status st = dispatch(0); !st.ok()) return st.error();  // configures, close
  return !closed_;
}

}  // namespace

Result<std::unique_ptr<WaylandWindow>> WaylandWindow::open(const WaylandWindowOptions& options) {
  return WaylandEglWindow::open(options);
}

}  // namespace berann
