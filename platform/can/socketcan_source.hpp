// SocketCanSource: a CanFrameSource on a SocketCAN raw socket. Binds by interface name,
// installs id/mask filters, accepts classic and CAN FD frames (CAN_RAW_FD_FRAMES), reads
// without blocking, and counts error frames instead of handing them on. It does not decode
// signals (the runtime's VehicleCodec does). adopt() wraps an already open descriptor that
// delivers struct can_frame / canfd_frame records — how the tests feed it over a socketpair.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/pose/input_sources.hpp>

namespace berann {

struct CanIdFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;  // 0 passes everything
  bool extended = false;
};

struct SocketCanOptions {
  std::vector<CanIdFilter> filters;  // empty: every frame
  bool fd_frames = true;             // also receive CAN FD frames
  bool error_frames = true;          // receive (and count) error frames
  std::function<double()> clock;     // receive time; default: steady clock seconds
};

class SocketCanSource final : public CanFrameSource {
 public:
  // "bind(can0): No such device"-style errors name the call and the interface.
  static Result<std::unique_ptr<SocketCanSource>> open(const std::string& interface,
                                                       const SocketCanOptions& options = {});
  // Takes ownership of fd (closed on destruction). The fd must be non-blocking.
  static std::unique_ptr<SocketCanSource> adopt(int fd, std::string name,
                                                const SocketCanOptions& options = {});
  ~SocketCanSource() override;
  SocketCanSource(const SocketCanSource&) = delete;
  SocketCanSource& operator=(const SocketCanSource&) = delete;

  Result<std::size_t> read_frames(std::span<TimedCanFrame> out) override;
  const CanSourceCounts& counts() const override { return counts_; }
  int poll_fd() const override { return fd_; }

 private:
  SocketCanSource(int fd, std::string name, std::function<double()> clock);
  int fd_;
  std::string name_;
  std::function<double()> clock_;
  CanSourceCounts counts_;
};

}  // namespace berann
