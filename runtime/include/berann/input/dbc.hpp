/// @file
/// DBC files, the subset real DBCs use: BO_ messages, SG_ signals (start bit, length, Intel or
/// Motorola byte order, signed, factor/offset, min/max, unit, multiplexer M and multiplexed mN),
/// VAL_ value tables, SIG_VALTYPE_ (float signals are marked and not decoded). Everything else
/// (CM_, BA_*, BU_, VAL_TABLE_, ...) is skipped, multi-line strings included. Extended
/// multiplexing (mNM, SG_MUL_VAL_) is recognised, not decoded: those messages' multiplexed
/// signals decode to nothing.
/// Decoding and encoding of signals from/to payload bytes live here too. It does not know
/// which signal means what: the vehicle profile says that.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <berann/core/result.hpp>

namespace berann {

enum class DbcMux : std::uint8_t { none, multiplexer, multiplexed };

struct DbcSignal {
  std::string name;
  int start_bit = 0;
  int length = 1;
  bool little_endian = true;  ///< '@1' Intel; '@0' Motorola (start bit is the MSB)
  bool is_signed = false;
  bool is_float = false;  ///< SIG_VALTYPE_: not decoded
  double factor = 1.0;
  double offset = 0.0;
  double min = 0.0;
  double max = 0.0;
  std::string unit;
  DbcMux mux = DbcMux::none;
  int mux_value = -1;               ///< for multiplexed signals
  bool mux_is_multiplexer = false;  ///< "mNM": multiplexed and itself a multiplexer (extended)
  std::vector<std::pair<std::int64_t, std::string>> values;  ///< VAL_ table (raw -> name)

  bool has_range() const { return max > min; }
  bool in_range(double physical) const;
  /// The VAL_ name of a raw value, or nullptr when the table does not list it.
  const std::string* value_name(std::int64_t raw) const;
  /// The raw value a VAL_ name stands for.
  std::optional<std::int64_t> value_of(std::string_view name) const;
};

struct DbcMessage {
  std::uint32_t id = 0;  ///< without the extended flag
  bool extended = false;
  std::string name;
  int dlc = 8;
  std::vector<DbcSignal> signals;
  int multiplexer = -1;  ///< index of the multiplexer signal, -1 if none
  /// Extended multiplexing (a second multiplexer, an mNM signal or SG_MUL_VAL_): its
  /// multiplexed signals are not decoded (decode_signal gives nullopt), the rest are.
  bool extended_multiplexing = false;

  const DbcSignal* signal(std::string_view name) const;
};

class DbcDatabase {
 public:
  static Result<DbcDatabase> parse(std::string_view text, const std::string& name_for_errors);
  static Result<DbcDatabase> load(const std::string& path);

  const std::vector<DbcMessage>& messages() const { return messages_; }
  const DbcMessage* message(std::uint32_t id, bool extended) const;
  const DbcMessage* message(std::string_view name) const;
  /// Lines that were understood as a known statement but malformed (skipped, counted).
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::vector<DbcMessage> messages_;
  std::unordered_map<std::uint64_t, std::size_t> by_id_;
  std::vector<std::string> warnings_;
};

/// The raw bits of a signal, or nullopt when the signal does not fit a payload of `len` bytes.
std::optional<std::uint64_t> extract_raw(const DbcSignal& s, const std::uint8_t* data,
                                         std::size_t len);
/// Raw bits to the signed or unsigned integer the signal stands for.
std::int64_t raw_to_integer(const DbcSignal& s, std::uint64_t raw);
/// The physical value, or nullopt when it does not fit the payload, is a float signal, or is a
/// multiplexed signal whose multiplexer currently selects another group (or of a message with
/// extended multiplexing, which is skipped).
std::optional<double> decode_signal(const DbcMessage& m, const DbcSignal& s,
                                    const std::uint8_t* data, std::size_t len);
/// Writes the physical value (rounded, clamped to the raw range) into the payload. Returns
/// false when the signal does not fit `len` bytes or the value had to be clamped.
bool encode_signal(const DbcSignal& s, double physical, std::uint8_t* data, std::size_t len);

}  // namespace berann
