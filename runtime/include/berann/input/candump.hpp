/// @file
/// The can-utils candump log format, read and written: "(1436509052.249713) can0 123#DEADBEEF",
/// extended ids (8 hex digits), RTR ("123#R", "123#R5"), CAN FD ("123##1DEADBEEF", flags nibble
/// first), error frames (id with the 0x20000000 error flag), and the "_X" length-code suffix.
/// Lines are parsed one at a time with a reason on failure; it does not open sockets.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/input/can_frame.hpp>

namespace berann {

struct CandumpLine {
  double time_s = 0.0;
  std::string_view interface;  ///< points into the parsed line
  CanFrame frame;
};

/// Parses one log line (no trailing newline needed). The error says what was expected.
Result<CandumpLine> parse_candump_line(std::string_view line);

/// Formats one line the way `candump -L` writes it (no newline).
std::string format_candump_line(double time_s, std::string_view interface, const CanFrame& f);

struct CandumpLog {
  struct Entry {
    double time_s;
    CanFrame frame;
  };
  std::vector<Entry> frames;
  std::vector<std::string> interfaces;  ///< in order of first appearance
  std::uint64_t bad_lines = 0;
  std::vector<std::string> first_errors;  ///< up to 10 messages with file:line
};

/// Reads a whole log; bad lines are counted (and the first few described), never fatal.
Result<CandumpLog> read_candump_file(const std::string& path);
CandumpLog parse_candump_text(std::string_view text, const std::string& name_for_errors);

}  // namespace berann
