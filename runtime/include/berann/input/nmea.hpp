/// @file
/// NMEA 0183 sentences: a byte-stream splitter that resynchronises at the next '$' (split reads,
/// spliced sentences, binary garbage), checksum verification, and field parsing of GGA, RMC,
/// VTG, GSA and GST from any talker (GP, GN, GL, GA, GB, BD, QZ, ...), NMEA 2.3/4.1 fields
/// included. Every sentence gets one verdict that the caller counts. It does not assemble
/// fixes (nmea_fix.hpp does) and does not read devices (platform/serial does).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace berann {

enum class NmeaVerdict : std::uint8_t {
  parsed,        ///< checksum good, a supported type, every field well-formed
  bad_checksum,  ///< '*hh' present but wrong or malformed: dropped
  no_checksum,   ///< no '*hh' at all: dropped (a truncated or spliced sentence)
  unsupported,   ///< checksum good, a type we do not use (GSV, GLL, ZDA, TXT, proprietary)
  invalid,       ///< checksum good, a supported type, a field malformed or out of range
};
const char* to_string(NmeaVerdict v);

enum class NmeaType : std::uint8_t { none, gga, rmc, vtg, gsa, gst };

constexpr double kNmeaUnset = std::numeric_limits<double>::quiet_NaN();

/// One parsed sentence. Absent (empty) fields stay NaN / -1.
struct NmeaRecord {
  NmeaType type = NmeaType::none;
  std::array<char, 3> talker{};
  double time_of_day_s = kNmeaUnset;  ///< UTC seconds since midnight (GGA, RMC, GST)
  std::int32_t date_days = -1;        ///< days since 1970-01-01 (RMC)
  double lat_deg = kNmeaUnset;
  double lon_deg = kNmeaUnset;
  double alt_msl_m = kNmeaUnset;    ///< GGA antenna altitude above mean sea level
  double geoid_sep_m = kNmeaUnset;  ///< GGA geoid separation
  double speed_mps = kNmeaUnset;    ///< RMC/VTG speed over ground
  double course_deg = kNmeaUnset;   ///< RMC/VTG course over ground, true, clockwise from north
  int quality = -1;                 ///< GGA fix quality 0..8; RMC: 0 (V) or 1 (A) or 2 (D mode)
  int satellites = -1;
  double hdop = kNmeaUnset;
  double pdop = kNmeaUnset;
  double vdop = kNmeaUnset;
  int fix_dim = 0;                  ///< GSA: 1 none, 2 2D, 3 3D
  double sigma_lat_m = kNmeaUnset;  ///< GST 1-sigma errors
  double sigma_lon_m = kNmeaUnset;
  double sigma_alt_m = kNmeaUnset;
  char mode = 0;  ///< RMC/VTG mode indicator (A autonomous, D differential, E estimated, N none)
};

struct NmeaParse {
  NmeaVerdict verdict = NmeaVerdict::unsupported;
  NmeaRecord record;
  const char* problem = "";  ///< what was wrong (static text), for bad_checksum/no_checksum/invalid
  int field = -1;            ///< the 1-based field index that was wrong, -1 when not a field
};

/// Parses one sentence from its '$' up to (not including) CR/LF. Does not allocate.
NmeaParse parse_nmea_sentence(std::string_view sentence);

/// "RMC field 3 (latitude): expected ddmm.mmmm in [0, 90]" style text for a failed parse.
std::string describe(const NmeaParse& p, std::string_view sentence);

struct NmeaCounts {
  std::uint64_t parsed = 0;
  std::uint64_t bad_checksum = 0;
  std::uint64_t no_checksum = 0;
  std::uint64_t unsupported = 0;
  std::uint64_t invalid = 0;
  std::uint64_t garbage_bytes = 0;  ///< bytes outside any sentence (binary noise)
  std::uint64_t comment_lines = 0;  ///< '#' lines of gpsd-style logs
  void add(NmeaVerdict v);
  std::uint64_t sentences() const {
    return parsed + bad_checksum + no_checksum + unsupported + invalid;
  }
};

/// Splits a byte stream into sentences. A sentence starts at '$' (or '!') and ends at CR/LF,
/// at the next '$' (spliced: the interrupted part is still handed on and fails its checksum),
/// at a non-printable byte, or at kMaxLength. Bytes outside a sentence are counted as garbage;
/// a line starting with '#' is a log comment. Holds at most one partial sentence; never
/// allocates.
class NmeaSplitter {
 public:
  static constexpr std::size_t kMaxLength = 160;  ///< NMEA says 82; 4.1 receivers exceed it

  /// Calls on_sentence(std::string_view) for each sentence completed by `bytes`.
  template <typename Fn>
  void feed(std::string_view bytes, Fn&& on_sentence) {
    for (const char c : bytes) {
      const auto u = static_cast<unsigned char>(c);
      if (state_ == State::comment) {
        if (c == '\n' || c == '\r') state_ = State::line_start;
        continue;
      }
      if (c == '$' || c == '!') {
        if (state_ == State::sentence) emit(on_sentence);
        state_ = State::sentence;
        len_ = 0;
        buf_[len_++] = c;
        continue;
      }
      if (state_ == State::sentence) {
        if (c == '\r' || c == '\n') {
          emit(on_sentence);
          state_ = State::line_start;
        } else if (u < 0x20 || u > 0x7e) {
          emit(on_sentence);
          state_ = State::garbage;
          ++garbage_bytes_;
        } else {
          buf_[len_++] = c;
          if (len_ == kMaxLength) {
            emit(on_sentence);
            state_ = State::garbage;
          }
        }
        continue;
      }
      if (c == '\r' || c == '\n') {
        state_ = State::line_start;
      } else if (c == '#' && state_ == State::line_start) {
        state_ = State::comment;
        ++comment_lines_;
      } else if (c != ' ' && c != '\t') {
        state_ = State::garbage;
        ++garbage_bytes_;
      }
    }
  }

  /// End of stream: hands on a last unterminated sentence.
  template <typename Fn>
  void finish(Fn&& on_sentence) {
    if (state_ == State::sentence) emit(on_sentence);
    state_ = State::line_start;
  }

  std::uint64_t garbage_bytes() const { return garbage_bytes_; }
  std::uint64_t comment_lines() const { return comment_lines_; }

 private:
  enum class State : std::uint8_t { line_start, sentence, garbage, comment };
  template <typename Fn>
  void emit(Fn& on_sentence) {
    if (len_ > 0) on_sentence(std::string_view(buf_.data(), len_));
    len_ = 0;
  }
  std::array<char, kMaxLength> buf_{};
  std::size_t len_ = 0;
  State state_ = State::line_start;
  std::uint64_t garbage_bytes_ = 0;
  std::uint64_t comment_lines_ = 0;
};

/// Writes "$<body>*HH" (the checksum over body) — the simulator and the tests use it.
std::string nmea_with_checksum(std::string_view body);

}  // namespace berann
