#include "can/socketcan_source.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <berann/core/log.hpp>

namespace berann {

SocketCanSource::SocketCanSource(int fd, std::string name, std::function<double()> clock)
    : fd_(fd), name_(std::move(name)), clock_(clock ? std::move(clock) : steady_now_s) {}

SocketCanSource::~SocketCanSource() {
  if (fd_ >= 0 && ::close(fd_) != 0)
    BERANN_LOG_WARN("close(%s): %s", name_.c_str(), std::strerror(errno));
}

std::unique_ptr<SocketCanSource> SocketCanSource::adopt(int fd, std::string name,
                                                        const SocketCanOptions& options) {
  return std::unique_ptr<SocketCanSource>(new SocketCanSource(fd, std::move(name), options.clock));
}

Result<std::unique_ptr<SocketCanSource>> SocketCanSource::open(const std::string& interface,
                                                               const SocketCanOptions& options) {
  if (interface.empty() || interface.size() >= IFNAMSIZ)
    return Error{"SocketCAN: interface name '" + interface + "' must have 1.." +
                 std::to_string(IFNAMSIZ - 1) + " characters"};
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return sys_error("socket(PF_CAN, SOCK_RAW, CAN_RAW)");
  auto source = adopt(fd, interface, options);
  if (options.fd_frames) {
    const int on = 1;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0)
      BERANN_LOG_WARN("%s: CAN FD frames unavailable",
                      sys_error("setsockopt(CAN_RAW_FD_FRAMES)").message.c_str());
  }
  if (!options.filters.empty()) {
    std::vector<can_filter> f;
    for (const CanIdFilter& x : options.filters)
      f.push_back(
          {x.id | (x.extended ? CAN_EFF_FLAG : 0u), x.mask | (x.extended ? CAN_EFF_FLAG : 0u)});
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, f.data(),
                     static_cast<socklen_t>(f.size() * sizeof(can_filter))) != 0)
      return sys_error("setsockopt(" + interface + ", CAN_RAW_FILTER)");
  }
  if (options.error_frames) {
    const can_err_mask_t mask = CAN_ERR_MASK;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) != 0)
      return sys_error("setsockopt(" + interface + ", CAN_RAW_ERR_FILTER)");
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0)
    return sys_error("ioctl(SIOCGIFINDEX, " + interface + ")");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
    return sys_error("bind(" + interface + ")");
  return source;
}

Result<std::size_t> SocketCanSource::read_frames(std::span<TimedCanFrame> out) {
  std::size_t n = 0;
  while (n < out.size()) {
    canfd_frame raw{};
    const ssize_t got = ::read(fd_, &raw, sizeof raw);
    if (got < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno == EINTR) continue;
      return sys_error("read(" + name_ + ")");
    }
    if (got == 0) return Error{"read(" + name_ + "): end of stream"};
    const bool fd = got == static_cast<ssize_t>(CANFD_MTU);
    if (!fd && got != static_cast<ssize_t>(CAN_MTU)) {
      ++counts_.short_reads;
      continue;
    }
    if (raw.can_id & CAN_ERR_FLAG) {
      ++counts_.error_frames;
      continue;
    }
    TimedCanFrame& t = out[n++];
    t.t_s = clock_();
    CanFrame& f = t.frame;
    f = CanFrame{};
    f.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
    f.rtr = (raw.can_id & CAN_RTR_FLAG) != 0;
    f.id = raw.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    f.fd = fd;
    f.fd_flags = fd ? raw.flags : 0;
    f.len = std::min<std::uint8_t>(raw.len, fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN);
    std::memcpy(f.data.data(), raw.data, f.len);
    ++counts_.frames;
    if (fd) ++counts_.fd_frames;
  }
  return n;
}

}  // namespace berann
