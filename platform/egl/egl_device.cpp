#include "egl/egl_device.hpp"
#include "egl/egl_config.hpp"
#include "egl/egl_fault_seam.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>

#include <cstring>

#include <berann/core/log.hpp>

namespace berann {

std::string egl_error_name(int code) {
  switch (code) {
#define BERANN_EGL_ERR(e) \
  case e:                 \
    return #e;
    BERANN_EGL_ERR(EGL_SUCCESS)
    BERANN_EGL_ERR(EGL_NOT_INITIALIZED)
    BERANN_EGL_ERR(EGL_BAD_ACCESS)
    BERANN_EGL_ERR(EGL_BAD_ALLOC)
    BERANN_EGL_ERR(EGL_BAD_ATTRIBUTE)
    BERANN_EGL_ERR(EGL_BAD_CONTEXT)
    BERANN_EGL_ERR(EGL_BAD_CONFIG)
    BERANN_EGL_ERR(EGL_BAD_CURRENT_SURFACE)
    BERANN_EGL_ERR(EGL_BAD_DISPLAY)
    BERANN_EGL_ERR(EGL_BAD_SURFACE)
    BERANN_EGL_ERR(EGL_BAD_MATCH)
    BERANN_EGL_ERR(EGL_BAD_PARAMETER)
    BERANN_EGL_ERR(EGL_BAD_NATIVE_PIXMAP)
    BERANN_EGL_ERR(EGL_BAD_NATIVE_WINDOW)
    BERANN_EGL_ERR(EGL_CONTEXT_LOST)
#undef BERANN_EGL_ERR
    default:
      return "EGL error 0x" + [code] {
        char buf[16];
        std::snprintf(buf, sizeof buf, "%04X", static_cast<unsigned>(code));
        return std::string(buf);
      }();
  }
}

namespace {

class EglDevice final : public GpuDevice {
 public:
  EglDevice(EGLDisplay display, EGLContext context, EGLSurface surface, int w, int h)
      : display_(display), context_(context), surface_(surface), width_(w), height_(h) {}
  ~EglDevice() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (surface_ != EGL_NO_SURFACE && !eglDestroySurface(display_, surface_))
      BERANN_LOG_WARN("eglDestroySurface: %s", egl_error_name(eglGetError()).c_str());
    if (!eglDestroyContext(display_, context_))
      BERANN_LOG_WARN("eglDestroyContext: %s", egl_error_name(eglGetError()).c_str());
    eglTerminate(display_);
  }

  Status make_current() override {
    if (!eglMakeCurrent(display_, surface_, surface_, context_))
      return Error{"eglMakeCurrent: " + egl_error_name(eglGetError())};
    return ok_status();
  }
  glm::ivec2 surface_size() const override { return {width_, height_}; }
  Status present() override {
    if (surface_ == EGL_NO_SURFACE) return ok_status();
    if (!eglSwapBuffers(display_, surface_))
      return Error{"eglSwapBuffers: " + egl_error_name(eglGetError())};
    return ok_status();
  }
  std::string description() const override {
    const char* vendor = eglQueryString(display_, EGL_VENDOR);
    const char* version = eglQueryString(display_, EGL_VERSION);
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return std::string("EGL ") + (version ? version : "?") + " (" + (vendor ? vendor : "?") +
           "), " + (renderer ? renderer : "no GL context current");
  }

 private:
  EGLDisplay display_;
  EGLContext context_;
  EGLSurface surface_;
  int width_;
  int height_;
};

// Runs an EGL call's result check; the test seam forces a failure by call name.
struct EglCalls {
  const EglFaults& faults;
  bool forced(const char* call) const { return faults.fail_call == call; }
  Error fail(const char* call, EGLint code) const {
    return Error{std::string(call) + ": " + egl_error_name(code)};
  }
  Error fail_now(const char* call) const {
    return fail(call, forced(call) ? EGL_BAD_MATCH : eglGetError());
  }
};

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

}  // namespace

Result<std::unique_ptr<GpuDevice>> create_egl_device(const EglOptions& options) {
  return create_egl_device_with_faults(options, EglFaults{});
}

Result<std::unique_ptr<GpuDevice>> create_egl_device_with_faults(const EglOptions& options,
                                                                 const EglFaults& faults) {
  EglCalls egl{faults};
  // Mesa's surfaceless platform serves both kinds (pbuffers need no window system); other
  // EGLs get the default display for pbuffers.
  EGLDisplay display = EGL_NO_DISPLAY;
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const bool has_surfaceless = has_extension(client_ext, "EGL_MESA_platform_surfaceless") &&
                               has_extension(client_ext, "EGL_EXT_platform_base");
  if (options.kind == EglSurfaceKind::surfaceless && !has_surfaceless)
    return Error{
        "eglQueryString: EGL_MESA_platform_surfaceless is not offered by this EGL "
        "(install Mesa's libegl-mesa0 or use a pbuffer)"};
  if (has_surfaceless) {
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_platform_display) return Error{"eglGetProcAddress(eglGetPlatformDisplayEXT): null"};
    display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  } else {
    display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  }
  if (display == EGL_NO_DISPLAY || egl.forced("eglGetPlatformDisplayEXT"))
    return egl.fail_now("eglGetPlatformDisplayEXT");

  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor) || egl.forced("eglInitialize"))
    return egl.fail_now("eglInitialize");

  // RAII for the failure paths below: terminate unless handed to the device.
  struct Terminate {
    EGLDisplay d;
    bool armed = true;
    ~Terminate() {
      if (armed) eglTerminate(d);
    }
  } terminate{display};

  if (!eglBindAPI(EGL_OPENGL_ES_API) || egl.forced("eglBindAPI")) return egl.fail_now("eglBindAPI");

  const bool pbuffer = options.kind == EglSurfaceKind::pbuffer;
  const auto config_attribs =
      gles3_config_attribs(pbuffer ? EGL_PBUFFER_BIT : 0, 8, pbuffer ? 24 : 0);
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (!eglChooseConfig(display, config_attribs.data(), &config, 1, &count) ||
      egl.forced("eglChooseConfig"))
    return egl.fail_now("eglChooseConfig");
  if (count == 0) return Error{"eglChooseConfig: no GLES 3 RGBA8 config on this display"};

  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0,
                                    EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (context == EGL_NO_CONTEXT || egl.forced("eglCreateContext")) {
    if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
    return egl.fail_now("eglCreateContext");
  }

  EGLSurface surface = EGL_NO_SURFACE;
  int width = 0, height = 0;
  if (pbuffer) {
    if (options.width <= 0 || options.height <= 0) {
      eglDestroyContext(display, context);
      return Error{"eglCreatePbufferSurface: size " + std::to_string(options.width) + "x" +
                   std::to_string(options.height) + " must be positive"};
    }
    const EGLint surface_attribs[] = {EGL_WIDTH, options.width, EGL_HEIGHT, options.height,
                                      EGL_NONE};
    surface = eglCreatePbufferSurface(display, config, surface_attribs);
    if (surface == EGL_NO_SURFACE || egl.forced("eglCreatePbufferSurface")) {
      Error e = egl.fail_now("eglCreatePbufferSurface");
      eglDestroyContext(display, context);
      return e;
    }
    width = options.width;
    height = options.height;
  }
  terminate.armed = false;
  auto device = std::make_unique<EglDevice>(display, context, surface, width, height);
  if (Status s = device->make_current(); !s.ok()) return s.error();
  BERANN_LOG_DEBUG("EGL %d.%d initialised", major, minor);
  return std::unique_ptr<GpuDevice>(std::move(device));
}

}  // namespace berann
