// The SocketCAN read path for real: a SOCK_SEQPACKET socketpair carries struct can_frame and
// struct canfd_frame records exactly as a CAN_RAW socket delivers them.
#include "can/socketcan_source.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cstring>

namespace berann {
namespace {

struct Pair {
  int writer = -1;
  std::unique_ptr<SocketCanSource> source;
  Pair() {
    int fds[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, fds), 0);
    writer = fds[1];
    SocketCanOptions o;
    o.clock = [] { return 42.0; };
    source = SocketCanSource::adopt(fds[0], "socketpair", o);
  }
  ~Pair() { ::close(writer); }
  template <typename Frame>
  void send(const Frame& f, std::size_t size = sizeof(Frame)) {
    ASSERT_EQ(::write(writer, &f, size), static_cast<ssize_t>(size));
  }
};

TEST(SocketCan, ReadsClassicFdAndExtendedFramesAndCountsErrorFrames) {
  Pair p;
  can_frame classic{};
  classic.can_id = 0x1A0;
  classic.len = 3;
  classic.data[0] = 0xDE;
  classic.data[2] = 0xEF;
  p.send(classic);
  canfd_frame fd{};
  fd.can_id = 0x12345678 | CAN_EFF_FLAG;
  fd.len = 12;
  fd.flags = CANFD_BRS;
  fd.data[11] = 0x77;
  p.send(fd);
  can_frame err{};
  err.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  err.len = 8;
  p.send(err);
  p.send(classic, 5);  // a record that is not a whole frame
  std::array<TimedCanFrame, 8> out{};
  Result<std::size_t> n = p.source->read_frames(out);
  ASSERT_TRUE(n.ok()) << n.error().message;
  ASSERT_EQ(*n, 2u);
  EXPECT_EQ(out[0].frame.id, 0x1A0u);
  EXPECT_FALSE(out[0].frame.extended);
  EXPECT_EQ(out[0].frame.len, 3);
  EXPECT_EQ(out[0].frame.data[2], 0xEF);
  EXPECT_DOUBLE_EQ(out[0].t_s, 42.0);
  EXPECT_TRUE(out[1].frame.fd);
  EXPECT_TRUE(out[1].frame.extended);
  EXPECT_EQ(out[1].frame.id, 0x12345678u);
  EXPECT_EQ(out[1].frame.len, 12);
  EXPECT_EQ(out[1].frame.data[11], 0x77);
  EXPECT_EQ(out[1].frame.fd_flags, CANFD_BRS);
  const CanSourceCounts& c = p.source->counts();
  EXPECT_EQ(c.frames, 2u);
  EXPECT_EQ(c.fd_frames, 1u);
  EXPECT_EQ(c.error_frames, 1u);
  EXPECT_EQ(c.short_reads, 1u);
  // Nothing waiting: returns 0 without blocking.
  n = p.source->read_frames(out);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0u);
}

TEST(SocketCan, StopsAtTheBufferSizeAndKeepsTheRest) {
  Pair p;
  for (int i = 0; i < 5; ++i) {
    can_frame f{};
    f.can_id = static_cast<canid_t>(0x100 + i);
    p.send(f);
  }
  std::array<TimedCanFrame, 3> out{};
  ASSERT_EQ(*p.source->read_frames(out), 3u);
  ASSERT_EQ(*p.source->read_frames(out), 2u);
  EXPECT_EQ(out[1].frame.id, 0x104u);
}

TEST(SocketCan, AClosedPeerIsAnErrorNamingTheSource) {
  Pair p;
  ::close(p.writer);
  p.writer = ::open("/dev/null", O_RDONLY);
  std::array<TimedCanFrame, 1> out{};
  Result<std::size_t> n = p.source->read_frames(out);
  ASSERT_FALSE(n.ok());
  EXPECT_NE(n.error().message.find("read(socketpair)"), std::string::npos) << n.error().message;
}

TEST(SocketCan, OpenNamesTheInterfaceOnFailure) {
  Result<std::unique_ptr<SocketCanSource>> s = SocketCanSource::open("nosuchcan9");
  ASSERT_FALSE(s.ok());
  // socket() itself may be refused in a container; otherwise the ioctl names the interface.
  const std::string& m = s.error().message;
  EXPECT_TRUE(m.find("nosuchcan9") != std::string::npos ||
              m.find("socket(PF_CAN") != std::string::npos)
      << m;
  EXPECT_FALSE(SocketCanSource::open("a_name_longer_than_ifnamsiz").ok());
}

}  // namespace
}  // namespace berann
