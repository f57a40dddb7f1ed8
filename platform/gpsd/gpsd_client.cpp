#include "gpsd/gpsd_client.hpp"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <berann/core/log.hpp>
#include <berann/input/gpsd_json.hpp>

namespace berann {

namespace {

constexpr const char* kDefaultPort = "2947";
constexpr int kFirstConnectTimeoutMs = 2000;

// "host:port", "host", ":port", "[v6]:port" -> host, port; false when malformed.
bool split_address(const std::string& a, std::string& host, std::string& port) {
  std::string rest = a;
  if (!rest.empty() && rest.front() == '[') {
    const std::size_t close = rest.find(']');
    if (close == std::string::npos) return false;
    host = rest.substr(1, close - 1);
    rest = rest.substr(close + 1);
    if (rest.empty()) {
      port = kDefaultPort;
      return !host.empty();
    }
    if (rest.front() != ':') return false;
    port = rest.substr(1);
  } else {
    const std::size_t colon = rest.rfind(':');
    host = colon == std::string::npos ? rest : rest.substr(0, colon);
    port = colon == std::string::npos ? kDefaultPort : rest.substr(colon + 1);
  }
  if (host.empty()) host = "localhost";
  return !port.empty() && port.find_first_not_of("0123456789") == std::string::npos &&
         port.size() <= 5 && std::stoi(port) > 0 && std::stoi(port) < 65536;
}

}  // namespace

Result<std::unique_ptr<GpsdClient>> GpsdClient::open(const std::string& address, double retry_s) {
  std::string host, port;
  if (!split_address(address, host, port))
    return Error{"--gpsd " + address + ": expected HOST:PORT, HOST or :PORT (gpsd's is 2947)"};
  std::unique_ptr<GpsdClient> c(new GpsdClient(host + ":" + port, host, port, retry_s));
  Status st = c->start_connect();
  if (st.ok() && c->state_ == State::connecting) st = c->finish_connect(kFirstConnectTimeoutMs);
  if (st.ok() && c->state_ == State::connecting)
    st = Error{"connect(" + c->address_ + "): no answer in 2 s"};
  if (!st.ok()) return Error{st.error().message + " (is gpsd running?)"};
  return c;
}

GpsdClient::~GpsdClient() {
  close_fd();
}

void GpsdClient::close_fd() {
  if (fd_ >= 0 && ::close(fd_) != 0)
    BERANN_LOG_WARN("close(gpsd %s): %s", address_.c_str(), std::strerror(errno));
  fd_ = -1;
}

Status GpsdClient::start_connect() {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int rc = ::getaddrinfo(host_.c_str(), port_.c_str(), &hints, &found); rc != 0)
    return Error{"getaddrinfo(" + address_ + "): " + ::gai_strerror(rc)};
  std::unique_ptr<addrinfo, void (*)(addrinfo*)> list(found, ::freeaddrinfo);
  Error last{"connect(" + address_ + "): no address"};
  for (const addrinfo* a = found; a; a = a->ai_next) {  // the first address that answers
    fd_ = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd_ < 0) {
      last = sys_error("socket(" + address_ + ")");
      continue;
    }
    if (::connect(fd_, a->ai_addr, a->ai_addrlen) == 0) {
      state_ = State::connected;
      return send_watch();
    }
    if (errno == EINPROGRESS) {
      state_ = State::connecting;
      return Ok{};
    }
    last = sys_error("connect(" + address_ + ")");
    close_fd();
  }
  return last;
}

Status GpsdClient::finish_connect(int timeout_ms) {
  pollfd p{fd_, POLLOUT, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0) return sys_error("poll(gpsd " + address_ + ")");
  if (ready == 0) return Ok{};  // still connecting
  int err = 0;
  socklen_t len = sizeof err;
  if (::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len) != 0)
    return sys_error("getsockopt(gpsd " + address_ + ")");
  if (err != 0) {
    close_fd();
    return Error{"connect(" + address_ + "): " + std::strerror(err)};
  }
  state_ = State::connected;
  return send_watch();
}

Status GpsdClient::send_watch() {
  const ssize_t sent = ::send(fd_, kGpsdWatch.data(), kGpsdWatch.size(), MSG_NOSIGNAL);
  if (sent != static_cast<ssize_t>(kGpsdWatch.size())) {
    Error e = sent < 0 ? sys_error("send(gpsd " + address_ + ")")
                       : Error{"send(gpsd " + address_ + "): the watch request did not fit"};
    close_fd();
    state_ = State::waiting;
    return e;
  }
  if (++counts_.connects > 1) BERANN_LOG_INFO("gpsd %s: connected again", address_.c_str());
  return Ok{};
}

void GpsdClient::lose(const std::string& why) {
  close_fd();
  const bool was_connected = state_ == State::connected;
  state_ = State::waiting;
  next_try_s_ = steady_now_s() + retry_s_;
  last_error_ = why;
  if (was_connected) {
    ++counts_.disconnects;
    BERANN_LOG_WARN("gpsd %s: %s; reconnecting every %.1f s", address_.c_str(), why.c_str(),
                    retry_s_);
  } else {
    ++counts_.connect_failures;
  }
}

Result<std::size_t> GpsdClient::read_some(std::span<char> out) {
  if (out.empty()) return std::size_t{0};  // recv would answer 0, which means closed
  if (state_ == State::waiting) {
    if (steady_now_s() < next_try_s_) return std::size_t{0};
    if (Status st = start_connect(); !st.ok()) {
      lose(st.error().message);
      return std::size_t{0};
    }
  }
  if (state_ == State::connecting) {
    if (Status st = finish_connect(0); !st.ok()) {
      lose(st.error().message);
      return std::size_t{0};
    }
    if (state_ != State::connected) return std::size_t{0};
  }
  while (true) {
    const ssize_t got = ::recv(fd_, out.data(), out.size(), 0);
    if (got > 0) {
      counts_.bytes += static_cast<std::uint64_t>(got);
      return static_cast<std::size_t>(got);
    }
    if (got == 0) {
      lose("gpsd closed the connection");
      return std::size_t{0};
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK) return std::size_t{0};
    if (errno != EINTR) {
      lose(sys_error("recv(gpsd " + address_ + ")").message);
      return std::size_t{0};
    }
  }
}

}  // namespace berann
