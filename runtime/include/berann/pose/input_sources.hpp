/// @file
/// The small interfaces through which live inputs reach the core: a byte stream (a GNSS
/// serial port), a CAN frame source (SocketCAN) and GPIO edge events (day/night sensor,
/// reverse gear, view button). platform/ implements them on file descriptors; tests and the
/// replay implement them on memory. Nothing here knows a file descriptor type or a kernel header.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include <berann/core/result.hpp>
#include <berann/input/can_frame.hpp>

namespace berann {

/// The clock live sources stamp their inputs with: monotonic seconds (std::steady_clock).
double steady_now_s();
/// The error of a failed system call, named and decoded: "bind(can0): No such device". Reads
/// errno, so call it right after the failing call.
Error sys_error(const std::string& call);

/// Non-blocking bytes: read_some returns 0 when nothing is waiting, an error when the stream
/// is gone (the message names the device and the call).
class ByteStream {
 public:
  virtual ~ByteStream() = default;
  virtual Result<std::size_t> read_some(std::span<char> out) = 0;
  virtual int poll_fd() const { return -1; }  // for poll(); -1 when not fd-backed
};

struct TimedCanFrame {
  double t_s = 0.0;  ///< receive time on the caller's clock
  CanFrame frame;
};

struct CanSourceCounts {
  std::uint64_t frames = 0;
  std::uint64_t fd_frames = 0;
  std::uint64_t error_frames = 0;  ///< counted, not handed on
  std::uint64_t short_reads = 0;   ///< reads that were not a whole frame
};

class CanFrameSource {
 public:
  virtual ~CanFrameSource() = default;
  /// Fills up to out.size() frames without blocking; returns how many.
  virtual Result<std::size_t> read_frames(std::span<TimedCanFrame> out) = 0;
  virtual const CanSourceCounts& counts() const = 0;
  virtual int poll_fd() const { return -1; }
};

enum class GpioLine : std::uint8_t { day_night, reverse, view_button };
constexpr std::size_t kGpioLineCount = 3;
const char* to_string(GpioLine l);

struct GpioEvent {
  double t_s = 0.0;
  GpioLine line = GpioLine::day_night;
  bool active = false;  ///< night / reverse engaged / button pressed
};

class GpioEventSource {
 public:
  virtual ~GpioEventSource() = default;
  /// Debounced edges since the last call, without blocking.
  virtual Result<std::size_t> read_events(std::span<GpioEvent> out) = 0;
  virtual int poll_fd() const { return -1; }
};

/// Keeps edges that last at least `hold_s`: an edge is reported once the line has stayed at
/// its new level for hold_s (checked on each sample or poll). Platform-free so both the gpiod
/// adapter and tests use it.
class Debouncer {
 public:
  explicit Debouncer(double hold_s = 0.03) : hold_s_(hold_s) {}
  /// A raw edge at t_s. Returns nothing; poll() reports settled edges.
  void raw(double t_s, bool level);
  /// Returns true and sets `level` when a settled change is due at `now_s`.
  bool poll(double now_s, bool& level);
  bool level() const { return stable_; }

 private:
  double hold_s_;
  bool stable_ = false;
  bool pending_ = false;
  bool pending_level_ = false;
  double pending_since_s_ = 0.0;
};

}  // namespace berann
