#include <berann/input/candump.hpp>

#include <cstdio>

#include <berann/core/file_io.hpp>
#include <berann/core/text_fields.hpp>

namespace berann {

namespace {

constexpr std::uint32_t kErrorFlag = 0x20000000u;

Error line_error(const char* what, std::string_view line) {
  return Error{std::string(what) + " in \"" + std::string(line.substr(0, 80)) + "\""};
}

// Hex payload "DEADBEEF" (optionally with '.' separators as some tools write) into data.
bool parse_payload(std::string_view hex, std::size_t max_len, CanFrame& f) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < hex.size();) {
    if (hex[i] == '.') {
      ++i;
      continue;
    }
    if (i + 1 >= hex.size() || n == max_len) return false;
    const int hi = text::hex_digit(hex[i]);
    const int lo = text::hex_digit(hex[i + 1]);
    if (hi < 0 || lo < 0) return false;
    f.data[n++] = static_cast<std::uint8_t>(hi * 16 + lo);
    i += 2;
  }
  f.len = static_cast<std::uint8_t>(n);
  return true;
}

}  // namespace

Result<CandumpLine> parse_candump_line(std::string_view line) {
  line = text::trim(line);
  CandumpLine out;
  if (line.size() < 4 || line[0] != '(') return line_error("expected '(seconds.micros)'", line);
  const std::size_t close = line.find(')');
  if (close == std::string_view::npos) return line_error("expected ')' after the time", line);
  const auto t = text::to_double(line.substr(1, close - 1));
  if (!t || *t < 0.0) return line_error("time: expected non-negative seconds", line);
  out.time_s = *t;
  std::string_view rest = text::trim(line.substr(close + 1));
  const std::size_t space = rest.find(' ');
  if (space == std::string_view::npos || space == 0)
    return line_error("expected an interface name and a frame", line);
  out.interface = rest.substr(0, space);
  std::string_view frame = text::trim(rest.substr(space + 1));
  const std::size_t hash = frame.find('#');
  if (hash == std::string_view::npos) return line_error("frame: expected 'id#data'", line);
  const std::string_view id_text = frame.substr(0, hash);
  const auto id = text::to_uint(id_text, 16);
  if (!id || (id_text.size() != 3 && id_text.size() != 8))
    return line_error("id: expected 3 (standard) or 8 (extended) hex digits", line);
  CanFrame& f = out.frame;
  f.extended = id_text.size() == 8;
  f.error = f.extended && (*id & kErrorFlag) != 0;
  f.id = static_cast<std::uint32_t>(*id & (f.extended ? 0x1FFFFFFFu : 0x7FFu));
  if (!f.extended && *id > 0x7FF) return line_error("id: standard id above 0x7FF", line);
  std::string_view payload = frame.substr(hash + 1);
  if (!payload.empty() && payload[0] == '#') {
    // CAN FD: '##' then one flags nibble, then up to 64 bytes.
    f.fd = true;
    if (payload.size() < 2) return line_error("CAN FD: expected a flags digit after '##'", line);
    const int flags = text::hex_digit(payload[1]);
    if (flags < 0) return line_error("CAN FD: expected a hex flags digit after '##'", line);
    f.fd_flags = static_cast<std::uint8_t>(flags);
    if (!parse_payload(payload.substr(2), 64, f))
      return line_error("CAN FD data: expected up to 64 hex byte pairs", line);
    return out;
  }
  if (!payload.empty() && (payload[0] == 'R' || payload[0] == 'r')) {
    f.rtr = true;
    if (payload.size() >= 2) {
      const int dlc = text::hex_digit(payload[1]);
      if (dlc < 0 || dlc > 8 || payload.size() > 2)
        return line_error("RTR: expected R or R0..R8", line);
      f.len = static_cast<std::uint8_t>(dlc);
    }
    return out;
  }
  // Classic frames may carry a "_X" raw length code (9..F) after the data.
  if (const std::size_t us = payload.find('_'); us != std::string_view::npos) {
    if (us + 2 != payload.size() || text::hex_digit(payload[us + 1]) < 9)
      return line_error("data: expected '_9'..'_F' as the length code suffix", line);
    payload = payload.substr(0, us);
  }
  if (!parse_payload(payload, 8, f))
    return line_error("data: expected up to 8 hex byte pairs", line);
  return out;
}

std::string format_candump_line(double time_s, std::string_view interface, const CanFrame& f) {
  std::string s = "(";
  text::append_fixed(s, time_s, 6);
  s += ") ";
  s += interface;
  char id[16];
  if (f.extended || f.error) {
    std::snprintf(id, sizeof id, " %08X", f.id | (f.error ? kErrorFlag : 0u));
  } else {
    std::snprintf(id, sizeof id, " %03X", f.id);
  }
  s += id;
  s += '#';
  static constexpr char kHex[] = "0123456789ABCDEF";
  if (f.fd) {
    s += '#';
    s += kHex[f.fd_flags & 0xF];
  } else if (f.rtr) {
    s += 'R';
    if (f.len > 0) s += kHex[f.len & 0xF];
    return s;
  }
  for (std::size_t i = 0; i < f.len; ++i) {
    s += kHex[f.data[i] >> 4];
    s += kHex[f.data[i] & 0xF];
  }
  return s;
}

CandumpLog parse_candump_text(std::string_view text, const std::string& name_for_errors) {
  CandumpLog log;
  log.frames.reserve(text.size() / 40);
  int line_no = 0;
  text::for_each_field(text, '\n', [&](std::string_view line) {
    ++line_no;
    line = text::trim(line);
    if (line.empty() || line[0] == '#') return true;
    Result<CandumpLine> r = parse_candump_line(line);
    if (!r.ok()) {
      ++log.bad_lines;
      if (log.first_errors.size() < 10)
        log.first_errors.push_back(name_for_errors + ":" + std::to_string(line_no) + ": " +
                                   r.error().message);
      return true;
    }
    bool known = false;
    for (const auto& i : log.interfaces) known = known || i == r->interface;
    if (!known) log.interfaces.emplace_back(r->interface);
    log.frames.push_back({r->time_s, r->frame});
    return true;
  });
  return log;
}

Result<CandumpLog> read_candump_file(const std::string& path) {
  Result<std::string> text = read_text_file(path);
  if (!text.ok()) return text.error();
  return parse_candump_text(*text, path);
}

}  // namespace berann
