// GpsdClient: a ByteStream on gpsd's TCP socket (default localhost:2947), for GNSS on car PCs
// where gpsd owns the receiver. open() connects (2 s at most) and sends the JSON watch
// (kGpsdWatch); the bytes it reads are gpsd's JSON reports, for a GpsdReader (pump_gpsd). The
// socket is non-blocking. gpsd going away (closed, reset, restarted) is not an error of the
// stream: read_some returns 0, the loss is logged once and counted, and the client reconnects
// every retry_s without blocking (a non-blocking connect checked on later reads), logging and
// counting that too. Only the first connection failing is an error ("connect(localhost:2947):
// Connection refused (is gpsd running?)"). It does not parse the reports.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <berann/core/result.hpp>
#include <berann/pose/input_sources.hpp>

namespace berann {

struct GpsdClientCounts {
  std::uint64_t bytes = 0;
  std::uint64_t connects = 0;          // the first included
  std::uint64_t disconnects = 0;       // connections lost
  std::uint64_t connect_failures = 0;  // reconnection attempts that failed
};

class GpsdClient final : public ByteStream {
 public:
  // "host:port", "host" (port 2947) or ":port" (localhost); "[::1]:2947" for IPv6 literals.
  static Result<std::unique_ptr<GpsdClient>> open(const std::string& address, double retry_s = 1.0);
  ~GpsdClient() override;
  GpsdClient(const GpsdClient&) = delete;
  GpsdClient& operator=(const GpsdClient&) = delete;

  // gpsd's bytes; 0 when nothing is waiting or while reconnecting. Never an error.
  Result<std::size_t> read_some(std::span<char> out) override;
  int poll_fd() const override { return state_ == State::connected ? fd_ : -1; }
  bool connected() const { return state_ == State::connected; }
  const GpsdClientCounts& counts() const { return counts_; }
  const std::string& address() const { return address_; }
  // Why the connection was last lost or a reconnection failed; empty if never.
  const std::string& last_error() const { return last_error_; }

 private:
  enum class State { connected, connecting, waiting };
  GpsdClient(std::string address, std::string host, std::string port, double retry_s)
      : address_(std::move(address)),
        host_(std::move(host)),
        port_(std::move(port)),
        retry_s_(retry_s) {}
  // Starts a non-blocking connect: connected, connecting, or an error.
  Status start_connect();
  // A connect in progress: done (connected, watch sent), still going, or failed.
  Status finish_connect(int timeout_ms);
  Status send_watch();
  void lose(const std::string& why);  // closes, counts and logs; the next try after retry_s
  void close_fd();

  std::string address_, host_, port_;
  double retry_s_;
  int fd_ = -1;
  State state_ = State::waiting;
  double next_try_s_ = 0.0;
  GpsdClientCounts counts_;
  std::string last_error_;
};

}  // namespace berann
