#include <berann/pose/input_sources.hpp>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace berann {

double steady_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Error sys_error(const std::string& call) {
  return Error{call + ": " + std::strerror(errno)};
}

const char* to_string(GpioLine l) {
  switch (l) {
    case GpioLine::day_night:
      return "day_night";
    case GpioLine::reverse:
      return "reverse";
    case GpioLine::view_button:
      return "view_button";
  }
  return "?";
}

void Debouncer::raw(double t_s, bool level) {
  if (level == stable_) {
    pending_ = false;  // a bounce back before it settled
    return;
  }
  if (!pending_ || pending_level_ != level) {
    pending_ = true;
    pending_level_ = level;
    pending_since_s_ = t_s;
  }
}

bool Debouncer::poll(double now_s, bool& level) {
  if (!pending_ || now_s - pending_since_s_ < hold_s_) return false;
  pending_ = false;
  stable_ = pending_level_;
  level = stable_;
  return true;
}

}  // namespace berann
