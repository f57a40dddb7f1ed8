#include <berann/input/dbc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <berann/core/file_io.hpp>
#include <berann/core/text_fields.hpp>
#include <berann/input/can_frame.hpp>

namespace berann {

namespace {

constexpr std::uint32_t kExtendedFlag = 0x80000000u;

// A cursor over one statement: identifiers, numbers, punctuation and quoted strings.
class Cursor {
 public:
  explicit Cursor(std::string_view s) : s_(s) {}
  void skip_space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\r' || s_[i_] == '\n'))
      ++i_;
  }
  bool done() {
    skip_space();
    return i_ >= s_.size();
  }
  bool eat(char c) {
    skip_space();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  char peek() {
    skip_space();
    return i_ < s_.size() ? s_[i_] : '\0';
  }
  // A run of characters up to whitespace or one of `stops`.
  std::string_view word(std::string_view stops = "") {
    skip_space();
    const std::size_t start = i_;
    while (i_ < s_.size() && s_[i_] != ' ' && s_[i_] != '\t' && s_[i_] != '\r' && s_[i_] != '\n' &&
           stops.find(s_[i_]) == std::string_view::npos)
      ++i_;
    return s_.substr(start, i_ - start);
  }
  std::optional<std::string_view> quoted() {
    if (!eat('"')) return std::nullopt;
    const std::size_t start = i_;
    while (i_ < s_.size() && s_[i_] != '"') ++i_;
    if (i_ >= s_.size()) return std::nullopt;
    return s_.substr(start, i_++ - start);
  }

 private:
  std::string_view s_;
  std::size_t i_ = 0;
};

// Parses " SG_ name [M|mN] : start|len@order sign (factor,offset) [min|max] "unit" receivers".
const char* parse_signal(Cursor& c, DbcSignal& s) {
  s.name = std::string(c.word(":"));
  if (s.name.empty()) return "expected a signal name";
  if (c.peek() != ':') {
    const std::string_view mux = c.word(":");
    if (mux == "M") {
      s.mux = DbcMux::multiplexer;
    } else if (mux.size() >= 2 && mux[0] == 'm') {
      // "m3" or "m3M" (extended multiplexing: a multiplexed multiplexer).
      std::string_view digits = mux.substr(1);
      if (digits.back() == 'M') {
        digits.remove_suffix(1);
        s.mux_is_multiplexer = true;
      }
      const auto v = text::to_int(digits);
      if (!v || *v < 0 || *v > std::numeric_limits<int>::max())
        return "expected the multiplexer indicator M or mN";
      s.mux = DbcMux::multiplexed;
      s.mux_value = static_cast<int>(*v);
    } else {
      return "expected ':' or a multiplexer indicator M or mN after the name";
    }
  }
  if (!c.eat(':')) return "expected ':' after the signal name";
  const auto start = text::to_int(c.word("|"));
  if (!start || !c.eat('|')) return "expected 'start|length@order sign'";
  const auto length = text::to_int(c.word("@"));
  if (!length || !c.eat('@')) return "expected 'start|length@order sign'";
  const std::string_view order_sign = c.word("(");
  if (order_sign.size() != 2 || (order_sign[0] != '0' && order_sign[0] != '1') ||
      (order_sign[1] != '+' && order_sign[1] != '-'))
    return "expected byte order 0 or 1 and sign + or - after '@'";
  // Checked before narrowing: a start bit of 2^32 + 5 is out of range, not bit 5.
  if (*length < 1 || *length > 64 || *start < 0 || *start > 511)
    return "expected a length of 1..64 bits and a start bit of 0..511";
  s.start_bit = static_cast<int>(*start);
  s.length = static_cast<int>(*length);
  s.little_endian = order_sign[0] == '1';
  s.is_signed = order_sign[1] == '-';
  if (!c.eat('(')) return "expected '(factor,offset)'";
  const auto factor = text::to_double(c.word(","));
  if (!factor || !c.eat(',')) return "expected '(factor,offset)'";
  const auto offset = text::to_double(c.word(")"));
  if (!offset || !c.eat(')')) return "expected '(factor,offset)'";
  if (!c.eat('[')) return "expected '[min|max]'";
  const auto min = text::to_double(c.word("|"));
  if (!min || !c.eat('|')) return "expected '[min|max]'";
  const auto max = text::to_double(c.word("]"));
  if (!max || !c.eat(']')) return "expected '[min|max]'";
  const auto unit = c.quoted();
  if (!unit) return "expected a quoted unit";
  s.factor = *factor;
  s.offset = *offset;
  s.min = *min;
  s.max = *max;
  s.unit = std::string(*unit);
  if (s.factor == 0.0) return "expected a non-zero factor";
  return nullptr;
}

// Whether `s` holds an odd number of '"': a line that opens (or closes) a quoted string that
// spans lines. Counted per line, so a statement over many lines costs linear time.
bool odd_quotes(std::string_view s) {
  std::size_t n = 0;
  for (const char ch : s) n += ch == '"';
  return n % 2 != 0;
}

// The (id, extended) key of a DBC message id, whose bit 31 flags an extended id; nullopt
// when the number does not fit the 32 bits (it would wrap onto another message).
std::optional<std::uint64_t> dbc_id_key(std::uint64_t raw) {
  if (raw > 0xFFFFFFFFu) return std::nullopt;
  const bool ext = (raw & kExtendedFlag) != 0;
  return can_id_key(static_cast<std::uint32_t>(raw & ~static_cast<std::uint64_t>(kExtendedFlag)),
                    ext);
}

constexpr const char* kIdTooLarge = "the message id is above 4294967295 (32 bits)";

}  // namespace

bool DbcSignal::in_range(double physical) const {
  if (!has_range()) return true;
  const double slack = std::abs(factor) * 0.5;
  return physical >= min - slack && physical <= max + slack;
}

const std::string* DbcSignal::value_name(std::int64_t raw) const {
  for (const auto& [v, n] : values)
    if (v == raw) return &n;
  return nullptr;
}

std::optional<std::int64_t> DbcSignal::value_of(std::string_view n) const {
  for (const auto& [v, label] : values)
    if (label == n) return v;
  return std::nullopt;
}

const DbcSignal* DbcMessage::signal(std::string_view n) const {
  for (const DbcSignal& s : signals)
    if (s.name == n) return &s;
  return nullptr;
}

const DbcMessage* DbcDatabase::message(std::uint32_t id, bool extended) const {
  const auto it = by_id_.find(can_id_key(id, extended));
  return it == by_id_.end() ? nullptr : &messages_[it->second];
}

const DbcMessage* DbcDatabase::message(std::string_view n) const {
  for (const DbcMessage& m : messages_)
    if (m.name == n) return &m;
  return nullptr;
}

Result<DbcDatabase> DbcDatabase::load(const std::string& path) {
  Result<std::string> text = read_text_file(path);
  if (!text.ok()) return text.error();
  return parse(*text, path);
}

Result<DbcDatabase> DbcDatabase::parse(std::string_view text, const std::string& name) {
  DbcDatabase db;
  int line_no = 0;
  DbcMessage* current = nullptr;
  auto warn = [&](int line, const std::string& what) {
    db.warnings_.push_back(name + ":" + std::to_string(line) + ": " + what);
  };
  auto find_signal = [&db](std::uint64_t id_key, std::string_view sig) -> DbcSignal* {
    const auto it = db.by_id_.find(id_key);
    if (it == db.by_id_.end()) return nullptr;
    for (DbcSignal& s : db.messages_[it->second].signals)
      if (s.name == sig) return &s;
    return nullptr;
  };
  auto handle = [&](std::string_view line) -> std::string {
    Cursor c(line);
    const std::string_view keyword = c.word(":");
    if (c.done()) return {};  // a bare keyword, as in the NS_ list
    if (keyword == "BO_") {
      const auto raw_id = text::to_uint(c.word());
      const std::string_view msg_name = c.word(":");
      if (!raw_id || msg_name.empty() || !c.eat(':')) {
        current = nullptr;
        return "BO_: expected 'BO_ <id> <name>: <dlc> <sender>'";
      }
      const auto dlc = text::to_int(c.word());
      if (!dlc || *dlc < 0 || *dlc > 64) {
        current = nullptr;
        return "BO_: expected a length of 0..64 bytes after ':'";
      }
      const std::optional<std::uint64_t> key = dbc_id_key(*raw_id);
      if (!key) {
        current = nullptr;
        return std::string("BO_: ") + kIdTooLarge;
      }
      DbcMessage m;
      const std::uint64_t k = *key;
      m.extended = (k >> 32) != 0;
      m.id = static_cast<std::uint32_t>(k & 0xFFFFFFFFu);
      m.name = std::string(msg_name);
      m.dlc = static_cast<int>(*dlc);
      if (db.by_id_.count(k) != 0) {
        current = nullptr;
        return "BO_: a message with this id was already defined (the later one is skipped)";
      }
      db.by_id_[k] = db.messages_.size();
      db.messages_.push_back(std::move(m));
      current = &db.messages_.back();
      return {};
    }
    if (keyword == "SG_") {
      if (current == nullptr) return "SG_: outside a valid BO_ message (skipped)";
      DbcSignal s;
      if (const char* problem = parse_signal(c, s))
        return std::string("SG_ ") + s.name + ": " + problem;
      if (s.mux == DbcMux::multiplexer) {
        if (current->multiplexer >= 0) current->extended_multiplexing = true;  // a second M
        current->multiplexer = static_cast<int>(current->signals.size());
      }
      if (s.mux_is_multiplexer) current->extended_multiplexing = true;
      current->signals.push_back(std::move(s));
      return {};
    }
    current = keyword.empty() ? current : nullptr;
    if (keyword == "VAL_") {
      const auto raw_id = text::to_uint(c.word());
      const std::string_view sig = c.word();
      if (!raw_id || sig.empty())
        return "VAL_: expected 'VAL_ <id> <signal> <value> \"<name>\" ... ;'";
      const std::optional<std::uint64_t> key = dbc_id_key(*raw_id);
      if (!key) return std::string("VAL_: ") + kIdTooLarge;
      DbcSignal* s = find_signal(*key, sig);
      if (s == nullptr)
        return "VAL_: names " + std::to_string(*raw_id) + " " + std::string(sig) +
               ", a message or signal that no BO_/SG_ defines";
      while (!c.done() && c.peek() != ';') {
        const auto v = text::to_int(c.word());
        const auto label = c.quoted();
        if (!v || !label) return "VAL_: expected pairs of an integer and a quoted name";
        s->values.emplace_back(*v, std::string(*label));
      }
      return {};
    }
    if (keyword == "SG_MUL_VAL_") {
      // Extended multiplexing: which multiplexer selects a signal. Not decoded; the message's
      // multiplexed signals are skipped rather than decoded against the wrong selector.
      const auto raw_id = text::to_uint(c.word());
      if (!raw_id)
        return "SG_MUL_VAL_: expected 'SG_MUL_VAL_ <id> <signal> <multiplexer> <ranges>;'";
      const std::optional<std::uint64_t> key = dbc_id_key(*raw_id);
      if (!key) return std::string("SG_MUL_VAL_: ") + kIdTooLarge;
      const auto it = db.by_id_.find(*key);
      if (it != db.by_id_.end()) db.messages_[it->second].extended_multiplexing = true;
      return {};
    }
    if (keyword == "SIG_VALTYPE_") {
      const auto raw_id = text::to_uint(c.word());
      const std::string_view sig = c.word(":");
      if (!raw_id) return "SIG_VALTYPE_: expected 'SIG_VALTYPE_ <id> <signal> : <1|2>;'";
      const std::optional<std::uint64_t> key = dbc_id_key(*raw_id);
      if (!key) return std::string("SIG_VALTYPE_: ") + kIdTooLarge;
      if (DbcSignal* s = find_signal(*key, sig)) s->is_float = true;
      return {};
    }
    return {};  // every other statement is skipped on purpose
  };
  // Reads the statements from byte `pos` (line `line_no` + 1) to the end; a statement whose
  // quoted string spans lines is gathered first. Returns where the line after an unclosed
  // statement's first one starts, or nullopt when every quoted string closed.
  std::size_t statement_next = 0;
  auto read_from = [&](std::size_t pos) -> std::optional<std::size_t> {
    std::string statement;
    int statement_line = 0;
    while (pos <= text.size()) {
      const std::size_t eol = std::min(text.find('\n', pos), text.size());
      const std::string_view raw_line = text.substr(pos, eol - pos);
      pos = eol + 1;
      ++line_no;
      if (!statement.empty()) {
        statement += '\n';
        statement += raw_line;
        if (!odd_quotes(raw_line)) continue;
        if (const std::string problem = handle(statement); !problem.empty())
          warn(statement_line, problem);
        statement.clear();
        continue;
      }
      const std::string_view line = text::trim(raw_line);
      if (line.empty()) continue;
      if (odd_quotes(line)) {
        statement = std::string(line);
        statement_line = line_no;
        statement_next = pos;
        continue;
      }
      if (const std::string problem = handle(line); !problem.empty()) warn(line_no, problem);
    }
    if (statement.empty()) return std::nullopt;
    warn(statement_line,
         "a quoted string opens here and never closes; the statement is skipped and the lines "
         "after it are read on their own");
    line_no = statement_line;
    return statement_next;
  };
  // An unclosed string would swallow the rest of the file: the lines after its first one are
  // read again (their own quotes pair up, so this repeats at most once; each pass is linear).
  std::optional<std::size_t> resume = read_from(0);
  while (resume) resume = read_from(*resume);
  if (db.messages_.empty())
    return Error{name + ": no BO_ message found (expected a DBC file with 'BO_ <id> <name>: ...')"};
  return db;
}

namespace {

// Visits the payload bit positions of a signal from its most significant bit down.
template <typename Fn>
bool for_each_bit_msb_first(const DbcSignal& s, std::size_t len, Fn&& fn) {
  const int bits = static_cast<int>(len) * 8;
  if (s.little_endian) {
    const int last = s.start_bit + s.length - 1;
    if (last >= bits) return false;
    for (int pos = last; pos >= s.start_bit; --pos) fn(pos);
    return true;
  }
  // Motorola: the start bit is the MSB; walk down within a byte, then to the next byte's bit 7.
  int pos = s.start_bit;
  for (int i = 0; i < s.length; ++i) {
    if (pos < 0 || pos >= bits) return false;
    fn(pos);
    pos = (pos % 8 == 0) ? pos + 15 : pos - 1;
  }
  return true;
}

}  // namespace

std::optional<std::uint64_t> extract_raw(const DbcSignal& s, const std::uint8_t* data,
                                         std::size_t len) {
  std::uint64_t v = 0;
  const bool fits = for_each_bit_msb_first(
      s, len, [&](int pos) { v = (v << 1) | ((data[pos / 8] >> (pos % 8)) & 1u); });
  if (!fits) return std::nullopt;
  return v;
}

std::int64_t raw_to_integer(const DbcSignal& s, std::uint64_t raw) {
  if (!s.is_signed || s.length == 64) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign = 1ull << (s.length - 1);
  if ((raw & sign) == 0) return static_cast<std::int64_t>(raw);
  return static_cast<std::int64_t>(raw | ~((sign << 1) - 1));
}

std::optional<double> decode_signal(const DbcMessage& m, const DbcSignal& s,
                                    const std::uint8_t* data, std::size_t len) {
  if (s.is_float) return std::nullopt;
  if (s.mux == DbcMux::multiplexed) {
    if (m.multiplexer < 0 || m.extended_multiplexing) return std::nullopt;
    const DbcSignal& mux = m.signals[static_cast<std::size_t>(m.multiplexer)];
    const auto sel = extract_raw(mux, data, len);
    if (!sel || raw_to_integer(mux, *sel) != s.mux_value) return std::nullopt;
  }
  const auto raw = extract_raw(s, data, len);
  if (!raw) return std::nullopt;
  return static_cast<double>(raw_to_integer(s, *raw)) * s.factor + s.offset;
}

bool encode_signal(const DbcSignal& s, double physical, std::uint8_t* data, std::size_t len) {
  if (s.is_float || !std::isfinite(physical)) return false;
  const double wanted = std::round((physical - s.offset) / s.factor);
  if (std::isnan(wanted)) return false;
  // Clamp in the integer domain: 2^64 - 1 (or 2^63 - 1) is not a double, and converting the
  // double it rounds to would overflow. `bound` (a power of two) is exact.
  const int magnitude_bits = s.is_signed ? s.length - 1 : s.length;
  const double bound = std::ldexp(1.0, magnitude_bits);
  const std::uint64_t top = magnitude_bits == 64 ? ~0ull : (1ull << magnitude_bits) - 1;
  bool clamped = true;
  std::uint64_t raw = 0;
  if (wanted >= bound) {
    raw = top;  // the largest value: 2^bits - 1
  } else if (wanted < (s.is_signed ? -bound : 0.0)) {
    raw = s.is_signed ? ~top : 0;  // the smallest: -2^bits, two's complement
  } else {
    clamped = false;
    raw = s.is_signed ? static_cast<std::uint64_t>(static_cast<std::int64_t>(wanted))
                      : static_cast<std::uint64_t>(wanted);
  }
  int i = s.length - 1;
  const bool fits = for_each_bit_msb_first(s, len, [&](int pos) {
    const auto mask = static_cast<std::uint8_t>(1u << (pos % 8));
    if ((raw >> i) & 1u) {
      data[pos / 8] = static_cast<std::uint8_t>(data[pos / 8] | mask);
    } else {
      data[pos / 8] = static_cast<std::uint8_t>(data[pos / 8] & ~mask);
    }
    --i;
  });
  return fits && !clamped;
}

}  // namespace berann
