// The label and landmark style file (label_style.hpp).
#include <berann/view/label_style.hpp>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include "view/json_sections.hpp"

namespace berann {
namespace {

using view_json::check_members;
using view_json::section;

std::string num(double v) {
  return JsonReader::number_text(v);
}

glm::vec3 optional_rgb(const JsonValue& v, glm::vec3 fallback) {
  if (!v.present()) return fallback;
  const auto c = v.numbers<3>(0.0, 1.0);
  return {float(c[0]), float(c[1]), float(c[2])};
}

void read_streets(const JsonValue& v, StreetLabelStyle& s) {
  if (!section(v, {"enabled", "text_height_m", "min_px", "max_px", "max_turn_deg", "keep_turn_deg",
                   "padding_px", "repeat_px", "max_distance_m", "densify_m", "lift_m",
                   "fade_frames", "max_labels", "text_rgb", "halo_rgb", "halo_px", "avoid_route"}))
    return;
  s.enabled = v["enabled"].optional_boolean(s.enabled);
  s.text_height_m = v["text_height_m"].optional_number(s.text_height_m, 0.1, 1000.0);
  s.min_px = v["min_px"].optional_number(s.min_px, 4.0, 200.0);
  s.max_px = v["max_px"].optional_number(s.max_px, 4.0, 200.0);
  s.max_turn_deg = v["max_turn_deg"].optional_number(s.max_turn_deg, 0.0, 180.0);
  s.keep_turn_deg = v["keep_turn_deg"].optional_number(s.keep_turn_deg, 0.0, 180.0);
  s.padding_px = v["padding_px"].optional_number(s.padding_px, 0.0, 100.0);
  s.repeat_px = v["repeat_px"].optional_number(s.repeat_px, 0.0, 10000.0);
  s.max_distance_m = v["max_distance_m"].optional_number(s.max_distance_m, 1.0, 1e6);
  s.densify_m = v["densify_m"].optional_number(s.densify_m, 0.5, 1000.0);
  s.lift_m = v["lift_m"].optional_number(s.lift_m, 0.0, 100.0);
  s.fade_frames = v["fade_frames"].optional_integer<int>(s.fade_frames, 1, 600);
  s.max_labels = v["max_labels"].optional_integer<std::size_t>(s.max_labels, 0, 4096);
  s.text_rgb = optional_rgb(v["text_rgb"], s.text_rgb);
  s.halo_rgb = optional_rgb(v["halo_rgb"], s.halo_rgb);
  s.halo_px = v["halo_px"].optional_number(s.halo_px, 0.0, 8.0);
  s.avoid_route = v["avoid_route"].optional_boolean(s.avoid_route);
  if (v.failed()) return;
  if (s.max_px < s.min_px)
    v["max_px"].fail("must be at least min_px (" + num(s.max_px) + " < " + num(s.min_px) + ")");
  else if (s.keep_turn_deg < s.max_turn_deg)
    v["keep_turn_deg"].fail("must be at least max_turn_deg (" + num(s.keep_turn_deg) + " < " +
                            num(s.max_turn_deg) + ")");
}

void read_landmarks(const JsonValue& v, LandmarkStyle& l) {
  if (!section(v, {"enabled", "min_height_px", "max_scale", "names", "name_px", "imposters",
                   "imposter_px", "imposter_fade_frames"}))
    return;
  l.enabled = v["enabled"].optional_boolean(l.enabled);
  l.min_height_px = v["min_height_px"].optional_number(l.min_height_px, 0.0, 4096.0);
  l.max_scale = v["max_scale"].optional_number(l.max_scale, 1.0, 100.0);
  l.names = v["names"].optional_boolean(l.names);
  l.name_px = v["name_px"].optional_number(l.name_px, 4.0, 200.0);
  l.imposters = v["imposters"].optional_boolean(l.imposters);
  l.imposter_px = v["imposter_px"].optional_number(l.imposter_px, 8.0, 512.0);
  l.imposter_fade_frames =
      v["imposter_fade_frames"].optional_integer<int>(l.imposter_fade_frames, 1, 600);
}

}  // namespace

Result<LabelStyle> parse_label_style(const std::string& json_text, const std::string& source) {
  JsonReader r(source);
  const nlohmann::json doc = r.parse(json_text);
  if (r.failed()) return r.error();
  const JsonValue root = r.root(doc);
  if (!root.object()) return r.error();
  check_members(root, {"name", "description", "streets", "landmarks"});
  (void)root["name"].optional_string();
  (void)root["description"].optional_string();
  LabelStyle style;
  read_streets(root["streets"], style.streets);
  read_landmarks(root["landmarks"], style.landmarks);
  if (r.failed()) return r.error();
  return style;
}

Result<LabelStyle> load_label_style(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return text.error();
  return parse_label_style(*text, path);
}

}  // namespace berann
