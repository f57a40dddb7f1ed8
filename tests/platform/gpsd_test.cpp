// The gpsd client for real: a listening socket in the test plays gpsd (the watch request, the
// reports, a restart), then gpsfake (Debian gpsd + gpsd-clients) replays a slice of the
// shared u-blox ZED-F9P log through a real gpsd and the fixes must arrive in a PoseSession
// with the log's times and GST sigmas.
#include "gpsd/gpsd_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <berann/input/gpsd_json.hpp>
#include <berann/pose/input_pump.hpp>
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace berann {
namespace {

// A TCP listener on a free loopback port.
struct Listener {
  int fd = -1;
  int port = 0;
  Listener() {
    fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    EXPECT_EQ(::listen(fd, 4), 0);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
  }
  ~Listener() { ::close(fd); }
  // The next connection, or -1 after 5 s without one.
  int accept_one() const {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, 5000) == 1 ? ::accept4(fd, nullptr, nullptr, SOCK_CLOEXEC) : -1;
  }
};

// A port nothing listens on (bound then closed).
int free_port() {
  Listener l;
  return l.port;
}

std::string read_request(int conn) {
  std::array<char, 256> buf{};
  const ssize_t n = ::recv(conn, buf.data(), buf.size(), 0);
  return n > 0 ? std::string(buf.data(), std::size_t(n)) : std::string();
}

// Reads from the client for up to `seconds`, handing the bytes to `reader`, until `done`.
template <typename Done>
std::vector<GnssFix> pump_until(GpsdClient& client, GpsdReader& reader, double seconds,
                                Done&& done) {
  std::vector<GnssFix> fixes;
  std::array<char, 512> buf;
  const double until = steady_now_s() + seconds;
  while (steady_now_s() < until && !done()) {
    Result<std::size_t> n = client.read_some(buf);
    EXPECT_TRUE(n.ok());
    if (n.ok() && *n > 0)
      reader.add_bytes(steady_now_s(), std::string_view(buf.data(), *n),
                       [&](const GnssFix& f) { fixes.push_back(f); });
    else
      ::usleep(2000);
  }
  return fixes;
}

const std::string kTpv =
    R"({"class":"TPV","mode":3,"time":"2019-04-12T00:39:58.000Z","lat":-45.8,"lon":170.5,)"
    R"("epx":3.5,"epy":2.3})"
    "\n";

TEST(GpsdClient, SendsTheWatchReadsReportsAndReconnectsWhenGpsdRestarts) {
  Listener gpsd;
  auto client = GpsdClient::open("127.0.0.1:" + std::to_string(gpsd.port), 0.05);
  ASSERT_TRUE(client.ok()) << client.error().message;
  int conn = gpsd.accept_one();
  ASSERT_GE(conn, 0);
  EXPECT_EQ(read_request(conn), std::string(kGpsdWatch));
  ASSERT_EQ(::send(conn, kTpv.data(), kTpv.size(), MSG_NOSIGNAL), ssize_t(kTpv.size()));
  GpsdReader reader;
  auto fixes = pump_until(**client, reader, 5.0, [&] { return reader.counts().fixes >= 1; });
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_DOUBLE_EQ(fixes[0].sigma_lat_m, 2.3);

  ::close(conn);  // gpsd restarts: the client counts the loss, returns 0, reconnects
  pump_until(**client, reader, 5.0, [&] { return (*client)->counts().disconnects == 1; });
  EXPECT_EQ((*client)->counts().disconnects, 1u);
  EXPECT_FALSE((*client)->connected());
  EXPECT_EQ((*client)->last_error(), "gpsd closed the connection");
  reader.reset();
  // The client reconnects from read_some once retry_s has passed (a non-blocking connect,
  // which the listener's backlog completes).
  ::usleep(60000);
  std::array<char, 64> none;
  ASSERT_TRUE((*client)->read_some(none).ok());
  conn = gpsd.accept_one();
  ASSERT_GE(conn, 0);
  EXPECT_EQ(read_request(conn), std::string(kGpsdWatch));
  ASSERT_EQ(::send(conn, kTpv.data(), kTpv.size(), MSG_NOSIGNAL), ssize_t(kTpv.size()));
  fixes = pump_until(**client, reader, 5.0, [&] { return reader.counts().fixes >= 2; });
  EXPECT_EQ(fixes.size(), 1u);
  EXPECT_EQ((*client)->counts().connects, 2u);
  EXPECT_TRUE((*client)->connected());
  ::close(conn);
}

TEST(GpsdClient, NoGpsdIsOneClearErrorAndABadAddressNamesTheOption) {
  const std::string addr = "127.0.0.1:" + std::to_string(free_port());
  auto none = GpsdClient::open(addr);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().message, "connect(" + addr + "): Connection refused (is gpsd running?)");
  for (const char* bad : {"localhost:", "localhost:http", "host:99999", "[::1"}) {
    auto r = GpsdClient::open(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().message, std::string("--gpsd ") + bad +
                                     ": expected HOST:PORT, HOST or :PORT (gpsd's is 2947)");
  }
  auto unknown = GpsdClient::open("no-such-host.invalid:2947");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message.rfind("getaddrinfo(no-such-host.invalid:2947): ", 0), 0u)
      << unknown.error().message;
}

