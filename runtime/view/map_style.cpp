// The map style file (README "Map style files").
#include <berann/view/map_style.hpp>

#include <algorithm>
#include <cmath>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include "view/json_sections.hpp"

namespace berann {
namespace {

using view_json::check_members;

std::string num(double v) {
  return JsonReader::number_text(v);
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// "#rrggbb" or [r, g, b] in [0, 1].
glm::vec3 read_rgb(const JsonValue& v) {
  if (v.is_string()) {
    const std::string s = v.string();
    glm::vec3 c(0.0f);
    bool ok = s.size() == 7 && s[0] == '#';
    for (int k = 0; ok && k < 3; ++k) {
      const int hi = hex_digit(s[1 + 2 * k]), lo = hex_digit(s[2 + 2 * k]);
      ok = hi >= 0 && lo >= 0;
      c[k] = float(hi * 16 + lo) / 255.0f;
    }
    if (!ok) v.fail("colour \"" + s + "\" is not #rrggbb");
    return c;
  }
  const auto rgb = v.numbers<3>();
  glm::vec3 c(0.0f);
  for (int k = 0; k < 3 && !v.failed(); ++k) {
    if (rgb[k] < 0.0 || rgb[k] > 1.0) {
      v[std::size_t(k)].fail("colour component " + num(rgb[k]) + " outside [0, 1]");
      break;
    }
    c[k] = float(rgb[k]);
  }
  return c;
}

MapStyleColor read_color(const JsonValue& v) {
  MapStyleColor c;
  if (!v.object()) return c;
  check_members(v, {"day", "night"});
  c.day = read_rgb(v["day"]);
  c.night = read_rgb(v["night"]);
  return c;
}

}  // namespace

glm::vec3 MapStyleColor::at(double t) const {
  const float w = std::isfinite(t) ? float(std::clamp(t, 0.0, 1.0)) : 0.0f;
  return day + (night - day) * w;
}

std::uint8_t MapStyle::index_of(FeatureClass feature_class, std::string_view kind) const {
  const std::size_t colon = kind.find(':');
  const std::string_view base = kind.substr(0, colon);
  const bool bridge = colon != std::string_view::npos && kind.substr(colon + 1) == "bridge";
  std::uint8_t by_kind = 0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const MapStyleEntry& e = entries[i];
    if (e.feature_class != feature_class) continue;
    if (bridge && e.bridge) return static_cast<std::uint8_t>(i + 1);
    if (!e.bridge && e.kind == base && by_kind == 0) by_kind = static_cast<std::uint8_t>(i + 1);
  }
  return by_kind;
}

void MapStyle::colors_at(double night_blend, std::vector<glm::vec4>& out) const {
  out.resize(entries.size() + 1);
  out[0] = glm::vec4(0.0f);
  for (std::size_t i = 0; i < entries.size(); ++i)
    out[i + 1] = glm::vec4(entries[i].color.at(night_blend), 1.0f);
}

Palette with_map_style(Palette p, const MapStyle& style, bool night) {
  const double t = night ? 1.0 : 0.0;
  std::vector<glm::vec4> colors;
  style.colors_at(t, colors);
  for (std::size_t i = 0; i < colors.size() && i < p.style_rgba.size(); ++i)
    p.style_rgba[i] = colors[i];
  const float night_boost =
      night ? Palette::night().edge_strength / Palette::day().edge_strength : 1.0f;
  p.edge_strength = std::min(1.0f, style.feature_edge * night_boost);
  p.crease_strength = std::min(1.0f, style.crease_edge * night_boost);
  p.shore = style.shore.at(t);
  p.shore_px = static_cast<int>(std::lround(style.shore_px));
  p.trees = style.trees.at(t);
  p.tree_spacing_m = style.tree_spacing_m;
  p.hachures = style.hachures.at(t);
  p.hachure_spacing_m = style.hachure_spacing_m;
  p.flatten = style.symbolic_flatten;
  return p;
}

Result<MapStyle> parse_map_style(std::string_view text, const std::string& source) {
  JsonReader r(source);
  const nlohmann::json doc = r.parse(std::string(text));
  if (r.failed()) return r.error();
  const JsonValue root = r.root(doc);
  MapStyle style;
  if (!root.object()) return r.error();
  check_members(root, {"name", "description", "classes", "edges", "symbolic"});
  style.name = root["name"].optional_string();
  const JsonValue classes = root["classes"];
  if (classes.present() && classes.object()) {
    for (const JsonMember& m : classes.members()) {
      const std::optional<FeatureClass> fc = feature_class_from_name(m.key);
      if (!fc) {
        m.value.fail("unknown feature class");
        break;
      }
      const JsonValue c = m.value;
      if (!c.object()) break;
      check_members(c, {"kinds", "bridge", "shore", "trees", "hachures"});
      const JsonValue kinds = c["kinds"];
      if (kinds.present() && kinds.object())
        for (const JsonMember& k : kinds.members())
          style.entries.push_back(
              MapStyleEntry{*fc, std::string(k.key), false, read_color(k.value)});
      if (c["bridge"].present())
        style.entries.push_back(MapStyleEntry{*fc, "", true, read_color(c["bridge"])});
      const std::pair<const char*, FeatureClass> only[] = {{"shore", FeatureClass::water},
                                                           {"trees", FeatureClass::green},
                                                           {"hachures", FeatureClass::terrain}};
      for (const auto& [key, owner] : only) {
        const JsonValue v = c[key];
        if (!v.present()) continue;
        if (*fc != owner) {
          v.fail(std::string("only the ") + std::string(feature_class_name(owner)) + " class has " +
                 key);
          break;
        }
        if (!v.object()) break;
        check_members(v, {"day", "night", "width_px", "spacing_m"});
        MapStyleColor col;
        col.day = read_rgb(v["day"]);
        col.night = read_rgb(v["night"]);
        if (owner == FeatureClass::water) {
          style.shore = col;
          style.shore_px = float(v["width_px"].optional_number(style.shore_px, 0.0, 8.0));
        } else if (owner == FeatureClass::green) {
          style.trees = col;
          style.tree_spacing_m =
              float(v["spacing_m"].optional_number(style.tree_spacing_m, 0.0, 1000.0));
        } else {
          style.hachures = col;
          style.hachure_spacing_m =
              float(v["spacing_m"].optional_number(style.hachure_spacing_m, 0.0, 1000.0));
        }
      }
      if (r.failed()) break;
    }
  }
  const JsonValue edges = root["edges"];
  if (edges.present() && edges.object()) {
    check_members(edges, {"feature", "crease"});
    style.feature_edge = float(edges["feature"].optional_number(style.feature_edge, 0.0, 1.0));
    style.crease_edge = float(edges["crease"].optional_number(style.crease_edge, 0.0, 1.0));
  }
  const JsonValue symbolic = root["symbolic"];
  if (symbolic.present() && symbolic.object()) {
    check_members(symbolic, {"flatten"});
    style.symbolic_flatten =
        float(symbolic["flatten"].optional_number(style.symbolic_flatten, 0.0, 1.0));
  }
  if (r.failed()) return r.error();
  if (style.entries.size() > MapStyle::kMaxEntries)
    return Error{source + ": classes: " + std::to_string(style.entries.size()) +
                 " kind colours, at most " + std::to_string(MapStyle::kMaxEntries)};
  return style;
}

Result<MapStyle> load_map_style(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return text.error();
  return parse_map_style(*text, path);
}

}  // namespace berann
