/// @file
/// JsonReader: checked, typed reads of one parsed JSON document, shared by every JSON file
/// Berann reads (presets, vehicle profiles, scene packs, GeoJSON routes, CityJSON).
/// A JsonValue is a cursor: one value (or its absence) and its JSON path, e.g.
/// `presets[0].curve[2]` or `CityObjects["NL.Pand.1"].type`. A read that finds a missing member,
/// a wrong type, a fraction where an integer belongs or a number out of its bounds records
/// "file: path: reason" in the reader and returns a neutral value (0 clamped into the bounds,
/// "", false); only the first error is kept, so a consumer reads everything, then checks
/// failed() once. Items that a consumer skips when they are bad (a route point, a CityJSON
/// object) are read between begin_item() and end_item(), which hands back the item's error.
/// It never throws on any input and never serialises a value (messages show kinds, numbers and
/// strings clipped to 40 characters), so deeply nested input is safe. It does not validate
/// schemas, report unknown members or write JSON.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <berann/core/result.hpp>

namespace berann {

class JsonReader;
struct JsonMember;

/// One (name, value) pair of an enumeration table: {"park", Gear::park}.
template <typename E>
struct JsonName {
  const char* name;
  E value;
};

class JsonValue {
 public:
  static constexpr double kLowest = std::numeric_limits<double>::lowest();
  static constexpr double kHighest = std::numeric_limits<double>::max();
  static constexpr std::size_t kAnySize = std::numeric_limits<std::size_t>::max();

  JsonValue(const nlohmann::json* value, std::string path, JsonReader& reader)
      : value_(value), path_(std::move(path)), reader_(&reader) {}

  const std::string& path() const { return path_; }
  bool present() const { return value_ != nullptr; }
  /// The value itself, for what the reads below do not cover; nullptr when absent.
  const nlohmann::json* raw() const { return value_; }
  /// Kind tests; they never fail.
  bool is_object() const { return value_ != nullptr && value_->is_object(); }
  bool is_array() const { return value_ != nullptr && value_->is_array(); }
  bool is_string() const { return value_ != nullptr && value_->is_string(); }
  bool is_number() const { return value_ != nullptr && value_->is_number(); }
  bool is_boolean() const { return value_ != nullptr && value_->is_boolean(); }

  /// A member or an element; absent when there is none. Fails when this value is present but
  /// not an object (not an array).
  JsonValue operator[](std::string_view key) const;
  JsonValue operator[](std::size_t index) const;
  /// The elements of an array, the members of an object, else 0; never fails.
  std::size_t size() const;
  /// The members in key order; fails unless this is an object.
  std::vector<JsonMember> members() const;

  /// Kind checks: false (and an error) unless this is an object; the size of the array, or 0
  /// (and an error) unless this is an array of [min, max] elements.
  bool object() const;
  std::size_t array() const { return array(0, kAnySize); }
  std::size_t array(std::size_t count) const { return array(count, count); }
  std::size_t array(std::size_t min, std::size_t max) const;

  /// Required reads: missing, the wrong kind or out of bounds is an error.
  double number(double lo = kLowest, double hi = kHighest) const;  ///< finite, in [lo, hi]
  template <typename T>
  T integer(T lo = std::numeric_limits<T>::min(), T hi = std::numeric_limits<T>::max()) const;
  std::string string() const;
  bool boolean() const;
  template <typename E, std::size_t N>
  std::optional<E> enumeration(const JsonName<E> (&table)[N]) const;
  /// An array of exactly N numbers in [lo, hi].
  template <std::size_t N>
  std::array<double, N> numbers(double lo = kLowest, double hi = kHighest) const;
  glm::dvec2 vec2() const;
  glm::dvec3 vec3() const;

