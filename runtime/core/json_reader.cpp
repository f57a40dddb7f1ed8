#include <berann/core/json_reader.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <utility>

namespace berann {

namespace {

using nlohmann::json;

constexpr std::size_t kShownChars = 40;

const char* kind_of(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "a number";
    default:
      return "a value";  // binary, discarded
  }
}

// At most `max` bytes of `text`, cut at a UTF-8 character boundary, "..." when cut; control
// characters become '?'.
std::string clipped(std::string_view text, std::size_t max) {
  std::size_t end = std::min(text.size(), max);
  if (end < text.size()) {
    while (end > 0 && (static_cast<unsigned char>(text[end]) & 0xC0) == 0x80) --end;
  }
  std::string out(text.substr(0, end));
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) c = '?';
  }
  if (end < text.size()) out += "...";
  return out;
}

std::string number_of(const json& j) {
  if (j.is_number_unsigned()) return std::to_string(j.get<std::uint64_t>());
  if (j.is_number_integer()) return std::to_string(j.get<std::int64_t>());
  return JsonReader::number_text(j.get<double>());
}

bool is_identifier(std::string_view key) {
  if (key.empty() || (key[0] >= '0' && key[0] <= '9')) return false;
  return std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::string member_path(const std::string& path, std::string_view key) {
  if (is_identifier(key)) return path.empty() ? std::string(key) : path + "." + std::string(key);
  return path + "[" + JsonReader::quoted(key) + "]";
}

// "must be in [lo, hi]"; for numbers, "must be >= lo" / "<= hi" when the other side is open.
std::string bounds_text(double lo, double hi) {
  const auto text = JsonReader::number_text;
  if (lo == JsonValue::kLowest && hi != JsonValue::kHighest) return "must be <= " + text(hi);
  if (lo != JsonValue::kLowest && hi == JsonValue::kHighest) return "must be >= " + text(lo);
  return "must be in [" + text(lo) + ", " + text(hi) + "]";
}

template <typename I>
std::string bounds_text(I lo, I hi) {
  return "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

// The integral number `j` as an I; nullopt when it does not fit.
template <typename I>
std::optional<I> to_integer(const json& j) {
  if (j.is_number_unsigned()) {
    const auto u = j.get<std::uint64_t>();
    if (!std::in_range<I>(u)) return std::nullopt;
    return static_cast<I>(u);
  }
  if (j.is_number_integer()) {
    const auto s = j.get<std::int64_t>();
    if (!std::in_range<I>(s)) return std::nullopt;
    return static_cast<I>(s);
  }
  // 2^63 and 2^64 are exact doubles; I's maximum is not.
  constexpr double kEnd = std::is_signed_v<I> ? 9223372036854775808.0 : 18446744073709551616.0;
  constexpr double kBegin = std::is_signed_v<I> ? -kEnd : 0.0;
  const double d = j.get<double>();
  if (!(d >= kBegin && d < kEnd)) return std::nullopt;
  return static_cast<I>(d);
}

template <typename I>
I read_integer(const JsonValue& v, I lo, I hi) {
  BERANN_CHECK(lo <= hi, "JsonValue::integer(): lo above hi");
  const I fallback = std::clamp(I{0}, lo, hi);
  const json* j = v.raw();
  if (j == nullptr || !j->is_number()) {
    v.expected("an integer");
    return fallback;
  }
  if (j->is_number_float()) {
    const double d = j->get<double>();
    if (!std::isfinite(d) || std::trunc(d) != d) {
      v.fail("expected an integer, found " + number_of(*j));
      return fallback;
    }
  }
  const std::optional<I> i = to_integer<I>(*j);
  if (!i || *i < lo || *i > hi) {
    v.fail(bounds_text(lo, hi) + ", found " + number_of(*j));
    return fallback;
  }
  return *i;
}

// Records the first parse error (nlohmann's DOM parser without exceptions only says "discarded").
class ParseErrorSax final : public nlohmann::json_sax<json> {
 public:
  std::string what;

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    // "[json.exception.parse_error.101] parse error at line 1, column 5: ..."
    const std::string_view text = e.what();
    const std::size_t bracket = text.find("] ");
    what = clipped(bracket == std::string_view::npos ? text : text.substr(bracket + 2), 160);
    return false;
  }
};

}  // namespace

// ---- JsonValue ----------------------------------------------------------------------------

JsonValue JsonValue::operator[](std::string_view key) const {
  std::string path = member_path(path_, key);
  if (value_ == nullptr) return JsonValue(nullptr, std::move(path), *reader_);
  if (!value_->is_object()) {
    expected("an object");
    return JsonValue(nullptr, std::move(path), *reader_);
  }
  const auto it = value_->find(key);
  return JsonValue(it == value_->end() ? nullptr : &*it, std::move(path), *reader_);
}

JsonValue JsonValue::operator[](std::size_t index) const {
  std::string path = path_ + "[" + std::to_string(index) + "]";
  if (value_ == nullptr) return JsonValue(nullptr, std::move(path), *reader_);
  if (!value_->is_array()) {
    expected("an array");
    return JsonValue(nullptr, std::move(path), *reader_);
  }
  const json* element = index < value_->size() ? &(*value_)[index] : nullptr;
  return JsonValue(element, std::move(path), *reader_);
}

std::size_t JsonValue::size() const {
  return value_ != nullptr && (value_->is_array() || value_->is_object()) ? value_->size() : 0;
}

