#include <berann/input/nmea.hpp>

#include <cmath>
#include <cstdio>

#include <berann/core/text_fields.hpp>

namespace berann {

namespace {

constexpr double kKnotToMps = 1852.0 / 3600.0;
constexpr int kMaxFields = 24;

struct Fields {
  std::array<std::string_view, kMaxFields> f{};
  int count = 0;
  std::string_view operator[](int i) const { return i < count ? f[i] : std::string_view(); }
};

struct Failure {
  const char* problem;
  int field;
};

// Days since 1970-01-01 of a civil date (Howard Hinnant's algorithm).
std::int32_t days_from_civil(int y, int m, int d) {
  y -= m <= 2;
  const int era = (y >= 0 ? y : y - 399) / 400;
  const int yoe = y - era * 400;
  const int doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

// hhmmss or hhmmss.s...: six digits (no sign), then an optional fraction.
bool parse_time(std::string_view s, double& out) {
  if (s.empty()) return true;
  if (s.size() < 6 || (s.size() > 6 && s[6] != '.')) return false;
  for (std::size_t i = 0; i < 6; ++i)
    if (!is_digit(s[i])) return false;
  const auto hh = text::to_int(s.substr(0, 2));
  const auto mm = text::to_int(s.substr(2, 2));
  const auto ss = text::to_double(s.substr(4));
  if (!hh || !mm || !ss || *hh > 23 || *mm > 59 || *ss < 0.0 || *ss >= 61.0) return false;
  out = static_cast<double>(*hh * 3600 + *mm * 60) + *ss;
  return true;
}

bool parse_date(std::string_view s, std::int32_t& out) {
  if (s.empty()) return true;
  if (s.size() != 6) return false;
  const auto dd = text::to_int(s.substr(0, 2));
  const auto mo = text::to_int(s.substr(2, 2));
  const auto yy = text::to_int(s.substr(4, 2));
  if (!dd || !mo || !yy || *dd < 1 || *dd > 31 || *mo < 1 || *mo > 12) return false;
  const int year = static_cast<int>(*yy < 80 ? 2000 + *yy : 1900 + *yy);
  out = days_from_civil(year, static_cast<int>(*mo), static_cast<int>(*dd));
  return true;
}

// ddmm.mmmm (lat, deg_digits 2) or dddmm.mmmm (lon, deg_digits 3) with its hemisphere.
bool parse_angle(std::string_view value, std::string_view hemi, int deg_digits, double limit,
                 double& out) {
  if (value.empty() && hemi.empty()) return true;
  if (value.size() < static_cast<std::size_t>(deg_digits) + 2) return false;
  const auto deg = text::to_int(value.substr(0, deg_digits));
  const auto min = text::to_double(value.substr(deg_digits));
  if (!deg || !min || *deg < 0 || *min < 0.0 || *min >= 60.0) return false;
  double v = static_cast<double>(*deg) + *min / 60.0;
  if (v > limit) return false;
  if (hemi == "S" || hemi == "W") {
    v = -v;
  } else if (hemi != "N" && hemi != "E") {
    return false;
  }
  out = v;
  return true;
}

bool parse_number(std::string_view s, double lo, double hi, double& out) {
  if (s.empty()) return true;
  const auto v = text::to_double(s);
  if (!v || !std::isfinite(*v) || *v < lo || *v > hi) return false;
  out = *v;
  return true;
}

bool parse_count(std::string_view s, int lo, int hi, int& out) {
  if (s.empty()) return true;
  const auto v = text::to_int(s);
  if (!v || *v < lo || *v > hi) return false;
  out = static_cast<int>(*v);
  return true;
}

// Each parser returns nullptr-problem on success.
Failure parse_gga(const Fields& f, NmeaRecord& r) {
  if (!parse_time(f[1], r.time_of_day_s)) return {"time: expected hhmmss.ss", 1};
  if (!parse_angle(f[2], f[3], 2, 90.0, r.lat_deg))
    return {"latitude: expected ddmm.mmmm in [0, 90] and N or S", 2};
  if (!parse_angle(f[4], f[5], 3, 180.0, r.lon_deg))
    return {"longitude: expected dddmm.mmmm in [0, 180] and E or W", 4};
  if (!parse_count(f[6], 0, 8, r.quality)) return {"fix quality: expected 0..8", 6};
  if (!parse_count(f[7], 0, 99, r.satellites)) return {"satellites: expected 0..99", 7};
  if (!parse_number(f[8], 0.0, 100.0, r.hdop)) return {"HDOP: expected 0..100", 8};
  if (!parse_number(f[9], -1000.0, 20000.0, r.alt_msl_m))
    return {"altitude: expected metres in [-1000, 20000]", 9};
  if (!parse_number(f[11], -200.0, 200.0, r.geoid_sep_m))
    return {"geoid separation: expected metres in [-200, 200]", 11};
  if (r.quality < 0) r.quality = 0;
  return {nullptr, -1};
}

Failure parse_rmc(const Fields& f, NmeaRecord& r) {
  if (!parse_time(f[1], r.time_of_day_s)) return {"time: expected hhmmss.ss", 1};
  const std::string_view status = f[2];
  if (status != "A" && status != "V" && !status.empty()) return {"status: expected A or V", 2};
  if (!parse_angle(f[3], f[4], 2, 90.0, r.lat_deg))
    return {"latitude: expected ddmm.mmmm in [0, 90] and N or S", 3};
  if (!parse_angle(f[5], f[6], 3, 180.0, r.lon_deg))
    return {"longitude: expected dddmm.mmmm in [0, 180] and E or W", 5};
  double knots = kNmeaUnset;
  if (!parse_number(f[7], 0.0, 10000.0, knots)) return {"speed: expected knots >= 0", 7};
  r.speed_mps = knots * kKnotToMps;
  if (!parse_number(f[8], 0.0, 360.0, r.course_deg)) return {"course: expected 0..360", 8};
  if (!parse_date(f[9], r.date_days)) return {"date: expected ddmmyy", 9};
  if (!f[12].empty()) r.mode = f[12][0];
  r.quality = status == "A" ? (r.mode == 'D' ? 2 : 1) : 0;
  if (r.mode == 'N') r.quality = 0;
  return {nullptr, -1};
}

Failure parse_vtg(const Fields& f, NmeaRecord& r) {
  if (!parse_number(f[1], 0.0, 360.0, r.course_deg)) return {"course: expected 0..360", 1};
  double knots = kNmeaUnset;
  double kmh = kNmeaUnset;
  if (!parse_number(f[5], 0.0, 10000.0, knots)) return {"speed: expected knots >= 0", 5};
  if (!parse_number(f[7], 0.0, 20000.0, kmh)) return {"speed: expected km/h >= 0", 7};
  r.speed_mps = std::isnan(kmh) ? knots * kKnotToMps : kmh / 3.6;
  if (!f[9].empty()) r.mode = f[9][0];
  return {nullptr, -1};
}

Failure parse_gsa(const Fields& f, NmeaRecord& r) {
  if (!parse_count(f[2], 1, 3, r.fix_dim)) return {"fix type: expected 1, 2 or 3", 2};
  if (!parse_number(f[15], 0.0, 100.0, r.pdop)) return {"PDOP: expected 0..100", 15};
  if (!parse_number(f[16], 0.0, 100.0, r.hdop)) return {"HDOP: expected 0..100", 16};
  if (!parse_number(f[17], 0.0, 100.0, r.vdop)) return {"VDOP: expected 0..100", 17};
  return {nullptr, -1};
}

Failure parse_gst(const Fields& f, NmeaRecord& r) {
  if (!parse_time(f[1], r.time_of_day_s)) return {"time: expected hhmmss.ss", 1};
  if (!parse_number(f[6], 0.0, 1e5, r.sigma_lat_m)) return {"latitude sigma: expected m >= 0", 6};
  if (!parse_number(f[7], 0.0, 1e5, r.sigma_lon_m)) return {"longitude sigma: expected m >= 0", 7};
  if (!parse_number(f[8], 0.0, 1e5, r.sigma_alt_m)) return {"altitude sigma: expected m >= 0", 8};
  return {nullptr, -1};
}

}  // namespace

const char* to_string(NmeaVerdict v) {
  switch (v) {
    case NmeaVerdict::parsed:
      return "parsed";
    case NmeaVerdict::bad_checksum:
      return "bad checksum";
    case NmeaVerdict::no_checksum:
      return "no checksum";
    case NmeaVerdict::unsupported:
      return "unsupported";
    case NmeaVerdict::invalid:
      return "invalid";
  }
  return "?";
}

void NmeaCounts::add(NmeaVerdict v) {
  switch (v) {
    case NmeaVerdict::parsed:
      ++parsed;
      break;
    case NmeaVerdict::bad_checksum:
      ++bad_checksum;
      break;
    case NmeaVerdict::no_checksum:
      ++no_checksum;
      break;
    case NmeaVerdict::unsupported:
      ++unsupported;
      break;
    case NmeaVerdict::invalid:
      ++invalid;
      break;
  }
}

NmeaParse parse_nmea_sentence(std::string_view s) {
  NmeaParse out;
  if (s.empty() || (s[0] != '$' && s[0] != '!')) {
    out.verdict = NmeaVerdict::no_checksum;
    out.problem = "expected a sentence starting with '$'";
    return out;
  }
  const std::size_t star = s.find('*');
  if (star == std::string_view::npos) {
    out.verdict = NmeaVerdict::no_checksum;
    out.problem = "no '*hh' checksum (truncated or spliced)";
    return out;
  }
  const std::string_view body = s.substr(1, star - 1);
  const std::string_view hex = s.substr(star + 1);
  const int hi = hex.size() == 2 ? text::hex_digit(hex[0]) : -1;
  const int lo = hex.size() == 2 ? text::hex_digit(hex[1]) : -1;
  if (hi < 0 || lo < 0) {
    out.verdict = NmeaVerdict::bad_checksum;
    out.problem = "checksum: expected two hex digits after '*'";
    return out;
  }
  unsigned sum = 0;
  for (const char c : body) sum ^= static_cast<unsigned char>(c);
  if (sum != static_cast<unsigned>(hi * 16 + lo)) {
    out.verdict = NmeaVerdict::bad_checksum;
    out.problem = "checksum: does not match the sentence";
    return out;
  }
  Fields f;
  text::for_each_field(body, ',', [&f](std::string_view field) {
    if (f.count == kMaxFields) return false;
    f.f[f.count++] = field;
    return true;
  });
  const std::string_view address = f[0];
  out.verdict = NmeaVerdict::unsupported;
  if (s[0] != '$' || address.size() != 5 || address[0] == 'P') return out;
  out.record.talker = {address[0], address[1], '\0'};
  const std::string_view type = address.substr(2);
  Failure fail{nullptr, -1};
  NmeaRecord& r = out.record;
  if (type == "GGA") {
    r.type = NmeaType::gga;
    fail = parse_gga(f, r);
  } else if (type == "RMC") {
    r.type = NmeaType::rmc;
    fail = parse_rmc(f, r);
  } else if (type == "VTG") {
    r.type = NmeaType::vtg;
    fail = parse_vtg(f, r);
  } else if (type == "GSA") {
    r.type = NmeaType::gsa;
    fail = parse_gsa(f, r);
  } else if (type == "GST") {
    r.type = NmeaType::gst;
    fail = parse_gst(f, r);
  } else {
    return out;
  }
  if (fail.problem != nullptr) {
    out.verdict = NmeaVerdict::invalid;
    out.problem = fail.problem;
    out.field = fail.field;
    return out;
  }
  out.verdict = NmeaVerdict::parsed;
  return out;
}

std::string describe(const NmeaParse& p, std::string_view sentence) {
  std::string text = to_string(p.verdict);
  text += ": ";
  const std::string_view address = sentence.size() > 1 ? sentence.substr(1, 5) : std::string_view();
  if (p.field >= 0) {
    text += std::string(address.substr(address.size() >= 3 ? address.size() - 3 : 0));
    text += " field " + std::to_string(p.field) + " (";
    text += p.problem;
    text += ")";
  } else {
    text += p.problem;
  }
  text += " in \"";
  text += std::string(sentence.substr(0, 90));
  text += "\"";
  return text;
}

std::string nmea_with_checksum(std::string_view body) {
  unsigned sum = 0;
  for (const char c : body) sum ^= static_cast<unsigned char>(c);
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X", sum & 0xffu);
  std::string s;
  s.reserve(body.size() + 4);
  s += '$';
  s += body;
  s += tail;
  return s;
}

}  // namespace berann
