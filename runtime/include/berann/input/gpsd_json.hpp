/// @file
/// GpsdReader: gpsd's JSON protocol (gpsd_json(5)) as it arrives on gpsd's socket after
/// `?WATCH={"enable":true,"json":true};` (kGpsdWatch), split into lines and turned into the
/// same GnssFix the NMEA assembler makes, so a PoseSession takes gpsd's fixes like a
/// receiver's. TPV reports become fixes (time, position, altitude above the ellipsoid, speed,
/// course, the mode as the fix dimension, the status as the quality, and gpsd's error
/// estimates epy/epx as the latitude/longitude sigmas: for an NMEA receiver gpsd passes its
/// GST standard deviations through unchanged, so a fix has the same sigma through gpsd as
/// from the receiver's tty); ERROR reports are counted and their message
/// kept; DEVICE reports that deactivate a device are counted; every other class (VERSION,
/// DEVICES, WATCH, SKY, GST, ...) is counted and skipped. A line that is not JSON, too long,
/// or a TPV with a bad field is counted and dropped with its reason, never fatal. It does not
/// open sockets (platform/gpsd does) or judge plausibility (the pose filter does).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <berann/input/gnss_fix.hpp>

namespace berann {

/// What a client sends gpsd to receive its reports as JSON lines.
inline constexpr std::string_view kGpsdWatch = "?WATCH={\"enable\":true,\"json\":true};\n";

struct GpsdCounts {
  std::uint64_t lines = 0;         ///< complete lines seen
  std::uint64_t tpv = 0;           ///< TPV reports (with or without a fix)
  std::uint64_t fixes = 0;         ///< TPV reports with a 2D or 3D fix
  std::uint64_t errors = 0;        ///< ERROR reports from gpsd
  std::uint64_t devices_lost = 0;  ///< DEVICE reports of a receiver deactivated
  std::uint64_t other = 0;         ///< VERSION, DEVICES, WATCH, SKY, GST, ...
  std::uint64_t bad = 0;           ///< not JSON, no class, a bad TPV field, too long
};

class GpsdReader {
 public:
  /// Longest line kept; gpsd's longest reports (SKY with many satellites) are a few KiB.
  static constexpr std::size_t kMaxLineBytes = 16384;

  /// The socket's bytes received at the caller's time t_s; calls on_fix(const GnssFix&) for
  /// each TPV report completed by them, with received_s = t_s.
  template <typename Fn>
  void add_bytes(double t_s, std::string_view bytes, Fn&& on_fix) {
    for (char c : bytes) {
      if (c != '\n') {
        if (line_.size() < kMaxLineBytes)
          line_.push_back(c);
        else
          overlong_ = true;
        continue;
      }
      GnssFix fix;
      if (take_line(t_s, fix)) on_fix(fix);
    }
  }
  /// A connection ended: a partial line is dropped (counted bad when it was not empty).
  void reset();

  const GpsdCounts& counts() const { return counts_; }
  /// The reason the last bad line was dropped, or gpsd's last ERROR message; empty if none.
  const std::string& last_problem() const { return last_problem_; }

 private:
  /// Parses the complete line in line_ (then cleared); true when it was a TPV report.
  bool take_line(double t_s, GnssFix& fix);

  std::string line_;
  bool overlong_ = false;
  GpsdCounts counts_;
  std::string last_problem_;
};

/// "2019-04-12T00:39:58.000Z" (gpsd's time) as seconds since 1970 UTC; NaN when malformed.
double parse_iso8601_utc(std::string_view text);

}  // namespace berann
