/// @file
/// Minimal leveled logging to stderr. The runtime logs; it never prints to stdout.
#pragma once

#include <cstdarg>

namespace berann {

enum class LogLevel { debug = 0, info = 1, warn = 2, error = 3 };

void set_log_level(LogLevel level);
LogLevel log_level();
void log(LogLevel level, const char* fmt, ...) __attribute__((format(printf, 2, 3)));

#define BERANN_LOG_INFO(...) ::berann::log(::berann::LogLevel::info, __VA_ARGS__)
#define BERANN_LOG_WARN(...) ::berann::log(::berann::LogLevel::warn, __VA_ARGS__)
#define BERANN_LOG_ERROR(...) ::berann::log(::berann::LogLevel::error, __VA_ARGS__)
#define BERANN_LOG_DEBUG(...) ::berann::log(::berann::LogLevel::debug, __VA_ARGS__)

}  // namespace berann
