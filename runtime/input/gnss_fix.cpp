#include <berann/input/gnss_fix.hpp>

#include <cmath>

namespace berann {

namespace {
unsigned bit(NmeaType t) {
  return 1u << static_cast<unsigned>(t);
}
bool has(double v) {
  return !std::isnan(v);
}
}  // namespace

double GnssFix::horizontal_sigma_m(double uere_m) const {
  if (has(sigma_lat_m) && has(sigma_lon_m) && sigma_lat_m > 0.0 && sigma_lon_m > 0.0)
    return std::sqrt(0.5 * (sigma_lat_m * sigma_lat_m + sigma_lon_m * sigma_lon_m));
  if (has(hdop) && hdop > 0.0) return hdop * uere_m;
  return 10.0;
}

double UtcDayClock::utc_s(double time_of_day_s) {
  if (date_days_ >= 0 && !dated_ && has(last_tod_s_) && time_of_day_s < last_tod_s_ - 43200.0)
    ++date_days_;
  dated_ = false;
  last_tod_s_ = time_of_day_s;
  if (date_days_ < 0) return kNmeaUnset;
  return static_cast<double>(date_days_) * 86400.0 + time_of_day_s;
}

void GnssFixAssembler::add_record(const NmeaRecord& r, double t_s, std::optional<GnssFix>& closed,
                                  std::optional<GnssFix>& early) {
  const bool timed = has(r.time_of_day_s);
  if (timed && open_ && has(epoch_tod_s_) && r.time_of_day_s != epoch_tod_s_) {
    closed = take();
  } else if (timed && !open_ && emitted_ && r.time_of_day_s == epoch_tod_s_) {
    // A straggler of an epoch that was already emitted: learn to wait for it next time.
    expected_mask_ |= bit(r.type);
    ++late_records_;
    return;
  }
  if (!open_) {
    current_ = GnssFix{};
    mask_ = 0;
    gga_position_ = false;
    emitted_ = false;
    open_ = true;
    epoch_tod_s_ = kNmeaUnset;
  }
  if (timed) epoch_tod_s_ = r.time_of_day_s;
  merge(r);
  current_.received_s = t_s;
  mask_ |= bit(r.type);
  if (expected_mask_ != 0 && (mask_ & expected_mask_) == expected_mask_ && has(epoch_tod_s_)) {
    // Everything this receiver sends per epoch has arrived: emit now.
    early = take();
    emitted_ = true;
  }
}

void GnssFixAssembler::merge(const NmeaRecord& r) {
  GnssFix& f = current_;
  if (r.talker[0] != '\0') f.talker = r.talker;
  if (has(r.time_of_day_s)) f.time_of_day_s = r.time_of_day_s;
  switch (r.type) {
    case NmeaType::gga:
      if (has(r.lat_deg) && has(r.lon_deg)) {
        f.position.lat_deg = r.lat_deg;
        f.position.lon_deg = r.lon_deg;
        f.position.alt_m =
            has(r.alt_msl_m) ? r.alt_msl_m + (has(r.geoid_sep_m) ? r.geoid_sep_m : 0.0) : 0.0;
        f.has_position = true;
        gga_position_ = true;
      }
      f.quality = r.quality;
      if (r.satellites >= 0) f.satellites = r.satellites;
      if (has(r.hdop)) f.hdop = r.hdop;
      break;
    case NmeaType::rmc:
      if (!gga_position_ && has(r.lat_deg) && has(r.lon_deg)) {
        f.position.lat_deg = r.lat_deg;
        f.position.lon_deg = r.lon_deg;
        f.has_position = true;
        f.quality = r.quality;
      }
      if (r.quality == 0) f.quality = 0;  // a void RMC voids the epoch
      if (has(r.speed_mps)) f.speed_mps = r.speed_mps;
      if (has(r.course_deg)) f.course_deg = r.course_deg;
      if (r.date_days >= 0) clock_.set_date(r.date_days);
      break;
    case NmeaType::vtg:
      if (!has(f.speed_mps) && has(r.speed_mps)) f.speed_mps = r.speed_mps;
      if (!has(f.course_deg) && has(r.course_deg)) f.course_deg = r.course_deg;
      break;
    case NmeaType::gsa:
      if (r.fix_dim > f.fix_dim) f.fix_dim = r.fix_dim;
      if (has(r.pdop)) f.pdop = r.pdop;
      if (!has(f.hdop) && has(r.hdop)) f.hdop = r.hdop;
      break;
    case NmeaType::gst:
      f.sigma_lat_m = r.sigma_lat_m;
      f.sigma_lon_m = r.sigma_lon_m;
      break;
    case NmeaType::none:
      break;
  }
}

std::optional<GnssFix> GnssFixAssembler::take() {
  if (!open_) return std::nullopt;
  open_ = false;
  if (mask_ != 0) expected_mask_ = mask_;
  GnssFix f = current_;
  if (!has(f.time_of_day_s)) return std::nullopt;  // VTG/GSA alone: no epoch to stamp
  f.utc_s = clock_.utc_s(f.time_of_day_s);
  return f;
}

}  // namespace berann
