// SerialPort: a ByteStream on a tty (a GNSS receiver): raw mode, the chosen baud rate,
// non-blocking reads. Errors name the call and the device ("open(/dev/ttyUSB0): No such
// file or directory"). It does not parse NMEA (the runtime's NmeaSplitter does).
#pragma once

#include <memory>
#include <string>

#include <berann/core/result.hpp>
#include <berann/pose/input_sources.hpp>

namespace berann {

class SerialPort final : public ByteStream {
 public:
  // baud: 4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800 or 921600.
  static Result<std::unique_ptr<SerialPort>> open(const std::string& device, int baud);
  ~SerialPort() override;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  Result<std::size_t> read_some(std::span<char> out) override;
  int poll_fd() const override { return fd_; }
  const std::string& device() const { return device_; }

 private:
  SerialPort(int fd, std::string device) : fd_(fd), device_(std::move(device)) {}
  int fd_;
  std::string device_;
};

}  // namespace berann
