/// @file
/// DriveReplay: replays a drive folder (drive.nmea, drive.candump, vehicle.dbc, vehicle.json,
/// optional truth.csv and route.gpx) through a PoseSession — the same code path as live input —
/// merging NMEA sentences (timed by their own UTC epoch) and CAN frames (timed by the candump
/// log) on a simulated clock. The caller owns the clock: step_until(t) as fast as it likes, or
/// in real time from its own wall clock. It does not sleep and does not render.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/input/candump.hpp>
#include <berann/pose/pose_session.hpp>

namespace berann {

struct DriveReplayOptions {
  PoseSessionConfig session;        ///< session.origin: the scene origin (default: route, else fix)
  std::string route_path;           ///< empty: `DIR/route.gpx` when present
  bool match_route = true;          ///< false: no route matching even when a route is there
  double gnss_time_offset_s = 0.0;  ///< added to NMEA UTC times (logger clock vs GNSS time)
  bool use_can = true;              ///< false: ignore drive.candump (GNSS only)
};

struct TruthSample {
  double t_s = 0.0;
  GeoPoint geo;
  glm::dvec2 pos_enu{0.0};  ///< in the replay's ENU frame
  double yaw_enu_rad = 0.0;
  double speed_mps = 0.0;
  double s_m = 0.0;
  bool in_outage = false;
};

struct DriveReplayInfo {
  std::size_t nmea_sentences = 0;
  std::size_t can_frames = 0;
  std::uint64_t candump_bad_lines = 0;
  std::uint64_t nmea_clock_jumps = 0;    ///< re-based jumps of the receiver clock (time_nmea_log)
  std::uint64_t nmea_future_epochs = 0;  ///< epochs stamped ahead of the clock, put back
  std::vector<std::string> warnings;     ///< first problems seen while opening, with file:line
};

class DriveReplay {
 public:
  /// Errors name the file and what was wrong. drive.nmea is required; drive.candump,
  /// vehicle.dbc and vehicle.json go together (all or none).
  static Result<DriveReplay> open(const std::string& dir, const DriveReplayOptions& options = {});

  double start_time_s() const { return start_s_; }
  double end_time_s() const { return end_s_; }
  /// Feeds every event with time <= t_s, then predicts the pose to t_s. Returns false once the
  /// drive is over (t_s past the last event).
  bool step_until(double t_s);
  const PoseEstimate& pose() const { return session_.pose(); }
  const PoseSession& session() const { return session_; }
  const DriveReplayInfo& info() const { return info_; }
  /// The route the replay matches against (options.route_path or `DIR/route.gpx`), if any.
  const std::optional<Route>& route() const { return route_; }
  /// Interpolated ground truth from truth.csv, when the folder has one.
  std::optional<TruthSample> truth_at(double t_s) const;
  bool has_truth() const { return !truth_.empty(); }

 private:
  DriveReplay(PoseSession session) : session_(std::move(session)) {}  // NOLINT

  struct Sentence {
    double t_s;
    std::string text;
  };
  PoseSession session_;
  std::vector<Sentence> nmea_;
  std::vector<CandumpLog::Entry> can_;
  std::vector<TruthSample> truth_;
  std::size_t next_nmea_ = 0;
  std::size_t next_can_ = 0;
  double start_s_ = 0.0;
  double end_s_ = 0.0;
  bool finished_nmea_ = false;
  DriveReplayInfo info_;
  std::optional<Route> route_;
};

/// Maps a wall clock onto drive time for real-time replay: drive_time_s(wall) anchors at its
/// first call, then runs at `rate` (1 = real time, 2 = twice as fast). As fast as possible
/// needs no clock: step_until in fixed steps.
class ReplayClock {
 public:
  ReplayClock(double drive_start_s, double rate) : start_s_(drive_start_s), rate_(rate) {}
  double drive_time_s(double wall_now_s) {
    if (!anchored_) {
      anchored_ = true;
      wall0_s_ = wall_now_s;
    }
    return start_s_ + (wall_now_s - wall0_s_) * rate_;
  }

 private:
  double start_s_;
  double rate_;
  double wall0_s_ = 0.0;
  bool anchored_ = false;
};

struct NmeaLogTiming {
  double offset_s = 0.0;          ///< added to every time (logger clock vs GNSS time)
  double max_forward_s = 3600.0;  ///< an epoch step longer than this is a clock jump (a logger
                                  ///< paused for minutes is not: that gap is replayed)
  double max_backward_s = 1.0;    ///< a step back further than this is a clock jump
};

struct TimedNmeaLog {
  std::vector<std::pair<double, std::string>> sentences;  ///< (time, sentence) in file order
  std::uint64_t clock_jumps = 0;                          ///< epochs re-based after a jump
  std::uint64_t future_epochs = 0;  ///< one epoch ahead of the clock and back: put back in time
};

/// Times every sentence of an NMEA log by its receiver epoch (RMC date + UTC time; sentences
/// without a time take their epoch's). Sentences before the first date take the first date.
/// A clock jump (a receiver that boots in 2006, then finds 2019) is re-based: the time
/// carries on one regular epoch step after the last good epoch, and the jump is counted, so
/// the replay's clock stays continuous and its start and end bracket the drive. One epoch
/// stamped far ahead, after which the clock carries on from before it (a time from the
/// future), takes the time of the epoch before it and is counted; nothing after it moves.
TimedNmeaLog time_nmea_log(std::string_view text, const NmeaLogTiming& timing = {});

}  // namespace berann
