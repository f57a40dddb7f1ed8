/// @file
/// GnssFix and its assembler: merges the sentences of one receiver epoch (GGA, RMC, VTG, GSA,
/// GST sharing a UTC time) into one fix with time, position, altitude, speed, course, quality,
/// HDOP and, where GST gives it, the position sigma. It learns which sentence types an epoch
/// carries and emits a fix as soon as they are all in (no epoch of latency once warmed up),
/// else when the next epoch begins. It does not judge plausibility (the pose filter does).
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include <berann/geo/local_frame.hpp>
#include <berann/input/nmea.hpp>

namespace berann {

struct GnssFix {
  double utc_s = kNmeaUnset;          ///< seconds since 1970-01-01 UTC; NaN until a date is known
  double received_s = kNmeaUnset;     ///< the caller's time of the epoch's last sentence
  double time_of_day_s = kNmeaUnset;  ///< UTC seconds since midnight
  GeoPoint position;                  ///< altitude above the ellipsoid where GGA gives it
  bool has_position = false;
  double speed_mps = kNmeaUnset;
  double course_deg = kNmeaUnset;  ///< true course over ground, clockwise from north
  int quality = 0;                 ///< 0 none, 1 GPS, 2 DGPS, 4/5 RTK, 6 estimated (dead reckoning)
  int satellites = -1;
  int fix_dim = 0;
  double hdop = kNmeaUnset;
  double pdop = kNmeaUnset;
  double sigma_lat_m = kNmeaUnset;  ///< from GST
  double sigma_lon_m = kNmeaUnset;
  std::array<char, 3> talker{};

  bool valid() const { return has_position && quality > 0 && quality != 6; }
  /// 1-sigma horizontal error per axis: GST where present, else HDOP x uere_m, else 10 m.
  double horizontal_sigma_m(double uere_m = 2.5) const;
};

/// A receiver's UTC from its date and time of day: the last date seen, moved on by a day when
/// the time of day falls back by more than half a day with no new date (midnight passed).
class UtcDayClock {
 public:
  void set_date(std::int32_t date_days) {
    date_days_ = date_days;
    dated_ = true;
  }
  /// Seconds since 1970 of `time_of_day_s` on the current date; NaN until a date is known.
  double utc_s(double time_of_day_s);

 private:
  std::int32_t date_days_ = -1;
  double last_tod_s_ = kNmeaUnset;
  bool dated_ = false;  ///< set_date since the last utc_s
};

class GnssFixAssembler {
 public:
  /// Adds a parsed record received at the caller's time t_s; calls on_fix(const GnssFix&) when
  /// an epoch completes, with received_s the time of that epoch's last record.
  template <typename Fn>
  void add(const NmeaRecord& r, double t_s, Fn&& on_fix) {
    std::optional<GnssFix> closed;
    std::optional<GnssFix> early;
    add_record(r, t_s, closed, early);
    if (closed) on_fix(*closed);
    if (early) on_fix(*early);
  }
  template <typename Fn>
  void add(const NmeaRecord& r, Fn&& on_fix) {
    add(r, kNmeaUnset, on_fix);
  }
  /// End of input: emits the epoch in progress, if any.
  template <typename Fn>
  void finish(Fn&& on_fix) {
    if (const std::optional<GnssFix> done = take()) on_fix(*done);
  }
  std::uint64_t late_records() const { return late_records_; }

 private:
  /// closed: the previous epoch, ended by r's new time; early: r's epoch, complete already.
  void add_record(const NmeaRecord& r, double t_s, std::optional<GnssFix>& closed,
                  std::optional<GnssFix>& early);
  std::optional<GnssFix> take();
  void merge(const NmeaRecord& r);

  GnssFix current_;
  unsigned mask_ = 0;           ///< record types in the current epoch
  unsigned expected_mask_ = 0;  ///< record types seen in recent epochs
  bool open_ = false;           ///< current_ holds an epoch not yet emitted
  bool emitted_ = false;        ///< current epoch already emitted early
  double epoch_tod_s_ = kNmeaUnset;
  UtcDayClock clock_;
  bool gga_position_ = false;
  std::uint64_t late_records_ = 0;
};

}  // namespace berann