  /// Optional reads: absent gives the fallback; present is read (and checked) as above.
  double optional_number(double fallback, double lo = kLowest, double hi = kHighest) const {
    return present() ? number(lo, hi) : fallback;
  }
  template <typename T>
  T optional_integer(T fallback, T lo = std::numeric_limits<T>::min(),
                     T hi = std::numeric_limits<T>::max()) const {
    return present() ? integer<T>(lo, hi) : fallback;
  }
  std::string optional_string(std::string fallback = {}) const {
    return present() ? string() : fallback;
  }
  bool optional_boolean(bool fallback) const { return present() ? boolean() : fallback; }

  /// Records an error at this path: "reason", or "missing" / "expected WHAT, found a string".
  void fail(std::string_view reason) const;
  void expected(std::string_view what) const;
  /// "file: path: reason", for a consumer's own warnings; records nothing.
  std::string message(std::string_view reason) const;
  /// Whether the reader has an error (inside an item: the item has one).
  bool failed() const;

 private:
  std::int64_t signed_integer(std::int64_t lo, std::int64_t hi) const;
  std::uint64_t unsigned_integer(std::uint64_t lo, std::uint64_t hi) const;
  std::size_t choice(std::span<const std::string_view> names) const;  ///< names.size(): failed

  const nlohmann::json* value_;
  std::string path_;
  JsonReader* reader_;
};

struct JsonMember {
  std::string_view key;  ///< points into the document
  JsonValue value;
};

class JsonReader {
 public:
  /// `source` names the input in messages (a file path).
  explicit JsonReader(std::string source) : source_(std::move(source)) {}
  JsonReader(const JsonReader&) = delete;
  JsonReader& operator=(const JsonReader&) = delete;

  /// The document in `text`; when it is not JSON, a discarded value and the error
  /// "source: not valid JSON (parse error at line 1, column 5: ...)".
  nlohmann::json parse(std::string_view text);
  /// A cursor on `document` (which must outlive it), at the empty path.
  JsonValue root(const nlohmann::json& document) { return JsonValue(&document, "", *this); }
  JsonValue root(const nlohmann::json&& document) = delete;

  const std::string& source() const { return source_; }
  bool failed() const { return error_.has_value() || item_error_.has_value(); }
  Status status() const;
  Error error() const;  ///< the first error; only when failed()
  /// Keeps "source: path: reason" ("source: reason" at the empty path) unless an error is kept.
  void fail(std::string_view path, std::string_view reason);
  std::string message(std::string_view path, std::string_view reason) const;

  /// Between these two, errors belong to the item: they do not fail the document, and
  /// end_item() returns the item's first one (nullopt when the item read cleanly).
  void begin_item();
  std::optional<Error> end_item();

  /// For messages: a string in quotes, clipped to about 40 characters; a number in its
  /// shortest form (1e+30, 0.1, 42).
  static std::string quoted(std::string_view text);
  static std::string number_text(double value);

 private:
  std::string source_;
  std::optional<std::string> error_;
  bool in_item_ = false;
  std::optional<std::string> item_error_;
};

template <typename T>
T JsonValue::integer(T lo, T hi) const {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>, "integer<T>: an integer type");
  if constexpr (std::is_signed_v<T>) {
    return static_cast<T>(signed_integer(lo, hi));
  } else {
    return static_cast<T>(unsigned_integer(lo, hi));
  }
}

template <typename E, std::size_t N>
std::optional<E> JsonValue::enumeration(const JsonName<E> (&table)[N]) const {
  std::array<std::string_view, N> names;
  for (std::size_t i = 0; i < N; ++i) names[i] = table[i].name;
  const std::size_t i = choice(names);
  if (i == N) return std::nullopt;
  return table[i].value;
}

template <std::size_t N>
std::array<double, N> JsonValue::numbers(double lo, double hi) const {
  std::array<double, N> out{};
  if (array(N) == N) {
    for (std::size_t i = 0; i < N; ++i) out[i] = (*this)[i].number(lo, hi);
  }
  return out;
}

}  // namespace berann
