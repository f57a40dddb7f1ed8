#include <berann/panorama/preset.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

#include <glm/common.hpp>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include <berann/panorama/arc_length_curve.hpp>

namespace berann::panorama {
namespace {

std::string num(double v) {
  return JsonReader::number_text(v);
}

// One preset; nullopt when a read failed (the reader has the error).
std::optional<Preset> read_preset(const JsonValue& p) {
  Preset preset;
  preset.view_angle = Degrees(p["view_angle_deg"].number(0.0, 90.0));
  preset.start_m = p["start_m"].number(0.0);
  preset.end_m = p["end_m"].number();
  if (!p.failed() && preset.end_m <= preset.start_m) {
    p["end_m"].fail("must be greater than start_m (" + num(preset.end_m) +
                    " <= " + num(preset.start_m) + ")");
  }
  const JsonValue curve = p["curve"];
  const std::size_t points = curve.array(2, 16);
  for (std::size_t i = 0; i < points; ++i) preset.control_points.push_back(curve[i].vec2());
  if (p.failed()) return std::nullopt;
  if (preset.control_points[0] != glm::dvec2(0.0)) {
    curve[0].fail("must be [0, 0] (the bend starts on the ground at s)");
  } else if (preset.control_points[1].y != 0.0 || preset.control_points[1].x <= 0.0) {
    curve[1].fail("must be [f > 0, 0] so the curve starts tangent to the ground, got [" +
                  num(preset.control_points[1].x) + ", " + num(preset.control_points[1].y) + "]");
  }
  if (p.failed()) return std::nullopt;
  return preset;
}

// "zones": [{"to": [t, delta], "loa": "G0"}, {"from": [t, delta], "to": [...], "loa": "G1"},
// ..., {"from": [t, delta], "loa": "G2"}]: the preset's tags, and the LoA names into `loas`.
bool read_zones(const JsonValue& zones, const Preset& preset, std::vector<ZoneTag>& tags,
                std::vector<std::string>& loas) {
  const std::size_t n = zones.array(1, kMaxZones);
  if (zones.failed()) return false;
  const double span = preset.end_m - preset.start_m;
  std::optional<ZoneTag> previous_to;
  for (std::size_t i = 0; i < n; ++i) {
    const JsonValue z = zones[i];
    if (!z.object()) return false;
    loas.push_back(z["loa"].string());
    const bool first = i == 0, last = i + 1 == n;
    std::optional<ZoneTag> from, to;
    for (const char* key : {"from", "to"}) {
      const JsonValue v = z[key];
      const bool open_end = std::string(key) == "from" ? first : last;
      if (open_end) {
        if (v.present())
          v.fail(first ? "the first zone starts at the camera: no \"from\""
                       : "the last zone runs to the horizon: no \"to\"");
        continue;
      }
      const std::array<double, 2> tag = v.numbers<2>(-10.0, 10.0);
      if (z.failed()) return false;
      if (tag[1] < 0.0) {
        v[1].fail("blend half width delta must be >= 0, got " + num(tag[1]));
        return false;
      }
      if (preset.start_m + tag[0] * span < 0.0) {
        v[0].fail("t " + num(tag[0]) + " puts the tag " + num(preset.start_m + tag[0] * span) +
                  " m ahead, behind the camera");
        return false;
      }
      (std::string(key) == "from" ? from : to) = ZoneTag{tag[0], tag[1]};
    }
    if (from) {
      if (from->t > previous_to->t) {
        z["from"].fail("leaves a gap: starts at t " + num(from->t) +
                       " but the zone before ends at " + num(previous_to->t));
        return false;
      }
      if (from->t < previous_to->t) {
        z["from"].fail("overlaps the zone before: starts at t " + num(from->t) +
                       ", before its end " + num(previous_to->t));
        return false;
      }
      if (from->delta != previous_to->delta) {
        z["from"].fail("blend delta " + num(from->delta) + " differs from the zone before's " +
                       num(previous_to->delta) + " at their shared tag");
        return false;
      }
    }
    if (from && to) {
      const double length = to->t - from->t;
      if (length <= 0.0) {
        z["to"].fail("must lie beyond \"from\" (t " + num(to->t) + " <= " + num(from->t) + ")");
        return false;
      }
      if (from->delta + to->delta > length) {
        z.fail("its blends (delta " + num(from->delta) + " + " + num(to->delta) +
               ") are larger than the zone (" + num(length) + " in t)");
        return false;
      }
    }
    if (to) tags.push_back(*to);
    previous_to = to;
  }
  return true;
}

}  // namespace

double StylizationZones::coordinate(double d) const {
  if (std::isnan(d)) return 0.0;  // no distance: the first zone
  double z = 0.0;
  for (int k = 0; k + 1 < count; ++k) {
    const double w = half_blend_m[std::size_t(k)];
    const double e = edge_m[std::size_t(k)];
    z += w > 1e-3 ? std::clamp((d - (e - w)) / (2.0 * w), 0.0, 1.0) : (d >= e ? 1.0 : 0.0);
  }
  return z;
}

bool StylizationZones::reaches(int layer, double d0, double d1) const {
  const int k0 = std::max(static_cast<int>(std::floor(coordinate(d0))), 0);
  const int k1 = std::min(static_cast<int>(std::ceil(coordinate(d1))), count - 1);
  for (int k = k0; k <= k1; ++k)
    if (loa[std::size_t(k)] == layer) return true;
  return false;
}

bool StylizationZones::inside_core(int layer, double d0, double d1) const {
  const double z0 = coordinate(d0), z1 = coordinate(d1);
  return count > 0 && z0 == z1 && z0 == std::floor(z0) && loa[std::size_t(z0)] == layer;
}

Result<PresetSet> parse_preset_set(const std::string& json_text, const std::string& source) {
  JsonReader r(source);
  const nlohmann::json doc = r.parse(json_text);
  if (r.failed()) return r.error();
  const JsonValue root = r.root(doc);
  PresetSet set;
  if (root.object()) {
    set.name = root["name"].optional_string();
    set.zone_override_relevance = root["zone_override_relevance"].optional_number(0.9, 0.0, 2.0);
  }
  const JsonValue presets = root["presets"];
  const std::size_t count = presets.array(1, JsonValue::kAnySize);
  for (std::size_t i = 0; i < count && !r.failed(); ++i) {
    std::optional<Preset> p = read_preset(presets[i]);
    if (!p) break;
    const JsonValue zones = presets[i]["zones"];
    if (zones.present() != (i == 0 ? zones.present() : !set.zone_loas.empty())) {
      (zones.present() ? zones : presets[i])
          .fail("every preset of a set has zones, or none has (presets[0] " +
                std::string(set.zone_loas.empty() ? "has none" : "has them") + ")");
      break;
    }
    if (zones.present()) {
      std::vector<std::string> loas;
      if (!read_zones(zones, *p, p->zone_tags, loas)) break;
      if (i == 0) {
        set.zone_loas = loas;
      } else if (loas != set.zone_loas) {
        zones.fail("LoAs differ from presets[0]'s (the zones of a set interpolate tag by tag)");
        break;
      }
    }
    if (!set.presets.empty()) {
      const Preset& prev = set.presets.back();
      if (p->view_angle.value <= prev.view_angle.value) {
        presets[i]["view_angle_deg"].fail("must increase (" + num(p->view_angle.value) + " after " +
                                          num(prev.view_angle.value) + ")");
      } else if (p->control_points.size() != prev.control_points.size()) {
        presets[i]["curve"].fail(std::to_string(p->control_points.size()) +
                                 " points, but presets[0] has " +
                                 std::to_string(prev.control_points.size()) +
                                 " (presets of one set interpolate point by point)");
      }
    }
    set.presets.push_back(std::move(*p));
  }
  if (r.failed()) return r.error();
  return set;
}

Result<PresetSet> load_preset_set(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return text.error();
  return parse_preset_set(*text, path);
}

double PresetSet::max_curvature_per_m() const {
  double kappa = 0.0;
  for (const Preset& p : presets) {
    ArcLengthCurve curve(BSpline(p.control_points), p.end_m - p.start_m);
    kappa = std::max(kappa, curve.max_curvature());
  }
  return kappa;
}

PanoramaConfig interpolate(const PresetSet& set, Degrees alpha) {
  PanoramaConfig config;
  interpolate(set, alpha, config);
  return config;
}

void interpolate(const PresetSet& set, Degrees alpha, PanoramaConfig& config) {
  config.control_points.clear();
  config.start_m = config.end_m = 0.0;
  config.zones = StylizationZones{};
  if (set.presets.empty()) return;  // no bend
  const auto& ps = set.presets;
  const double a = std::isfinite(alpha.value) ? alpha.value : ps.front().view_angle.value;
  // The zones in metres, from the tags mixed with weight w between p0 and p1.
  auto zones = [&config, &set](const Preset& p0, const Preset& p1, double w) {
    StylizationZones& z = config.zones;
    z.count = static_cast<int>(std::min(set.zone_loas.size(), kMaxZones));
    const double span = config.end_m - config.start_m;
    for (int k = 0; k < z.count; ++k) {
      z.loa[std::size_t(k)] = k;
      if (k + 1 == z.count || std::size_t(k) >= p0.zone_tags.size()) continue;
      const ZoneTag& a0 = p0.zone_tags[std::size_t(k)];
      const ZoneTag& a1 = p1.zone_tags[std::size_t(k)];
      z.edge_m[std::size_t(k)] = config.start_m + (a0.t + w * (a1.t - a0.t)) * span;
      z.half_blend_m[std::size_t(k)] = (a0.delta + w * (a1.delta - a0.delta)) * span;
    }
  };
  auto from = [&config, &zones](const Preset& p) {
    config.control_points.assign(p.control_points.begin(), p.control_points.end());
    config.start_m = p.start_m;
    config.end_m = p.end_m;
    zones(p, p, 0.0);
  };
  if (a <= ps.front().view_angle.value) return from(ps.front());
  if (a >= ps.back().view_angle.value) return from(ps.back());
  std::size_t i = 0;
  while (i + 1 < ps.size() && ps[i + 1].view_angle.value <= a) ++i;
  const Preset& p0 = ps[i];
  const Preset& p1 = ps[i + 1];
  const double w = (a - p0.view_angle.value) / (p1.view_angle.value - p0.view_angle.value);
  config.control_points.resize(p0.control_points.size());
  for (std::size_t k = 0; k < p0.control_points.size(); ++k)
    config.control_points[k] = glm::mix(p0.control_points[k], p1.control_points[k], w);
  config.start_m = p0.start_m + w * (p1.start_m - p0.start_m);
  config.end_m = p0.end_m + w * (p1.end_m - p0.end_m);
  zones(p0, p1, w);
}

}  // namespace berann::panorama
