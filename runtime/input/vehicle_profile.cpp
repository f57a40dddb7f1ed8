#include <berann/input/vehicle_profile.hpp>

#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include <berann/core/text_fields.hpp>

namespace berann {

namespace {

using nlohmann::json;

constexpr const char* kSignalKeys[] = {
#define BERANN_X(name, what) #name,
    BERANN_VEHICLE_SIGNALS(BERANN_X)
#undef BERANN_X
};

constexpr JsonName<Gear> kGearNames[] = {{"park", Gear::park},
                                         {"reverse", Gear::reverse},
                                         {"neutral", Gear::neutral},
                                         {"drive", Gear::drive},
                                         {"unknown", Gear::unknown}};

constexpr JsonName<YawSource> kYawSources[] = {{"yaw_rate", YawSource::yaw_rate},
                                               {"steering", YawSource::steering},
                                               {"wheel_speeds", YawSource::wheel_speeds},
                                               {"none", YawSource::none}};

// One entry of "signals": {"message": ..., "signal": ..., "unit"?, "scale"?, "values"?}.
void read_binding(const JsonValue& b, SignalBinding& sb) {
  sb.bound = true;
  sb.message = b["message"].string();
  sb.signal = b["signal"].string();
  const JsonValue unit = b["unit"];
  sb.unit = unit.optional_string();
  if (unit.is_string() && !unit_to_si(sb.unit)) {
    unit.fail("expected one of m/s, km/h, kph, mph, rad, deg, rad/s, deg/s, found " +
              JsonReader::quoted(sb.unit));
  }
  const JsonValue scale = b["scale"];
  sb.scale = scale.optional_number(sb.scale, -1e6, 1e6);
  if (!b.failed() && std::fabs(sb.scale) < 1e-9) {
    scale.fail("expected a non-zero number (|scale| >= 1e-9; encoding divides by it), found " +
               JsonReader::number_text(sb.scale));
  }
  const JsonValue values = b["values"];
  if (!values.present()) return;
  for (const JsonMember& v : values.members()) {
    if (const std::optional<Gear> g = v.value.enumeration(kGearNames))
      sb.gear_values.emplace_back(v.key, *g);
  }
}

}  // namespace

const char* to_string(VehicleSignal s) {
  return kSignalKeys[static_cast<std::size_t>(s)];
}

const char* to_string(Gear g) {
  switch (g) {
    case Gear::unknown:
      return "unknown";
    case Gear::park:
      return "park";
    case Gear::reverse:
      return "reverse";
    case Gear::neutral:
      return "neutral";
    case Gear::drive:
      return "drive";
  }
  return "?";
}

const char* to_string(YawSource s) {
  switch (s) {
    case YawSource::yaw_rate:
      return "yaw_rate";
    case YawSource::steering:
      return "steering";
    case YawSource::wheel_speeds:
      return "wheel_speeds";
    case YawSource::none:
      return "none";
  }
  return "?";
}

std::optional<double> unit_to_si(std::string_view u) {
  constexpr double deg = std::numbers::pi / 180.0;
  if (u.empty() || u == "m/s" || u == "rad" || u == "rad/s") return 1.0;
  if (u == "km/h" || u == "kph" || u == "kmh") return 1.0 / 3.6;
  if (u == "mph") return 0.44704;
  // "grad" is German for degree (GM DBCs write "grad/s"); gradians would be "gon".
  if (u == "deg" || u == "deg/s" || u == "degree" || u == "degrees" || u == "grad" || u == "grad/s")
    return deg;
  return std::nullopt;
}

Result<VehicleProfile> parse_vehicle_profile(std::string_view text, const std::string& where) {
  JsonReader r(where);
  const nlohmann::json doc = r.parse(text);
  if (r.failed()) return r.error();
  const JsonValue root = r.root(doc);
  if (!root.object()) return r.error();
  VehicleProfile p;
  if (root["name"].is_string()) p.name = root["name"].string();
  for (const auto& [k, lo, hi, out] :
       {std::tuple{"wheelbase_m", 0.5, 20.0, &p.wheelbase_m},
        std::tuple{"steering_ratio", 1.0, 40.0, &p.steering_ratio},
        std::tuple{"track_width_m", 0.5, 5.0, &p.track_width_m},
        std::tuple{"signal_timeout_s", 0.01, 10.0, &p.signal_timeout_s},
        std::tuple{"speed_sigma_mps", 0.001, 10.0, &p.speed_sigma_mps},
        std::tuple{"yaw_rate_sigma_rps", 0.0001, 1.0, &p.yaw_rate_sigma_rps}}) {
    *out = root[k].optional_number(*out, lo, hi);
  }
  const JsonValue signals = root["signals"];
  if (!signals.present()) {
    signals.fail(
        "missing (an object naming the DBC message and signal of each vehicle signal: speed, "
        "yaw_rate, ...)");
  }
  for (const JsonMember& s : signals.members()) {
    std::size_t index = kVehicleSignalCount;
    for (std::size_t i = 0; i < kVehicleSignalCount; ++i)
      if (s.key == kSignalKeys[i]) index = i;
    if (index == kVehicleSignalCount) {
      std::string known;
      for (const char* k : kSignalKeys) known += std::string(known.empty() ? "" : ", ") + k;
      s.value.fail("unknown vehicle signal (expected one of " + known + ")");
      break;
    }
    read_binding(s.value, p.signals[index]);
  }
  // An absent, empty or non-string yaw_source picks the first bound source.
  const JsonValue yaw = root["yaw_source"];
  using VS = VehicleSignal;
  if (yaw.is_string() && !yaw.string().empty()) {
    p.yaw_source = yaw.enumeration(kYawSources).value_or(YawSource::none);
  } else {
    p.yaw_source = p.binding(VS::yaw_rate).bound         ? YawSource::yaw_rate
                   : p.binding(VS::steering_angle).bound ? YawSource::steering
                   : p.binding(VS::wheel_speed_rl).bound ? YawSource::wheel_speeds
                                                         : YawSource::none;
  }
  const bool needs_ok =
      (p.yaw_source != YawSource::yaw_rate || p.binding(VS::yaw_rate).bound) &&
      (p.yaw_source != YawSource::steering || p.binding(VS::steering_angle).bound) &&
      (p.yaw_source != YawSource::wheel_speeds ||
       (p.binding(VS::wheel_speed_rl).bound && p.binding(VS::wheel_speed_rr).bound));
  if (!r.failed() && !needs_ok) {
    yaw.fail(JsonReader::quoted(to_string(p.yaw_source)) + " needs its signal(s) bound in signals");
  }
  if (r.failed()) return r.error();
  return p;
}

Result<VehicleProfile> load_vehicle_profile(const std::string& path) {
  Result<std::string> text = read_text_file(path);
  if (!text.ok()) return text.error();
  return parse_vehicle_profile(*text, path);
}

std::string vehicle_profile_to_json(const VehicleProfile& p) {
  json j;
  j["name"] = p.name;
  j["wheelbase_m"] = p.wheelbase_m;
  j["steering_ratio"] = p.steering_ratio;
  j["track_width_m"] = p.track_width_m;
  j["yaw_source"] = to_string(p.yaw_source);
  j["signal_timeout_s"] = p.signal_timeout_s;
  j["speed_sigma_mps"] = p.speed_sigma_mps;
  j["yaw_rate_sigma_rps"] = p.yaw_rate_sigma_rps;
  json sigs = json::object();
  for (std::size_t i = 0; i < kVehicleSignalCount; ++i) {
    const SignalBinding& b = p.signals[i];
    if (!b.bound) continue;
    json s = {{"message", b.message}, {"signal", b.signal}};
    if (!b.unit.empty()) s["unit"] = b.unit;
    if (b.scale != 1.0) s["scale"] = b.scale;
    if (!b.gear_values.empty()) {
      json v = json::object();
      for (const auto& [name, g] : b.gear_values) v[name] = to_string(g);
      s["values"] = v;
    }
    sigs[kSignalKeys[i]] = s;
  }
  j["signals"] = sigs;
  return j.dump(2) + "\n";
}

Result<VehicleCodec> VehicleCodec::create(const VehicleProfile& profile, const DbcDatabase& dbc) {
  VehicleCodec c;
  c.profile_ = profile;
  for (std::size_t i = 0; i < kVehicleSignalCount; ++i) {
    const SignalBinding& b = profile.signals[i];
    if (!b.bound) continue;
    const std::string at = std::string("vehicle profile: signals.") + kSignalKeys[i];
    const DbcMessage* m = dbc.message(b.message);
    if (m == nullptr) return Error{at + ": message '" + b.message + "' is not in the DBC"};
    const DbcSignal* s = m->signal(b.signal);
    if (s == nullptr)
      return Error{at + ": message '" + b.message + "' has no signal '" + b.signal + "'"};
    if (s->is_float) return Error{at + ": '" + b.signal + "' is a float signal (not supported)"};
    const std::string unit = b.unit.empty() ? s->unit : b.unit;
    const auto si = unit_to_si(unit);
    if (!si && i != static_cast<std::size_t>(VehicleSignal::gear))
      return Error{at + ": the DBC unit '" + unit + "' is not one we convert; set \"unit\""};
    std::size_t mi = c.messages_.size();
    for (std::size_t k = 0; k < c.messages_.size(); ++k)
      if (c.messages_[k].name == m->name) mi = k;
    if (mi == c.messages_.size()) c.messages_.push_back(*m);
    const DbcMessage& copy = c.messages_[mi];
    Bound& bd = c.bound_[i];
    bd.bound = true;
    bd.message = mi;
    bd.signal = static_cast<std::size_t>(copy.signal(b.signal) - copy.signals.data());
    bd.to_si = si.value_or(1.0) * b.scale;
    c.by_frame_[can_id_key(copy.id, copy.extended)].push_back(static_cast<std::uint8_t>(i));
  }
  return c;
}

Gear VehicleCodec::gear_of(std::int64_t raw) const {
  const Bound& bd = bound_[static_cast<std::size_t>(VehicleSignal::gear)];
  const DbcSignal& s = messages_[bd.message].signals[bd.signal];
  const std::string* name = s.value_name(raw);
  for (const auto& [key, g] : profile_.binding(VehicleSignal::gear).gear_values) {
    if (name != nullptr && key == *name) return g;
    if (const auto k = text::to_int(key); k && *k == raw) return g;
  }
  return Gear::unknown;
}

bool VehicleCodec::decode(const CanFrame& frame, VehicleSample& out) {
  if (frame.error || frame.rtr) return false;
  const auto it = by_frame_.find(can_id_key(frame.id, frame.extended));
  if (it == by_frame_.end()) return false;
  out.present = 0;
  bool any = false;
  for (const std::uint8_t i : it->second) {
    const Bound& bd = bound_[i];
    const DbcMessage& m = messages_[bd.message];
    const DbcSignal& s = m.signals[bd.signal];
    const std::optional<double> v = decode_signal(m, s, frame.data.data(), frame.len);
    if (!v) {
      ++counts_.short_frames;
      continue;
    }
    if (i == static_cast<std::size_t>(VehicleSignal::gear)) {
      const auto raw = extract_raw(s, frame.data.data(), frame.len);
      out.gear_raw = raw_to_integer(s, *raw);
      out.gear = gear_of(out.gear_raw);
      if (out.gear == Gear::unknown) ++counts_.unknown_gear;
    } else if (!s.in_range(*v)) {
      ++counts_.out_of_range;
      continue;
    }
    out.value[i] = *v * bd.to_si;
    out.present |= 1u << i;
    any = true;
  }
  if (any) ++counts_.frames_used;
  return any;
}

const DbcMessage* VehicleCodec::message_of(VehicleSignal s) const {
  const Bound& bd = bound_[static_cast<std::size_t>(s)];
  return bd.bound ? &messages_[bd.message] : nullptr;
}

bool VehicleCodec::encode(VehicleSignal s, double value_si, CanFrame& frame) const {
  const Bound& bd = bound_[static_cast<std::size_t>(s)];
  if (!bd.bound) return false;
  const DbcSignal& sig = messages_[bd.message].signals[bd.signal];
  return encode_signal(sig, value_si / bd.to_si, frame.data.data(), frame.len);
}

bool VehicleCodec::encode_gear(Gear g, CanFrame& frame) const {
  const Bound& bd = bound_[static_cast<std::size_t>(VehicleSignal::gear)];
  if (!bd.bound) return false;
  const DbcSignal& sig = messages_[bd.message].signals[bd.signal];
  for (const auto& [key, mapped] : profile_.binding(VehicleSignal::gear).gear_values) {
    if (mapped != g) continue;
    std::optional<std::int64_t> raw = sig.value_of(key);
    if (!raw) raw = text::to_int(key);
    if (raw)
      return encode_signal(sig, static_cast<double>(*raw) * sig.factor + sig.offset,
                           frame.data.data(), frame.len);
  }
  return false;
}

}  // namespace berann
