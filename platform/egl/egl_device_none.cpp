// Chosen by CMake when BERANN_WITH_EGL=OFF: the same interface, always failing cleanly.
#include "egl/egl_device.hpp"
#include "egl/egl_fault_seam.hpp"

namespace berann {

Result<std::unique_ptr<GpuDevice>> create_egl_device(const EglOptions&) {
  return Error{"create_egl_device: this build has no EGL (configured with BERANN_WITH_EGL=OFF)"};
}

Result<std::unique_ptr<GpuDevice>> create_egl_device_with_faults(const EglOptions& options,
                                                                 const EglFaults&) {
  return create_egl_device(options);
}

std::string egl_error_name(int code) {
  return "EGL error " + std::to_string(code);
}

}  // namespace berann
