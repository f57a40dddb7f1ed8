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

}  // namespace

Result<PresetSet> parse_preset_set(const std::string& json_text, const std::string& source) {
  JsonReader r(source);
  const nlohmann::json doc = r.parse(json_text);
  if (r.failed()) return r.error();
  const JsonValue root = r.root(doc);
  PresetSet set;
  if (root.object()) set.name = root["name"].optional_string();
  const JsonValue presets = root["presets"];
  const std::size_t count = presets.array(1, JsonValue::kAnySize);
  for (std::size_t i = 0; i < count && !r.failed(); ++i) {
    std::optional<Preset> p = read_preset(presets[i]);
    if (!p) break;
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
  if (set.presets.empty()) return;  // no bend
  const auto& ps = set.presets;
  const double a = std::isfinite(alpha.value) ? alpha.value : ps.front().view_angle.value;
  auto from = [&config](const Preset& p) {
    config.control_points.assign(p.control_points.begin(), p.control_points.end());
    config.start_m = p.start_m;
    config.end_m = p.end_m;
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
}

}  // namespace berann::panorama
