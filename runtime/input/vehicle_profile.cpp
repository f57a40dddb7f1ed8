#include "input/vehicle_profile.hpp"

#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include "core/file_io.hpp"
#include "input/text_fields.hpp"

namespace berann {

namespace {

using nlohmann::json;

constexpr const char* kSignalKeys[] = {
#define BERANN_X(name, what) #name,
    BERANN_VEHICLE_SIGNALS(BERANN_X)
#undef BERANN_X
};

std::optional<Gear> gear_from_name(std::string_view s) {
  if (s == "park") return Gear::park;
  if (s == "reverse") return Gear::reverse;
  if (s == "neutral") return Gear::neutral;
  if (s == "drive") return Gear::drive;
  if (s == "unknown") return Gear::unknown;
  return std::nullopt;
}

// Reads an optional number member; the error names the file and key.
Status read_number(const json& j, const char* k, double lo, double hi, double& out,
                   const std::string& where) {
  if (!j.contains(k)) return ok_status();
  if (!j[k].is_number()) return Error{where + ": '" + k + "' must be a number"};
  const double v = j[k].get<double>();
  if (!(v >= lo && v <= hi))
    return Error{where + ": '" + k + "' = " + std::to_string(v) + " outside [" +
                 std::to_string(lo) + ", " + std::to_string(hi) + "]"};
  out = v;
  return ok_status();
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
  const json j = json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded()) return Error{where + ": not valid JSON"};
  if (!j.is_object()) return Error{where + ": expected a JSON object at the top"};
  VehicleProfile p;
  if (j.contains("name") && j["name"].is_string()) p.name = j["name"].get<std::string>();
  for (const auto& [k, lo, hi, out] :
       {std::tuple{"wheelbase_m", 0.5, 20.0, &p.wheelbase_m},
        std::tuple{"steering_ratio", 1.0, 40.0, &p.steering_ratio},
        std::tuple{"track_width_m", 0.5, 5.0, &p.track_width_m},
        std::tuple{"signal_timeout_s", 0.01, 10.0, &p.signal_timeout_s},
        std::tuple{"speed_sigma_mps", 0.001, 10.0, &p.speed_sigma_mps},
        std::tuple{"yaw_rate_sigma_rps", 0.0001, 1.0, &p.yaw_rate_sigma_rps}}) {
    if (Status st = read_number(j, k, lo, hi, *out, where); !st.ok()) return st.error();
  }
  if (!j.contains("signals") || !j["signals"].is_object())
    return Error{where +
                 ": expected an object 'signals' naming the DBC message and signal of "
                 "each vehicle signal (speed, yaw_rate, ...)"};
  const json& sigs = j["signals"];
  for (auto it = sigs.begin(); it != sigs.end(); ++it) {
    std::size_t index = kVehicleSignalCount;
    for (std::size_t i = 0; i < kVehicleSignalCount; ++i)
      if (it.key() == kSignalKeys[i]) index = i;
    const std::string at = where + ": signals." + it.key();
    if (index == kVehicleSignalCount) {
      std::string known;
      for (const char* k : kSignalKeys) known += std::string(known.empty() ? "" : ", ") + k;
      return Error{at + ": unknown vehicle signal (expected one of " + known + ")"};
    }
    const json& b = it.value();
    if (!b.is_object() || !b.contains("message") || !b["message"].is_string() ||
        !b.contains("signal") || !b["signal"].is_string())
      return Error{at + ": expected {\"message\": \"<BO_ name>\", \"signal\": \"<SG_ name>\"}"};
    SignalBinding& sb = p.signals[index];
    sb.bound = true;
    sb.message = b["message"].get<std::string>();
    sb.signal = b["signal"].get<std::string>();
    if (b.contains("unit")) {
      if (!b["unit"].is_string() || !unit_to_si(b["unit"].get<std::string>()))
        return Error{at + ".unit: expected one of m/s, km/h, kph, mph, rad, deg, rad/s, deg/s"};
      sb.unit = b["unit"].get<std::string>();
    }
    if (Status st = read_number(b, "scale", -1e6, 1e6, sb.scale, at); !st.ok()) return st.error();
    if (std::fabs(sb.scale) < 1e-9)
      return Error{at +
                   ".scale: expected a non-zero number (|scale| >= 1e-9; encoding divides by it)"};
    if (b.contains("values")) {
      if (!b["values"].is_object())
        return Error{at + ".values: expected {\"<VAL_ name>\": \"park\"|...}"};
      for (auto v = b["values"].begin(); v != b["values"].end(); ++v) {
        const auto g =
            v.value().is_string() ? gear_from_name(v.value().get<std::string>()) : std::nullopt;
        if (!g)
          return Error{at + ".values." + v.key() +
                       ": expected \"park\", \"reverse\", \"neutral\", \"drive\" or \"unknown\""};
        sb.gear_values.emplace_back(v.key(), *g);
      }
    }
  }
  const std::string yaw = j.contains("yaw_source") && j["yaw_source"].is_string()
                              ? j["yaw_source"].get<std::string>()
                              : std::string();
  using VS = VehicleSignal;
  if (yaw.empty()) {
    p.yaw_source = p.binding(VS::yaw_rate).bound         ? YawSource::yaw_rate
                   : p.binding(VS::steering_angle).bound ? YawSource::steering
                   : p.binding(VS::wheel_speed_rl).bound ? YawSource::wheel_speeds
                                                         : YawSource::none;
  } else if (yaw == "yaw_rate") {
    p.yaw_source = YawSource::yaw_rate;
  } else if (yaw == "steering") {
    p.yaw_source = YawSource::steering;
  } else if (yaw == "wheel_speeds") {
    p.yaw_source = YawSource::wheel_speeds;
  } else if (yaw == "none") {
    p.yaw_source = YawSource::none;
  } else {
    return Error{where + ": yaw_source: expected yaw_rate, steering, wheel_speeds or none"};
  }
  const bool needs_ok =
      (p.yaw_source != YawSource::yaw_rate || p.binding(VS::yaw_rate).bound) &&
      (p.yaw_source != YawSource::steering || p.binding(VS::steering_angle).bound) &&
      (p.yaw_source != YawSource::wheel_speeds ||
       (p.binding(VS::wheel_speed_rl).bound && p.binding(VS::wheel_speed_rr).bound));
  if (!needs_ok)
    return Error{where + ": yaw_source '" + std::string(to_string(p.yaw_source)) +
                 "' needs its signal(s) bound in 'signals'"};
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
