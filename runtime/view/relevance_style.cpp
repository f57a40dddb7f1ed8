// The relevance style file (README "Relevance style files").
#include <berann/view/relevance.hpp>

#include <algorithm>
#include <cmath>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include "view/json_sections.hpp"

namespace berann {
namespace {

using view_json::check_members;
using view_json::section;
using Property = RelevanceRule::Property;
using Input = RelevanceRule::Input;

constexpr JsonName<Property> kProperties[] = {
    {"height_scale", Property::height_scale},
    {"fade", Property::fade},
    {"emphasis", Property::emphasis},
};
constexpr JsonName<Input> kInputs[] = {
    {"relevance", Input::relevance},
    {"occluder", Input::occluder},
};
constexpr JsonName<RampShape> kShapes[] = {
    {"linear", RampShape::linear},
    {"smooth", RampShape::smooth},
};
constexpr std::size_t kMaxRulesPerClass = 16;

std::string num(double v) {
  return JsonReader::number_text(v);
}

void read_params(const JsonValue& rel, RelevanceParams& p) {
  if (!section(rel, {"view", "corridor", "regions", "occlusion"})) return;
  constexpr double kHi = JsonValue::kHighest;
  const JsonValue view = rel["view"];
  if (section(view, {"weight", "near_m", "far_m", "distance_weight_at_0_deg",
                     "distance_weight_at_90_deg"})) {
    auto& v = p.view;
    v.weight = view["weight"].optional_number(v.weight, 0.0, 1.0);
    v.near_m = view["near_m"].optional_number(v.near_m, 0.0, 1e6);
    v.far_m = view["far_m"].optional_number(v.far_m, 0.0, 1e6);
    v.distance_weight_at_0_deg =
        view["distance_weight_at_0_deg"].optional_number(v.distance_weight_at_0_deg, 0.0, 1.0);
    v.distance_weight_at_90_deg =
        view["distance_weight_at_90_deg"].optional_number(v.distance_weight_at_90_deg, 0.0, 1.0);
    if (!view.failed() && v.far_m <= v.near_m) {
      view["far_m"].fail("must be greater than near_m (" + num(v.far_m) + " <= " + num(v.near_m) +
                         ")");
    }
  }
  const JsonValue corridor = rel["corridor"];
  if (section(corridor, {"full_m", "zero_m", "behind_m", "ahead_m"})) {
    auto& c = p.corridor;
    c.full_m = corridor["full_m"].optional_number(c.full_m, 0.0, 1e4);
    c.zero_m = corridor["zero_m"].optional_number(c.zero_m, 0.0, 1e4);
    c.behind_m = corridor["behind_m"].optional_number(c.behind_m, 0.0, 1e6);
    c.ahead_m = corridor["ahead_m"].optional_number(c.ahead_m, 0.0, 1e7);
    if (!corridor.failed() && c.zero_m < c.full_m) {
      corridor["zero_m"].fail("must be at least full_m (" + num(c.zero_m) + " < " + num(c.full_m) +
                              ")");
    }
  }
  const JsonValue regions = rel["regions"];
  if (section(regions, {"falloff_m", "destination_radius_m", "poi_radius_m", "poi_weight"})) {
    auto& r = p.regions;
    r.falloff_m = regions["falloff_m"].optional_number(r.falloff_m, 0.0, kHi);
    r.destination_radius_m =
        regions["destination_radius_m"].optional_number(r.destination_radius_m, 0.0, kHi);
    r.poi_radius_m = regions["poi_radius_m"].optional_number(r.poi_radius_m, 0.0, kHi);
    r.poi_weight = regions["poi_weight"].optional_number(r.poi_weight, 0.0, 1.0);
  }
  const JsonValue occlusion = rel["occlusion"];
  if (section(occlusion, {"ahead_m", "samples", "lateral_margin_m", "cover_m", "max_range_m"})) {
    auto& o = p.occlusion;
    o.ahead_m = occlusion["ahead_m"].optional_number(o.ahead_m, 0.0, 5000.0);
    o.samples = occlusion["samples"].optional_integer<int>(o.samples, 1, 64);
    o.lateral_margin_m =
        occlusion["lateral_margin_m"].optional_number(o.lateral_margin_m, 0.01, 100.0);
    o.cover_m = occlusion["cover_m"].optional_number(o.cover_m, 0.01, 100.0);
    o.max_range_m = occlusion["max_range_m"].optional_number(o.max_range_m, 1.0, 20000.0);
  }
}

void read_rule(const JsonValue& v, std::vector<RelevanceRule>& out) {
  if (!v.object()) return;
  check_members(v, {"property", "input", "trapezoid", "low", "high", "blend"});
  if (v.failed()) return;
  RelevanceRule rule;
  if (const auto p = v["property"].enumeration(kProperties)) rule.property = *p;
  if (const auto i = v["input"].enumeration(kInputs)) rule.input = *i;
  if (v["blend"].present()) {
    if (const auto s = v["blend"].enumeration(kShapes)) rule.shape = *s;
  }
  const JsonValue trapezoid = v["trapezoid"];
  rule.trapezoid = trapezoid.numbers<4>(0.0, 1.0);
  if (v.failed()) return;
  const auto& u = rule.trapezoid;
  if (!(u[0] <= u[1] && u[1] <= u[2] && u[2] <= u[3])) {
    trapezoid.fail("must be ordered u0 <= u1 <= u2 <= u3, found [" + num(u[0]) + ", " + num(u[1]) +
                   ", " + num(u[2]) + ", " + num(u[3]) + "]");
    return;
  }
  // Every property is a share in [0, 1] (height_scale 1 = as baked).
  rule.low = v["low"].number(0.0, 1.0);
  rule.high = v["high"].number(0.0, 1.0);
  if (!v.failed()) out.push_back(rule);
}

std::string class_names() {
  std::string text;
  for (std::size_t c = 0; c < kFeatureClassCount; ++c) {
    text.append(c == 0 ? "" : ", ").append(feature_class_name(static_cast<FeatureClass>(c)));
  }
  return text;
}

}  // namespace

Result<RelevanceStyle> parse_relevance_style(std::string_view text, const std::string& source) {
  JsonReader r(source);
  const nlohmann::json doc = r.parse(text);
  if (r.failed()) return r.error();
  const JsonValue root = r.root(doc);
  RelevanceStyle style;
  if (!root.object()) return r.error();
  check_members(root, {"name", "description", "relevance", "classes"});
  (void)root["name"].optional_string();
  (void)root["description"].optional_string();
  read_params(root["relevance"], style.params);
  const JsonValue classes = root["classes"];
  if (!r.failed() && classes.object()) {
    for (const JsonMember& m : classes.members()) {
      const std::optional<FeatureClass> c = feature_class_from_name(m.key);
      if (!c) {
        m.value.fail("unknown feature class (expected one of " + class_names() + ")");
        break;
      }
      std::vector<RelevanceRule>& rules = style.rules[static_cast<std::size_t>(*c)];
      const std::size_t count = m.value.array(0, kMaxRulesPerClass);
      for (std::size_t i = 0; i < count && !r.failed(); ++i) read_rule(m.value[i], rules);
      if (r.failed()) break;
    }
  }
  if (r.failed()) return r.error();
  return style;
}

Result<RelevanceStyle> load_relevance_style(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return text.error();
  return parse_relevance_style(*text, path);
}

RegionOfInterest destination_region(const RelevanceParams& params, glm::dvec2 center_enu) {
  return {center_enu, params.regions.destination_radius_m, 1.0};
}

RegionOfInterest poi_region(const RelevanceParams& params, glm::dvec2 center_enu) {
  return {center_enu, params.regions.poi_radius_m, params.regions.poi_weight};
}

}  // namespace berann
