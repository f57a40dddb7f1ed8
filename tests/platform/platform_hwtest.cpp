// Hardware tests: a vcan0 interface and a GPIO chip. They skip with a message unless
// BERANN_REQUIRE_HW=1, which turns a missing device into a failure.
//   sudo modprobe vcan && sudo ip link add dev vcan0 type vcan && sudo ip link set up vcan0
#include <linux/can.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <cstring>

#include "can/socketcan_source.hpp"
#include "gpio/gpio_inputs.hpp"

namespace berann {
namespace {

bool hw_required() {
  const char* v = std::getenv("BERANN_REQUIRE_HW");
  return v != nullptr && std::string(v) == "1";
}

#define BERANN_REQUIRE_HW_OR_SKIP(ok, what)                                     \
  if (!(ok)) {                                                                  \
    if (hw_required()) FAIL() << what << " (BERANN_REQUIRE_HW=1)";              \
    GTEST_SKIP() << what << "; set BERANN_REQUIRE_HW=1 to make this a failure"; \
  }

TEST(HwSocketCan, Vcan0LoopbackWithFilter) {
  SocketCanOptions o;
  o.filters = {{0x1A0, 0x7FF, false}};
  Result<std::unique_ptr<SocketCanSource>> rx = SocketCanSource::open("vcan0", o);
  BERANN_REQUIRE_HW_OR_SKIP(rx.ok(), "no vcan0: " + (rx.ok() ? std::string() : rx.error().message));
  const int tx = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(tx, 0);
  ifreq ifr{};
  std::strcpy(ifr.ifr_name, "vcan0");
  ASSERT_EQ(::ioctl(tx, SIOCGIFINDEX, &ifr), 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  ASSERT_EQ(::bind(tx, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  for (const canid_t id : {0x1A0u, 0x1B0u, 0x1A0u}) {
    can_frame f{};
    f.can_id = id;
    f.len = 2;
    ASSERT_EQ(::write(tx, &f, sizeof f), static_cast<ssize_t>(sizeof f));
  }
  ::close(tx);
  std::array<TimedCanFrame, 8> out{};
  std::size_t got = 0;
  for (int i = 0; i < 100 && got < 2; ++i) {
    Result<std::size_t> n = (*rx)->read_frames(std::span(out).subspan(got));
    ASSERT_TRUE(n.ok()) << n.error().message;
    got += *n;
    ::usleep(1000);
  }
  EXPECT_EQ(got, 2u);  // the filter let only 0x1A0 through
}

TEST(HwGpio, Gpiochip0Opens) {
  GpioConfig c;
  c.lines = {{GpioLine::view_button, 0, false}};
  Result<std::unique_ptr<GpioInputs>> g = GpioInputs::open(c);
  BERANN_REQUIRE_HW_OR_SKIP(g.ok(),
                            "no GPIO chip: " + (g.ok() ? std::string() : g.error().message));
  std::array<GpioEvent, 4> out{};
  EXPECT_TRUE((*g)->read_events(out).ok());
}

}  // namespace
}  // namespace berann
