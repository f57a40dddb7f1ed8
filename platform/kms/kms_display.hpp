// KmsDisplay: a GpuDevice on a bare DRM/KMS display, no compositor (an in-car screen driven
// from a console or a kiosk service). It opens a DRM device (/dev/dri/card*), takes the
// first connected connector and its preferred mode (choose_kms_output, a pure function),
// puts a GBM surface of that size under an EGL window surface (EGL_PLATFORM_GBM_KHR, a
// GLES 3.0 context) and shows each presented buffer with a page flip on vblank
// (drmModePageFlip; the flip's event is read by wait_for_frame, which paces the loop as the
// Wayland window's frame callbacks do). The renderer's frame is scaled into the mode's size.
// It needs DRM master (no compositor running on that device). Every failure is one line naming
// the call and the device ("drmModeGetResources(/dev/null): Inappropriate ioctl for device (not
// a KMS device)"). It does not handle VT switches, hotplug or input.
// Built without KMS (BERANN_WITH_KMS=OFF or no EGL), open() fails with one line saying so.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/render/gpu_device.hpp>

namespace berann {

struct KmsModeInfo {
  int width = 0;
  int height = 0;
  int refresh_hz = 0;
  bool preferred = false;  // DRM_MODE_TYPE_PREFERRED: the display's native mode
};

struct KmsConnectorInfo {
  std::uint32_t id = 0;
  std::string name;  // "HDMI-A-1", "eDP-1"
  bool connected = false;
  std::vector<KmsModeInfo> modes;  // in the kernel's order
};

struct KmsChoice {
  std::size_t connector = 0;  // index into the list
  std::size_t mode = 0;       // index into its modes
};

// The output to drive: the first connected connector that has a mode, and its preferred mode;
// without a preferred flag, the largest mode (then the highest refresh, then the first). An
// error naming every connector and its state where none is connected with a mode.
Result<KmsChoice> choose_kms_output(const std::vector<KmsConnectorInfo>& connectors);

// The DRM card nodes (card0, card1, ...; not the render nodes) in `dir`, by number. Empty when
// `dir` holds none or cannot be read.
std::vector<std::string> list_drm_cards(const std::string& dir = "/dev/dri");

struct KmsOptions {
  std::string device;  // empty: the first card of list_drm_cards() that opens as KMS
};

struct KmsCounts {
  std::uint64_t presents = 0;
  std::uint64_t flips = 0;       // page flips completed (their vblank events read)
  std::uint64_t flip_waits = 0;  // wait_for_frame calls that found the flip still pending
};

class KmsDisplay : public GpuDevice {
 public:
  static Result<std::unique_ptr<KmsDisplay>> open(const KmsOptions& options);
  // Returns once the last page flip has completed (true): the next frame may be drawn; false
  // when timeout_s passes first. An error when the device fails.
  virtual Result<bool> wait_for_frame(double timeout_s) = 0;
  virtual const KmsCounts& counts() const = 0;
  // "card0 HDMI-A-1 1920x1080@60"
  virtual std::string output_name() const = 0;
};

}  // namespace berann
