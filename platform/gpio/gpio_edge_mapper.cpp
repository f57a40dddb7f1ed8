#include "gpio/gpio_inputs.hpp"

namespace berann {

double gpio_edge_time_s(double event_s, double now_s) {
  // On the same clock an edge is a little in the past; anything else is another clock.
  constexpr double kMaxAge_s = 60.0;
  if (event_s <= now_s + 1e-3 && event_s >= now_s - kMaxAge_s) return event_s;
  return now_s;
}

GpioEdgeMapper::GpioEdgeMapper(const GpioConfig& config) {
  for (const GpioLineConfig& l : config.lines) lines_.push_back({l, Debouncer(config.debounce_s)});
}

void GpioEdgeMapper::edge(unsigned offset, double t_s, bool active) {
  for (Line& l : lines_)
    if (l.config.offset == offset) l.debouncer.raw(t_s, active);
}

std::size_t GpioEdgeMapper::poll(double now_s, std::span<GpioEvent> out) {
  std::size_t n = 0;
  for (Line& l : lines_) {
    bool level = false;
    if (n < out.size() && l.debouncer.poll(now_s, level)) out[n++] = {now_s, l.config.role, level};
  }
  return n;
}

}  // namespace berann
