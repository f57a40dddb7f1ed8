// The serial read path for real: a pty pair stands in for the GNSS receiver's tty.
#include "serial/serial_port.hpp"

#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <ostream>
#include <string>

#include <berann/input/nmea.hpp>
#include "support/pty.hpp"

namespace berann {
namespace {

using test::Pty;

TEST(SerialPort, SetsBaudAndRawModeAndReadsSentencesInPieces) {
  Pty pty;
  Result<std::unique_ptr<SerialPort>> port = SerialPort::open(pty.name, 38400);
  ASSERT_TRUE(port.ok()) << port.error().message;
  termios tio{};
  ASSERT_EQ(::tcgetattr((*port)->poll_fd(), &tio), 0);
  EXPECT_EQ(::cfgetispeed(&tio), static_cast<speed_t>(B38400));
  EXPECT_EQ(tio.c_lflag & ICANON, 0u);  // raw: bytes, not lines
  const std::string rmc =
      nmea_with_checksum("GPRMC,123519.00,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W,A");
  const std::string bytes = rmc + "\r\n" + rmc + "\r\n";
  NmeaSplitter splitter;
  NmeaCounts counts;
  std::array<char, 7> buf{};  // deliberately small reads
  std::size_t written = 0;
  for (int spins = 0; spins < 1000 && counts.parsed < 2; ++spins) {
    if (written < bytes.size()) {
      const std::size_t chunk = std::min<std::size_t>(11, bytes.size() - written);
      ASSERT_EQ(::write(pty.master, bytes.data() + written, chunk), static_cast<ssize_t>(chunk));
      written += chunk;
    }
    Result<std::size_t> n = (*port)->read_some(buf);
    ASSERT_TRUE(n.ok()) << n.error().message;
    splitter.feed(std::string_view(buf.data(), *n),
                  [&](std::string_view s) { counts.add(parse_nmea_sentence(s).verdict); });
    if (*n == 0) ::usleep(1000);
  }
  EXPECT_EQ(counts.parsed, 2u);
  EXPECT_EQ(counts.bad_checksum + counts.no_checksum, 0u);
}

TEST(SerialPort, NothingWaitingReadsZero) {
  Pty pty;
  Result<std::unique_ptr<SerialPort>> port = SerialPort::open(pty.name, 9600);
  ASSERT_TRUE(port.ok());
  std::array<char, 16> buf{};
  Result<std::size_t> n = (*port)->read_some(buf);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0u);
}

TEST(SerialPort, AHungUpDeviceIsAnErrorNamingIt) {
  Pty pty;
  Result<std::unique_ptr<SerialPort>> port = SerialPort::open(pty.name, 115200);
  ASSERT_TRUE(port.ok());
  ::close(pty.master);
  pty.master = -1;
  std::array<char, 16> buf{};
  Result<std::size_t> n = (*port)->read_some(buf);
  ASSERT_FALSE(n.ok());
  EXPECT_NE(n.error().message.find("read(" + pty.name + "): the device hung up"), std::string::npos)
      << n.error().message;
}

struct OpenCase {
  const char* device;
  int baud;
  const char* message_part;
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const OpenCase& c, std::ostream* os) {
  *os << c.device << " at " << c.baud;
}

class SerialPortOpen : public ::testing::TestWithParam<OpenCase> {};

TEST_P(SerialPortOpen, ErrorsNameTheCallAndDevice) {
  Result<std::unique_ptr<SerialPort>> port = SerialPort::open(GetParam().device, GetParam().baud);
  ASSERT_FALSE(port.ok());
  EXPECT_NE(port.error().message.find(GetParam().message_part), std::string::npos)
      << port.error().message;
}

INSTANTIATE_TEST_SUITE_P(Cases, SerialPortOpen,
                         ::testing::Values(OpenCase{"/dev/nonexistent-gnss", 9600,
                                                    "open(/dev/nonexistent-gnss): No such file"},
                                           OpenCase{"/dev/null", 12345,
                                                    "baud 12345: expected 4800"},
                                           OpenCase{"/dev/null", 9600, "tcgetattr(/dev/null)"}));

}  // namespace
}  // namespace berann
