/// @file
/// A live source that comes back: a GNSS receiver unplugged and plugged in again (its serial
/// device reads EIO or hangs up, then reappears), a GPIO chip that goes away with its hub, a CAN
/// interface taken down and up. On an error the host hands it to failed(): the source is
/// closed, and get() tries to open it again through the opener at most every retry_s of the
/// host's clock. Counted, never fatal. It does not read anything itself (the pumps do) and it
/// does not know what a file descriptor is (the opener does).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include <berann/core/result.hpp>

namespace berann {

struct ReconnectCounts {
  std::uint64_t failures = 0;     ///< errors that closed the source
  std::uint64_t reopens = 0;      ///< opened again after a failure
  std::uint64_t open_errors = 0;  ///< tries that found it still away
};

template <typename Source>
class ReconnectingSource {
 public:
  using Opener = std::function<Result<std::unique_ptr<Source>>()>;

  /// `source` is the first, already open; `open` brings it back.
  ReconnectingSource(std::unique_ptr<Source> source, Opener open, double retry_s = 1.0)
      : source_(std::move(source)), open_(std::move(open)), retry_s_(retry_s) {}

  /// The source to read now; nullptr while it is away (a try is made when retry_s has passed
  /// since the failure or the last try).
  Source* get(double now_s) {
    if (source_ || !open_) return source_.get();
    if (now_s < next_try_s_) return nullptr;
    Result<std::unique_ptr<Source>> s = open_();
    if (!s.ok()) {
      ++counts_.open_errors;
      last_error_ = s.error().message;
      next_try_s_ = now_s + retry_s_;
      return nullptr;
    }
    source_ = std::move(*s);
    ++counts_.reopens;
    return source_.get();
  }

  /// The source failed with `error` at now_s: closed, retried from now_s + retry_s.
  void failed(const Error& error, double now_s) {
    source_.reset();
    ++counts_.failures;
    last_error_ = error.message;
    next_try_s_ = now_s + retry_s_;
  }

  bool connected() const { return source_ != nullptr; }
  const ReconnectCounts& counts() const { return counts_; }
  const std::string& last_error() const { return last_error_; }

 private:
  std::unique_ptr<Source> source_;
  Opener open_;
  double retry_s_;
  double next_try_s_ = 0.0;
  ReconnectCounts counts_;
  std::string last_error_;
};

}  // namespace berann
