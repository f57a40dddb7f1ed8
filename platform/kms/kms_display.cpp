#include "kms/kms_display.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
#include <fcntl.h>
#include <gbm.h>
#include <poll.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <berann/core/log.hpp>
#include <berann/pose/input_sources.hpp>
#include "egl/egl_config.hpp"
#include "egl/egl_device.hpp"

namespace berann {
namespace {

// "drmModeGetResources(/dev/null): Inappropriate ioctl for device (not a KMS device)"
Error drm_fail(const std::string& call, const std::string& path, int err) {
  std::string m = call + "(" + path + "): " + std::strerror(err);
  if (err == ENOTTY || err == EINVAL || err == EOPNOTSUPP) m += " (not a KMS device)";
  if (err == EACCES || err == EPERM) m += " (not DRM master: is a compositor running on it?)";
  return Error{m};
}

// The connectors of a device as plain data, for choose_kms_output.
// `raw` gets each connector's kernel modes, in the same order.
std::vector<KmsConnectorInfo> read_connectors(int fd, const drmModeRes& res,
                                              std::vector<std::vector<drmModeModeInfo>>& raw) {
  std::vector<KmsConnectorInfo> out;
  for (int i = 0; i < res.count_connectors; ++i) {
    drmModeConnector* c = drmModeGetConnector(fd, res.connectors[i]);
    if (!c) continue;
    KmsConnectorInfo info;
    info.id = c->connector_id;
    const char* type = drmModeGetConnectorTypeName(c->connector_type);
    info.name = std::string(type ? type : "unknown") + "-" + std::to_string(c->connector_type_id);
    info.connected = c->connection == DRM_MODE_CONNECTED;
    std::vector<drmModeModeInfo> modes(c->modes, c->modes + c->count_modes);
    for (const drmModeModeInfo& m : modes)
      info.modes.push_back(
          {m.hdisplay, m.vdisplay, int(m.vrefresh), (m.type & DRM_MODE_TYPE_PREFERRED) != 0});
    raw.push_back(std::move(modes));
    out.push_back(std::move(info));
    drmModeFreeConnector(c);
  }
  return out;
}

class GbmKmsDisplay final : public KmsDisplay {
 public:
  static Result<std::unique_ptr<KmsDisplay>> open(const KmsOptions& o);
  ~GbmKmsDisplay() override;

  Status make_current() override {
    if (!eglMakeCurrent(egl_display_, egl_surface_, egl_surface_, context_))
      return Error{egl_fail("eglMakeCurrent")};
    return ok_status();
  }
  glm::ivec2 surface_size() const override { return {mode_.hdisplay, mode_.vdisplay}; }
  Status present() override;
  std::string description() const override {
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return "KMS " + output_name() + ", " + (renderer ? renderer : "?");
  }
  Result<bool> wait_for_frame(double timeout_s) override;
  const KmsCounts& counts() const override { return counts_; }
  std::string output_name() const override {
    return path_ + " " + connector_name_ + " " + std::to_string(mode_.hdisplay) + "x" +
           std::to_string(mode_.vdisplay) + "@" + std::to_string(mode_.vrefresh);
  }

 private:
  GbmKmsDisplay() = default;
  // Opens the device, chooses the connector, its mode and a CRTC.
  Status open_output(const std::string& path);
  Status create_gbm();  // the GBM device and the scanout surface of the mode's size
  Status create_egl();
  // The framebuffer of a GBM buffer, added once and kept with the buffer.
  Result<std::uint32_t> framebuffer_of(gbm_bo* bo);
  static void on_flip(int, unsigned, unsigned, unsigned, void* data) {
    auto* d = static_cast<GbmKmsDisplay*>(data);
    d->flip_pending_ = false;
    ++d->counts_.flips;
    if (d->shown_bo_) gbm_surface_release_buffer(d->gbm_surface_, d->shown_bo_);
    d->shown_bo_ = d->queued_bo_;
    d->queued_bo_ = nullptr;
  }