// gpsfake runs a real gpsd on a pty fed from a log file; the client reaches it on a port.
class Gpsfake {
 public:
  Gpsfake(const std::string& log, int port) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const std::string p = std::to_string(port);
      ::execlp("gpsfake", "gpsfake", "-1", "-q", "-c", "0.01", "-P", p.c_str(), log.c_str(),
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~Gpsfake() { stop(); }
  void stop() {
    if (pid_ <= 0) return;
    ::kill(-pid_, SIGKILL);  // gpsfake and the gpsd it started (its process group)
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

bool on_path(const char* program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    if (std::filesystem::exists(dirs.substr(start, end - start) + "/" + program)) return true;
    start = end + 1;
  }
  return false;
}

TEST(GpsdClient, FixesFromGpsfakeReachThePoseSessionWithTheLogsTimesAndSigmas) {
  BERANN_REQUIRE_DATA(log, "nmea/gpsd_ublox-zed-f9p-nmea.log");
  if (!on_path("gpsfake") || !std::filesystem::exists("/usr/sbin/gpsd"))
    GTEST_SKIP() << "gpsfake or gpsd not installed (Debian gpsd, gpsd-clients; tools/setup.sh)";
  // The first 10 epochs of the log (35 sentences each) in a temporary file: about 4 s of
  // gpsfake at 10 ms a sentence (faster, gpsd drops epochs).
  test::TempDir dir("gpsd_test");
  const std::string slice = dir.path("zed-f9p-first-epochs.log");
  {
    std::ifstream in(log);
    std::ofstream out(slice);
    std::string line;
    for (int i = 0; i < 12 + 35 * 10 && std::getline(in, line); ++i) out << line << '\n';
  }
  const int port = free_port();
  Gpsfake fake(slice, port);
  Result<std::unique_ptr<GpsdClient>> client = Error{"not tried"};
  for (int i = 0; i < 100 && !client.ok(); ++i) {  // gpsd starts within a second or two
    ::usleep(50000);
    client = GpsdClient::open("127.0.0.1:" + std::to_string(port), 0.2);
  }
  ASSERT_TRUE(client.ok()) << client.error().message;

  PoseSession session(PoseSessionConfig{}, std::nullopt, std::nullopt);
  GpsdReader reader;
  std::vector<GnssFix> fixes;
  std::array<char, 512> buf;
  auto timed_fixes = [&] {
    return std::count_if(fixes.begin(), fixes.end(),
                         [](const GnssFix& f) { return f.valid() && !std::isnan(f.utc_s); });
  };
  auto pump = [&](double seconds, auto&& done) {
    const double until = steady_now_s() + seconds;
    while (steady_now_s() < until && !done()) {
      const double now = steady_now_s();
      Result<std::size_t> n = (*client)->read_some(buf);
      ASSERT_TRUE(n.ok());
      if (*n == 0) {
        ::usleep(2000);
        continue;
      }
      reader.add_bytes(now, std::string_view(buf.data(), *n), [&](const GnssFix& f) {
        fixes.push_back(f);
        session.on_gnss_fix(f.received_s, f);
      });
    }
  };
  pump(15.0, [&] { return timed_fixes() >= 5; });
  // gpsd goes away: the client counts it and does not fail.
  fake.stop();
  pump(5.0, [&] { return (*client)->counts().disconnects > 0; });
  EXPECT_EQ((*client)->counts().disconnects, 1u);
  EXPECT_EQ(reader.counts().bad, 0u) << reader.last_problem();
  std::vector<const GnssFix*> timed;
  for (const GnssFix& f : fixes)
    if (f.valid() && !std::isnan(f.utc_s)) timed.push_back(&f);
  ASSERT_GE(timed.size(), 5u) << fixes.size() << " TPV reports";
  // The log's RMC times are 00:39:56, :57, ... on 2019-04-12: each fix has one of them, in
  // order (gpsd may merge an epoch it reads late), and the GST sigmas 2.3 m (latitude) and
  // 3.5 m (longitude).
  for (std::size_t i = 0; i < timed.size(); ++i) {
    const GnssFix& f = *timed[i];
    const double since_first_epoch = f.utc_s - 1555029596.0;  // 2019-04-12T00:39:56Z
    EXPECT_NEAR(since_first_epoch, std::round(since_first_epoch), 1e-6);
    EXPECT_GE(since_first_epoch, 0.0);
    EXPECT_LE(since_first_epoch, 9.0);
    if (i > 0) {
      EXPECT_GE(f.utc_s - timed[i - 1]->utc_s, 1.0);
    }
    EXPECT_DOUBLE_EQ(f.sigma_lat_m, 2.3);
    EXPECT_DOUBLE_EQ(f.sigma_lon_m, 3.5);
    EXPECT_NEAR(f.position.lat_deg, -45.8775671, 1e-5);  // 4552.65403 S
    EXPECT_NEAR(f.position.lon_deg, 170.500112, 1e-5);
  }
  EXPECT_EQ(session.counts().fixes, fixes.size());
  EXPECT_TRUE(session.advance_to(steady_now_s()).valid());
}

}  // namespace
}  // namespace berann
