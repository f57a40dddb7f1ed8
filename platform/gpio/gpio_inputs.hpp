// GpioInputs: a GpioEventSource on libgpiod v1.6 line events — up to three lines of one chip
// mapped to day/night, reverse gear and the view button, each debounced. Built with
// BERANN_WITH_GPIOD=ON; with it OFF the same class exists and open() says it was built
// without GPIO (gpio_inputs_none.cpp), so callers never need an #ifdef. GpioEdgeMapper is the
// platform-free part (edge -> debounced event), shared by both and tested without a chip.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/pose/input_sources.hpp>

namespace berann {

struct GpioLineConfig {
  GpioLine role = GpioLine::day_night;
  unsigned offset = 0;      // line number on the chip
  bool active_low = false;  // true: a low level means night / reverse / pressed
};

struct GpioConfig {
  std::string chip = "gpiochip0";  // name, path or number, as gpiod_chip_open_lookup takes
  std::vector<GpioLineConfig> lines;
  double debounce_s = 0.03;
};

// Turns raw edges of the configured lines into debounced role events.
class GpioEdgeMapper {
 public:
  explicit GpioEdgeMapper(const GpioConfig& config);
  // A raw edge (already active-low corrected: true = active) on the line at `offset`.
  void edge(unsigned offset, double t_s, bool active);
  // Appends settled events at now_s to out (up to out.size()); returns how many.
  std::size_t poll(double now_s, std::span<GpioEvent> out);

 private:
  struct Line {
    GpioLineConfig config;
    Debouncer debouncer;
  };
  std::vector<Line> lines_;
};

// The time of a line event on the steady clock: the kernel's edge timestamp (event_s, its
// CLOCK_MONOTONIC since Linux 5.7) when it is on that clock, else now_s (older kernels stamp
// with CLOCK_REALTIME, which cannot be compared with the debouncer's clock).
double gpio_edge_time_s(double event_s, double now_s);

class GpioInputs final : public GpioEventSource {
 public:
  // "gpiod_chip_open_lookup(gpiochip9): No such file or directory"-style errors.
  static Result<std::unique_ptr<GpioInputs>> open(const GpioConfig& config);
  ~GpioInputs() override;
  GpioInputs(const GpioInputs&) = delete;
  GpioInputs& operator=(const GpioInputs&) = delete;

  Result<std::size_t> read_events(std::span<GpioEvent> out) override;
  // An epoll descriptor that is readable while any line has an edge waiting. A debounced
  // event settles debounce_s after its edge: after an edge, poll again with that timeout.
  int poll_fd() const override;

 private:
  struct Impl;
  explicit GpioInputs(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace berann
