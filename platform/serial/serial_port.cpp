#include "serial/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <berann/core/log.hpp>

namespace berann {

namespace {

bool baud_constant(int baud, speed_t& out) {
  static constexpr std::pair<int, speed_t> kRates[] = {
      {4800, B4800},     {9600, B9600},     {19200, B19200},   {38400, B38400},  {57600, B57600},
      {115200, B115200}, {230400, B230400}, {460800, B460800}, {921600, B921600}};
  for (const auto& [b, c] : kRates)
    if (b == baud) {
      out = c;
      return true;
    }
  return false;
}

}  // namespace

Result<std::unique_ptr<SerialPort>> SerialPort::open(const std::string& device, int baud) {
  speed_t speed = B0;
  if (!baud_constant(baud, speed))
    return Error{"serial " + device + ": baud " + std::to_string(baud) +
                 ": expected 4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800 or 921600"};
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return sys_error("open(" + device + ")");
  std::unique_ptr<SerialPort> port(new SerialPort(fd, device));
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return sys_error("tcgetattr(" + device + ")");
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0)
    return sys_error("cfsetspeed(" + device + ", " + std::to_string(baud) + ")");
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) return sys_error("tcsetattr(" + device + ")");
  return port;
}

SerialPort::~SerialPort() {
  if (fd_ >= 0 && ::close(fd_) != 0)
    BERANN_LOG_WARN("close(%s): %s", device_.c_str(), std::strerror(errno));
}

Result<std::size_t> SerialPort::read_some(std::span<char> out) {
  while (true) {
    const ssize_t got = ::read(fd_, out.data(), out.size());
    if (got > 0) return static_cast<std::size_t>(got);
    if (got == 0) {
      // With VMIN = VTIME = 0 a tty answers 0 when nothing is waiting, and also once the
      // other end hung up: poll() tells the two apart.
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) > 0 && (p.revents & POLLHUP) != 0)
        return Error{"read(" + device_ + "): the device hung up"};
      return std::size_t{0};
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK) return std::size_t{0};
    if (errno != EINTR) return sys_error("read(" + device_ + ")");
  }
}

}  // namespace berann
