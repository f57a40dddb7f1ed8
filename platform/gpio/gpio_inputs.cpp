#include <gpiod.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "core/log.hpp"
#include "gpio/gpio_inputs.hpp"

namespace berann {

namespace {
double steady_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

struct GpioInputs::Impl {
  gpiod_chip* chip = nullptr;
  std::vector<std::pair<gpiod_line*, unsigned>> lines;
  GpioEdgeMapper mapper;
  explicit Impl(const GpioConfig& c) : mapper(c) {}
  ~Impl() {
    for (auto& [line, offset] : lines) gpiod_line_release(line);
    if (chip != nullptr) gpiod_chip_close(chip);
  }
};

GpioInputs::GpioInputs(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GpioInputs::~GpioInputs() = default;

Result<std::unique_ptr<GpioInputs>> GpioInputs::open(const GpioConfig& config) {
  auto impl = std::make_unique<Impl>(config);
  impl->chip = gpiod_chip_open_lookup(config.chip.c_str());
  if (impl->chip == nullptr)
    return Error{"gpiod_chip_open_lookup(" + config.chip + "): " + std::strerror(errno)};
  for (const GpioLineConfig& l : config.lines) {
    gpiod_line* line = gpiod_chip_get_line(impl->chip, l.offset);
    if (line == nullptr)
      return Error{"gpiod_chip_get_line(" + config.chip + ", " + std::to_string(l.offset) +
                   "): " + std::strerror(errno)};
    const int flags = l.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
    if (gpiod_line_request_both_edges_events_flags(line, "berann", flags) != 0)
      return Error{"gpiod_line_request_both_edges_events(" + config.chip + ":" +
                   std::to_string(l.offset) + ", " + to_string(l.role) + "): " + std::strerror(errno)};
    impl->lines.emplace_back(line, l.offset);
    // The current level is the first edge, so the state is known before anything changes.
    const int v = gpiod_line_get_value(line);
    if (v >= 0) impl->mapper.edge(l.offset, -1e9, v == 1);
  }
  return std::unique_ptr<GpioInputs>(new GpioInputs(std::move(impl)));
}

Result<std::size_t> GpioInputs::read_events(std::span<GpioEvent> out) {
  const timespec zero{0, 0};
  for (auto& [line, offset] : impl_->lines) {
    while (true) {
      const int ready = gpiod_line_event_wait(line, &zero);
      if (ready < 0) return Error{std::string("gpiod_line_event_wait: ") + std::strerror(errno)};
      if (ready == 0) break;
      gpiod_line_event ev{};
      if (gpiod_line_event_read(line, &ev) != 0)
        return Error{std::string("gpiod_line_event_read: ") + std::strerror(errno)};
      impl_->mapper.edge(offset, steady_now_s(), ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE);
    }
  }
  return impl_->mapper.poll(steady_now_s(), out);
}

}  // namespace berann
