#include "panorama/preset.hpp"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <nlohmann/json.hpp>

#include "core/file_io.hpp"
#include "panorama/arc_length_curve.hpp"

namespace berann::panorama {
namespace {

using nlohmann::json;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Reads a finite number field; errors name the source and the JSON path.
Result<double> number_field(const json& obj, const char* key, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end()) return Error{where + "." + key + ": missing (expected a number)"};
  if (!it->is_number())
    return Error{where + "." + key + ": expected a number, got " + it->type_name()};
  const double v = it->get<double>();
  if (!std::isfinite(v)) return Error{where + "." + key + ": not finite"};
  return v;
}

Result<Preset> parse_preset(const json& p, const std::string& where) {
  if (!p.is_object()) return Error{where + ": expected an object"};
  Preset preset;
  auto angle = number_field(p, "view_angle_deg", where);
  if (!angle) return angle.error();
  if (*angle < 0.0 || *angle > 90.0)
    return Error{where + ".view_angle_deg: " + num(*angle) + " outside [0, 90]"};
  preset.view_angle = Degrees(*angle);
  auto start = number_field(p, "start_m", where);
  if (!start) return start.error();
  auto end = number_field(p, "end_m", where);
  if (!end) return end.error();
  if (*start < 0.0) return Error{where + ".start_m: " + num(*start) + " must be >= 0"};
  if (*end <= *start)
    return Error{where + ".end_m: must be greater than start_m (" + num(*end) +
                 " <= " + num(*start) + ")"};
  preset.start_m = *start;
  preset.end_m = *end;

  auto curve = p.find("curve");
  if (curve == p.end() || !curve->is_array())
    return Error{where + ".curve: missing (expected an array of [forward, up] points)"};
  if (curve->size() < 2 || curve->size() > 16)
    return Error{where + ".curve: " + std::to_string(curve->size()) + " points, expected 2 to 16"};
  for (std::size_t i = 0; i < curve->size(); ++i) {
    const json& pt = (*curve)[i];
    const std::string at = where + ".curve[" + std::to_string(i) + "]";
    if (!pt.is_array() || pt.size() != 2 || !pt[0].is_number() || !pt[1].is_number())
      return Error{at + ": expected [forward, up] numbers"};
    glm::dvec2 v(pt[0].get<double>(), pt[1].get<double>());
    if (!std::isfinite(v.x) || !std::isfinite(v.y)) return Error{at + ": not finite"};
    preset.control_points.push_back(v);
  }
  if (preset.control_points[0] != glm::dvec2(0.0))
    return Error{where + ".curve[0]: must be [0, 0] (the bend starts on the ground at s)"};
  if (preset.control_points[1].y != 0.0 || preset.control_points[1].x <= 0.0)
    return Error{where +
                 ".curve[1]: must be [f > 0, 0] so the curve starts tangent to the ground, got [" +
                 num(preset.control_points[1].x) + ", " + num(preset.control_points[1].y) + "]"};
  return preset;
}

}  // namespace

Result<PresetSet> parse_preset_set(const std::string& json_text, const std::string& source) {
  json doc = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return Error{source + ": not valid JSON"};
  if (!doc.is_object()) return Error{source + ": expected a JSON object at the top"};
  PresetSet set;
  if (auto n = doc.find("name"); n != doc.end()) {
    if (!n->is_string()) return Error{source + ": name: expected a string"};
    set.name = n->get<std::string>();
  }
  auto presets = doc.find("presets");
  if (presets == doc.end() || !presets->is_array() || presets->empty())
    return Error{source + ": presets: missing or empty (expected an array of presets)"};
  for (std::size_t i = 0; i < presets->size(); ++i) {
    auto p = parse_preset((*presets)[i], source + ": presets[" + std::to_string(i) + "]");
    if (!p) return p.error();
    if (!set.presets.empty()) {
      const Preset& prev = set.presets.back();
      if (p->view_angle.value <= prev.view_angle.value)
        return Error{source + ": presets[" + std::to_string(i) +
                     "].view_angle_deg: must increase (" + num(p->view_angle.value) + " after " +
                     num(prev.view_angle.value) + ")"};
      if (p->control_points.size() != prev.control_points.size())
        return Error{source + ": presets[" + std::to_string(i) +
                     "].curve: " + std::to_string(p->control_points.size()) +
                     " points, but presets[0] has " + std::to_string(prev.control_points.size()) +
                     " (presets of one set interpolate point by point)"};
    }
    set.presets.push_back(std::move(p).value());
  }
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
  if (set.presets.empty()) return config;  // no bend
  const auto& ps = set.presets;
  const double a = std::isfinite(alpha.value) ? alpha.value : ps.front().view_angle.value;
  auto from = [&config](const Preset& p) {
    config.control_points = p.control_points;
    config.start_m = p.start_m;
    config.end_m = p.end_m;
  };
  if (a <= ps.front().view_angle.value) {
    from(ps.front());
    return config;
  }
  if (a >= ps.back().view_angle.value) {
    from(ps.back());
    return config;
  }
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
  return config;
}

}  // namespace berann::panorama
