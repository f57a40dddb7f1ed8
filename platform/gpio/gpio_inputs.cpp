#include <gpiod.h>
#include <sys/epoll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <berann/core/log.hpp>
#include "gpio/gpio_inputs.hpp"

namespace berann {

struct GpioInputs::Impl {
  gpiod_chip* chip = nullptr;
  std::vector<std::pair<gpiod_line*, unsigned>> lines;
  GpioEdgeMapper mapper;
  int epoll_fd = -1;
  explicit Impl(const GpioConfig& c) : mapper(c) {}
  ~Impl() {
    if (epoll_fd >= 0 && ::close(epoll_fd) != 0)
      BERANN_LOG_WARN("close(epoll): %s", std::strerror(errno));
    for (auto& [line, offset] : lines) gpiod_line_release(line);
    if (chip != nullptr) gpiod_chip_close(chip);
  }
};

GpioInputs::GpioInputs(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GpioInputs::~GpioInputs() = default;

Result<std::unique_ptr<GpioInputs>> GpioInputs::open(const GpioConfig& config) {
  auto impl = std::make_unique<Impl>(config);
  impl->epoll_fd = ::epoll_create1(EPOLL_CLOEXEC);
  if (impl->epoll_fd < 0) return sys_error("epoll_create1");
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
                   std::to_string(l.offset) + ", " + to_string(l.role) +
                   "): " + std::strerror(errno)};
    impl->lines.emplace_back(line, l.offset);
    epoll_event watch{};
    watch.events = EPOLLIN;
    watch.data.u32 = l.offset;
    if (::epoll_ctl(impl->epoll_fd, EPOLL_CTL_ADD, gpiod_line_event_get_fd(line), &watch) != 0)
      return sys_error("epoll_ctl(" + config.chip + ":" + std::to_string(l.offset) + ")");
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
      // Debounce on when the edge happened, not on when we got round to reading it.
      const double event_s =
          static_cast<double>(ev.ts.tv_sec) + 1e-9 * static_cast<double>(ev.ts.tv_nsec);
      impl_->mapper.edge(offset, gpio_edge_time_s(event_s, steady_now_s()),
                         ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE);
    }
  }
  return impl_->mapper.poll(steady_now_s(), out);
}

int GpioInputs::poll_fd() const {
  return impl_->epoll_fd;
}

}  // namespace berann