std::vector<JsonMember> JsonValue::members() const {
  std::vector<JsonMember> out;
  if (!object()) return out;
  out.reserve(value_->size());
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    out.push_back({it.key(), JsonValue(&*it, member_path(path_, it.key()), *reader_)});
  }
  return out;
}

bool JsonValue::object() const {
  if (is_object()) return true;
  expected("an object");
  return false;
}

std::size_t JsonValue::array(std::size_t min, std::size_t max) const {
  if (!is_array()) {
    expected("an array");
    return 0;
  }
  const std::size_t n = value_->size();
  if (n >= min && n <= max) return n;
  const auto values = [](std::size_t k) {
    return std::to_string(k) + (k == 1 ? " value" : " values");
  };
  const std::string want = min == max        ? values(min)
                           : max == kAnySize ? "at least " + values(min)
                                             : std::to_string(min) + " to " + values(max);
  fail("expected " + want + ", found " + std::to_string(n));
  return 0;
}

double JsonValue::number(double lo, double hi) const {
  BERANN_CHECK(lo <= hi, "JsonValue::number(): lo above hi");
  const double fallback = std::clamp(0.0, lo, hi);
  if (!is_number()) {
    expected("a number");
    return fallback;
  }
  const double v = value_->get<double>();
  if (!std::isfinite(v)) {  // not from parsed text (JSON has no NaN), only built documents
    fail("expected a finite number");
    return fallback;
  }
  if (v < lo || v > hi) {
    fail(bounds_text(lo, hi) + ", found " + number_of(*value_));
    return fallback;
  }
  return v;
}

std::int64_t JsonValue::signed_integer(std::int64_t lo, std::int64_t hi) const {
  return read_integer(*this, lo, hi);
}

std::uint64_t JsonValue::unsigned_integer(std::uint64_t lo, std::uint64_t hi) const {
  return read_integer(*this, lo, hi);
}

std::string JsonValue::string() const {
  if (!is_string()) {
    expected("a string");
    return {};
  }
  return value_->get<std::string>();
}

bool JsonValue::boolean() const {
  if (!is_boolean()) {
    expected("a boolean");
    return false;
  }
  return value_->get<bool>();
}

std::size_t JsonValue::choice(std::span<const std::string_view> names) const {
  if (is_string()) {
    const std::string& s = value_->get_ref<const std::string&>();
    const auto it = std::find(names.begin(), names.end(), s);
    if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
  }
  if (value_ == nullptr) {
    fail("missing");
    return names.size();
  }
  std::string text = "expected one of ";
  for (std::size_t i = 0; i < names.size(); ++i) {
    text += (i == 0 ? "" : ", ") + std::string(names[i]);
  }
  text += ", found ";
  text += is_string() ? JsonReader::quoted(value_->get_ref<const std::string&>())
                      : std::string(kind_of(*value_));
  fail(text);
  return names.size();
}

glm::dvec2 JsonValue::vec2() const {
  const auto v = numbers<2>();
  return {v[0], v[1]};
}

glm::dvec3 JsonValue::vec3() const {
  const auto v = numbers<3>();
  return {v[0], v[1], v[2]};
}

void JsonValue::fail(std::string_view reason) const {
  reader_->fail(path_, reason);
}

void JsonValue::expected(std::string_view what) const {
  if (value_ == nullptr) return fail("missing");
  fail("expected " + std::string(what) + ", found " + kind_of(*value_));
}

std::string JsonValue::message(std::string_view reason) const {
  return reader_->message(path_, reason);
}

bool JsonValue::failed() const {
  return reader_->failed();
}

// ---- JsonReader ---------------------------------------------------------------------------

nlohmann::json JsonReader::parse(std::string_view text) {
  json document = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded()) {
    ParseErrorSax sax;
    (void)json::sax_parse(text.begin(), text.end(), &sax);
    fail("", sax.what.empty() ? "not valid JSON" : "not valid JSON (" + sax.what + ")");
  }
  return document;
}

Status JsonReader::status() const {
  BERANN_CHECK(!in_item_, "JsonReader::status() inside an item");
  if (error_) return Error{*error_};
  return ok_status();
}

Error JsonReader::error() const {
  BERANN_CHECK(failed(), "JsonReader::error() without an error");
  return Error{error_ ? *error_ : *item_error_};
}

void JsonReader::fail(std::string_view path, std::string_view reason) {
  std::optional<std::string>& kept = in_item_ ? item_error_ : error_;
  if (!kept) kept = message(path, reason);
}

std::string JsonReader::message(std::string_view path, std::string_view reason) const {
  std::string out = source_ + ": ";
  if (!path.empty()) out.append(path).append(": ");
  return out.append(reason);
}

void JsonReader::begin_item() {
  BERANN_CHECK(!in_item_, "JsonReader items do not nest");
  in_item_ = true;
  item_error_.reset();
}

std::optional<Error> JsonReader::end_item() {
  BERANN_CHECK(in_item_, "JsonReader::end_item() without begin_item()");
  in_item_ = false;
  std::optional<Error> out;
  if (item_error_) out = Error{std::move(*item_error_)};
  item_error_.reset();
  return out;
}

std::string JsonReader::quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : clipped(text, kShownChars)) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string JsonReader::number_text(double value) {
  // The shortest digits that read back as `value`: fixed from 1e-5 to 1e15 (1000000, 0.0001),
  // else scientific (1e+30).
  const double a = std::fabs(value);
  const auto format = a == 0.0 || (a >= 1e-5 && a < 1e15) ? std::chars_format::fixed
                                                          : std::chars_format::scientific;
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value, format);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

}  // namespace berann
