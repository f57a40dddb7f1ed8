// Test seam of the EGL adapter (tests only; production code calls create_egl_device): the
// same device creation with one named EGL call forced to fail as if the driver had returned
// EGL_BAD_MATCH, so every error path can be exercised on a working driver.
#pragma once

#include <memory>
#include <string>

#include "egl/egl_device.hpp"

namespace berann {

struct EglFaults {
  std::string fail_call;  // "eglInitialize", "eglCreateContext", ...; empty = none
};

Result<std::unique_ptr<GpuDevice>> create_egl_device_with_faults(const EglOptions& options,
                                                                 const EglFaults& faults);

}  // namespace berann
