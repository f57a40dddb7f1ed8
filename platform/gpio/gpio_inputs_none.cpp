// The GPIO adapter when built with BERANN_WITH_GPIOD=OFF: it opens nothing and says why.
#include "gpio/gpio_inputs.hpp"

namespace berann {

struct GpioInputs::Impl {};

GpioInputs::GpioInputs(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GpioInputs::~GpioInputs() = default;

Result<std::unique_ptr<GpioInputs>> GpioInputs::open(const GpioConfig& config) {
  return Error{"GPIO " + config.chip + ": this build has no libgpiod (BERANN_WITH_GPIOD=OFF)"};
}

Result<std::size_t> GpioInputs::read_events(std::span<GpioEvent>) {
  return std::size_t{0};
}
int GpioInputs::poll_fd() const {
  return -1;
}

}  // namespace berann