  std::string path_;
  int fd_ = -1;
  std::uint32_t connector_id_ = 0, crtc_id_ = 0;
  std::string connector_name_;
  drmModeModeInfo mode_{};
  drmModeCrtc* saved_crtc_ = nullptr;  // restored on close
  gbm_device* gbm_ = nullptr;
  gbm_surface* gbm_surface_ = nullptr;
  gbm_bo* shown_bo_ = nullptr;   // on screen
  gbm_bo* queued_bo_ = nullptr;  // flipping to
  bool flip_pending_ = false;
  bool mode_set_ = false;
  EGLDisplay egl_display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  EGLSurface egl_surface_ = EGL_NO_SURFACE;
  KmsCounts counts_;
};

Result<std::unique_ptr<KmsDisplay>> GbmKmsDisplay::open(const KmsOptions& o) {
  std::vector<std::string> paths;
  if (!o.device.empty()) {
    paths.push_back(o.device);
  } else {
    paths = list_drm_cards();
    if (paths.empty())
      return Error{"kms: no DRM device in /dev/dri (no card* node; give --drm-device PATH)"};
  }
  Error first{""};
  for (const std::string& path : paths) {
    std::unique_ptr<GbmKmsDisplay> d(new GbmKmsDisplay);
    Status st = d->open_output(path);
    if (st.ok()) st = d->create_gbm();
    if (st.ok()) st = d->create_egl();
    if (st.ok()) return std::unique_ptr<KmsDisplay>(std::move(d));
    if (first.message.empty()) first = st.error();
    BERANN_LOG_DEBUG("kms: %s", st.error().message.c_str());
  }
  return Error{"kms: " + first.message};
}

Status GbmKmsDisplay::open_output(const std::string& path) {
  path_ = path;
  fd_ = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) return drm_fail("open", path, errno);
  drmModeRes* res = drmModeGetResources(fd_);
  if (!res) return drm_fail("drmModeGetResources", path, errno ? errno : ENOTTY);
  std::vector<std::vector<drmModeModeInfo>> raw;
  const std::vector<KmsConnectorInfo> connectors = read_connectors(fd_, *res, raw);
  auto choice = choose_kms_output(connectors);
  if (!choice) {
    drmModeFreeResources(res);
    return Error{path + ": " + choice.error().message};
  }
  const KmsConnectorInfo& c = connectors[choice->connector];
  connector_id_ = c.id;
  connector_name_ = c.name;
  mode_ = raw[choice->connector][choice->mode];
  // A CRTC the connector's encoders can drive: its current one, else the first possible.
  drmModeConnector* conn = drmModeGetConnector(fd_, connector_id_);
  for (int e = 0; conn && e < conn->count_encoders && crtc_id_ == 0; ++e) {
    drmModeEncoder* enc = drmModeGetEncoder(fd_, conn->encoders[e]);
    if (!enc) continue;
    if (enc->encoder_id == conn->encoder_id && enc->crtc_id) crtc_id_ = enc->crtc_id;
    for (int k = 0; k < res->count_crtcs && crtc_id_ == 0; ++k)
      if (enc->possible_crtcs & (1u << k)) crtc_id_ = res->crtcs[k];
    drmModeFreeEncoder(enc);
  }
  if (conn) drmModeFreeConnector(conn);
  drmModeFreeResources(res);
  if (crtc_id_ == 0) return Error{path + ": " + connector_name_ + ": no CRTC can drive it"};
  saved_crtc_ = drmModeGetCrtc(fd_, crtc_id_);
  return ok_status();
}

Status GbmKmsDisplay::create_gbm() {
  gbm_ = gbm_create_device(fd_);
  if (!gbm_) return drm_fail("gbm_create_device", path_, errno ? errno : ENODEV);
  gbm_surface_ = gbm_surface_create(gbm_, mode_.hdisplay, mode_.vdisplay, GBM_FORMAT_XRGB8888,
                                    GBM_BO_USE_SCANOUT | GBM_BO_USE_RENDERING);
  if (!gbm_surface_) return drm_fail("gbm_surface_create", path_, errno ? errno : ENODEV);
  return ok_status();
}

Status GbmKmsDisplay::create_egl() {
  auto egl_display = egl_platform_display(EGL_PLATFORM_GBM_KHR, gbm_, "gbm");
  if (!egl_display) return egl_display.error();
  egl_display_ = *egl_display;
  // The config whose native visual is the GBM surface's format (XRGB8888).
  const auto attribs = gles3_config_attribs(EGL_WINDOW_BIT, 0, 0);
  EGLint count = 0;
  if (!eglChooseConfig(egl_display_, attribs.data(), nullptr, 0, &count) || count == 0)
    return Error{"eglChooseConfig: no GLES 3 window config on " + path_};
  std::vector<EGLConfig> configs(static_cast<std::size_t>(count));
  eglChooseConfig(egl_display_, attribs.data(), configs.data(), count, &count);
  EGLConfig config = nullptr;
  for (EGLConfig c : configs) {
    EGLint visual = 0;
    if (eglGetConfigAttrib(egl_display_, c, EGL_NATIVE_VISUAL_ID, &visual) &&
        visual == EGLint(GBM_FORMAT_XRGB8888)) {
      config = c;
      break;
    }
  }
  if (!config) return Error{"eglChooseConfig: no config for GBM_FORMAT_XRGB8888 on " + path_};
  auto context = egl_gles30_context(egl_display_, config);
  if (!context) return context.error();
  context_ = *context;
  egl_surface_ = eglCreateWindowSurface(
      egl_display_, config, reinterpret_cast<EGLNativeWindowType>(gbm_surface_), nullptr);
  if (egl_surface_ == EGL_NO_SURFACE) return Error{egl_fail("eglCreateWindowSurface")};
  return make_current();
}

GbmKmsDisplay::~GbmKmsDisplay() {
  if (flip_pending_ && fd_ >= 0) (void)wait_for_frame(0.1);  // let the last flip land
  if (saved_crtc_) {
    drmModeSetCrtc(fd_, saved_crtc_->crtc_id, saved_crtc_->buffer_id, saved_crtc_->x,
                   saved_crtc_->y, &connector_id_, 1, &saved_crtc_->mode);
    drmModeFreeCrtc(saved_crtc_);
  }
  if (egl_display_ != EGL_NO_DISPLAY) {
    eglMakeCurrent(egl_display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (egl_surface_ != EGL_NO_SURFACE) eglDestroySurface(egl_display_, egl_surface_);
    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(egl_display_, context_);
    eglTerminate(egl_display_);
  }
  if (gbm_surface_) {
    if (shown_bo_) gbm_surface_release_buffer(gbm_surface_, shown_bo_);
    if (queued_bo_) gbm_surface_release_buffer(gbm_surface_, queued_bo_);
    gbm_surface_destroy(gbm_surface_);
  }
  if (gbm_) gbm_device_destroy(gbm_);
  if (fd_ >= 0 && ::close(fd_) != 0)
    BERANN_LOG_WARN("close(%s): %s", path_.c_str(), std::strerror(errno));
}

Result<std::uint32_t> GbmKmsDisplay::framebuffer_of(gbm_bo* bo) {
  if (void* fb = gbm_bo_get_user_data(bo))
    return std::uint32_t(reinterpret_cast<std::uintptr_t>(fb));
  std::uint32_t fb = 0;
  if (drmModeAddFB(fd_, gbm_bo_get_width(bo), gbm_bo_get_height(bo), 24, 32, gbm_bo_get_stride(bo),
                   gbm_bo_get_handle(bo).u32, &fb) != 0)
    return drm_fail("drmModeAddFB", path_, errno);
  // The framebuffer goes with the buffer: removed when GBM destroys it.
  gbm_bo_set_user_data(bo, reinterpret_cast<void*>(std::uintptr_t(fb)), [](gbm_bo* b, void* data) {
    const int drm_fd = gbm_device_get_fd(gbm_bo_get_device(b));
    drmModeRmFB(drm_fd, std::uint32_t(reinterpret_cast<std::uintptr_t>(data)));
  });
  return fb;
}

Status GbmKmsDisplay::present() {
  if (flip_pending_) {  // the host did not wait: the flip before must land first
    auto done = wait_for_frame(1.0);
    if (!done) return done.error();
    if (!*done) return Error{"drmModePageFlip(" + path_ + "): no vblank event in 1 s"};
  }
  if (!eglSwapBuffers(egl_display_, egl_surface_)) return Error{egl_fail("eglSwapBuffers")};
  gbm_bo* bo = gbm_surface_lock_front_buffer(gbm_surface_);
  if (!bo) return drm_fail("gbm_surface_lock_front_buffer", path_, errno ? errno : ENOMEM);
  auto fb = framebuffer_of(bo);
  if (!fb) {
    gbm_surface_release_buffer(gbm_surface_, bo);
    return fb.error();
  }
  // The first frame sets the mode; the next ones flip on vblank.
  const bool first = !mode_set_;
  const int rc = first ? drmModeSetCrtc(fd_, crtc_id_, *fb, 0, 0, &connector_id_, 1, &mode_)
                       : drmModePageFlip(fd_, crtc_id_, *fb, DRM_MODE_PAGE_FLIP_EVENT, this);
  if (rc != 0) {
    const int e = errno;
    gbm_surface_release_buffer(gbm_surface_, bo);
    return drm_fail(first ? "drmModeSetCrtc" : "drmModePageFlip", path_, e);
  }
  if (first) {
    mode_set_ = true;
    shown_bo_ = bo;
  } else {
    queued_bo_ = bo;
    flip_pending_ = true;
  }
  ++counts_.presents;
  return ok_status();
}

Result<bool> GbmKmsDisplay::wait_for_frame(double timeout_s) {
  if (!flip_pending_) return true;
  ++counts_.flip_waits;
  drmEventContext events{};
  events.version = 2;
  events.page_flip_handler = &GbmKmsDisplay::on_flip;
  const double until = steady_now_s() + timeout_s;
  while (flip_pending_) {
    const double left_s = until - steady_now_s();
    if (left_s <= 0.0) return false;
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, std::max(1, int(std::ceil(left_s * 1000.0))));
    if (ready < 0 && errno != EINTR) return drm_fail("poll", path_, errno);
    if (ready > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)))
      return drm_fail("poll", path_, ENODEV);
    if (ready > 0 && drmHandleEvent(fd_, &events) != 0)
      return drm_fail("drmHandleEvent", path_, errno);
  }
  return true;
}

}  // namespace

Result<std::unique_ptr<KmsDisplay>> KmsDisplay::open(const KmsOptions& options) {
  return GbmKmsDisplay::open(options);
}

}  // namespace berann
