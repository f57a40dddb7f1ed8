#include <berann/geo/route_file.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

#include <glm/geometric.hpp>

#include <berann/core/file_io.hpp>
#include <berann/core/json_reader.hpp>
#include <berann/core/text_fields.hpp>

namespace berann {

namespace {

constexpr std::size_t kMaxWarnings = 8;

int line_of(std::string_view text, std::size_t pos) {
  return 1 +
         static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

std::string decode_entities(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    static constexpr std::pair<std::string_view, char> kEntities[] = {
        {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
    bool done = false;
    for (const auto& [e, c] : kEntities) {
      if (s.substr(i, e.size()) == e) {
        out += c;
        i += e.size() - 1;
        done = true;
        break;
      }
    }
    if (!done) out += '&';
  }
  return out;
}

std::string_view local_name(std::string_view qname) {
  const std::size_t colon = qname.find(':');
  return colon == std::string_view::npos ? qname : qname.substr(colon + 1);
}

// The value of attribute `name` inside a start tag's text, or npos-empty when absent.
bool attribute(std::string_view tag, std::string_view name, std::string_view& value) {
  std::size_t i = 0;
  while ((i = tag.find(name, i)) != std::string_view::npos) {
    const bool starts = i > 0 && (tag[i - 1] == ' ' || tag[i - 1] == '\t' || tag[i - 1] == '\n' ||
                                  tag[i - 1] == '\r');
    std::size_t j = i + name.size();
    while (j < tag.size() && tag[j] == ' ') ++j;
    if (starts && j < tag.size() && tag[j] == '=') {
      ++j;
      while (j < tag.size() && tag[j] == ' ') ++j;
      if (j < tag.size() && (tag[j] == '"' || tag[j] == '\'')) {
        const char q = tag[j];
        const std::size_t end = tag.find(q, j + 1);
        if (end == std::string_view::npos) return false;
        value = tag.substr(j + 1, end - j - 1);
        return true;
      }
    }
    i += name.size();
  }
  return false;
}

bool parse_double(std::string_view s, double& out) {
  const std::optional<double> v = text::to_double(text::trim(s));
  if (v) out = *v;
  return v.has_value();
}

void warn(Route& r, std::string text) {
  if (r.warnings.size() < kMaxWarnings) r.warnings.push_back(std::move(text));
}

}  // namespace

Result<Route> parse_gpx(std::string_view text, const std::string& where) {
  Route route;
  std::vector<GeoPoint> rte_points;
  std::vector<GeoPoint> trk_points;
  std::string rte_name;
  std::string trk_name;
  std::string doc_name;
  std::vector<std::string> stack;
  GeoPoint point;
  bool in_point = false;
  bool point_ok = false;
  bool in_first_rte = false;
  int rte_count = 0;
  std::string pending_text;

  auto close_point = [&](std::string_view tag_name) {
    if (!in_point) return;
    in_point = false;
    if (!point_ok) return;
    if (tag_name == "rtept") {
      if (in_first_rte) rte_points.push_back(point);
    } else {
      trk_points.push_back(point);
    }
  };

  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t lt = text.find('<', i);
    if (lt == std::string_view::npos) break;
    pending_text.append(text.substr(i, lt - i));
    if (text.substr(lt, 4) == "<!--") {
      const std::size_t end = text.find("-->", lt + 4);
      if (end == std::string_view::npos)
        return Error{where + ":" + std::to_string(line_of(text, lt)) + ": unterminated comment"};
      i = end + 3;
      continue;
    }
    if (text.substr(lt, 9) == "<![CDATA[") {
      const std::size_t end = text.find("]]>", lt + 9);
      if (end == std::string_view::npos)
        return Error{where + ":" + std::to_string(line_of(text, lt)) + ": unterminated CDATA"};
      pending_text.append(text.substr(lt + 9, end - lt - 9));
      i = end + 3;
      continue;
    }
    const std::size_t gt = text.find('>', lt);
    if (gt == std::string_view::npos)
      return Error{where + ":" + std::to_string(line_of(text, lt)) + ": unterminated tag"};
    std::string_view tag = text.substr(lt + 1, gt - lt - 1);
    i = gt + 1;
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      const std::string_view name = local_name(tag.substr(1, tag.find_first_of(" \t\r\n") - 1));
      const std::string text_here = decode_entities(pending_text);
      pending_text.clear();
      const std::string parent = stack.size() >= 2 ? stack[stack.size() - 2] : std::string();
      if (name == "ele" && in_point) {
        double ele = 0.0;
        if (parse_double(text_here, ele)) point.alt_m = ele;
      } else if (name == "name") {
        std::string n = text_here;
        while (!n.empty() && (n.back() == ' ' || n.back() == '\n' || n.back() == '\r'))
          n.pop_back();
        while (!n.empty() && (n.front() == ' ' || n.front() == '\n')) n.erase(n.begin());
        if (parent == "rte" && in_first_rte && rte_name.empty()) rte_name = n;
        if (parent == "trk" && trk_name.empty()) trk_name = n;
        if ((parent == "metadata" || parent == "gpx") && doc_name.empty()) doc_name = n;
      } else if (name == "rtept" || name == "trkpt") {
        close_point(name);
      } else if (name == "rte") {
        in_first_rte = false;
      }
      if (!stack.empty()) stack.pop_back();
      continue;
    }
    pending_text.clear();
    const bool self_closing = tag.back() == '/';
    if (self_closing) tag.remove_suffix(1);
    const std::string_view name = local_name(tag.substr(0, tag.find_first_of(" \t\r\n")));
    if (name == "rte") in_first_rte = ++rte_count == 1;
    if (name == "rtept" || name == "trkpt") {
      in_point = true;
      point = GeoPoint{};
      std::string_view lat;
      std::string_view lon;
      point_ok = attribute(tag, "lat", lat) && attribute(tag, "lon", lon) &&
                 parse_double(lat, point.lat_deg) && parse_double(lon, point.lon_deg) &&
                 validate(point).ok();
      if (!point_ok) {
        ++route.skipped_points;
        // Only the kept warnings pay for their line number (line_of scans from the start).
        if (route.warnings.size() < kMaxWarnings)
          warn(route, where + ":" + std::to_string(line_of(text, lt)) + ": <" + std::string(name) +
                          "> needs lat in [-90, 90] and lon in [-180, 180] (point skipped)");
      }
      if (self_closing) close_point(name);
    }
    if (!self_closing) stack.emplace_back(name);
  }
  if (rte_points.size() >= 2) {
    route.points = std::move(rte_points);
    route.name = rte_name;
  } else {
    route.points = std::move(trk_points);
    route.name = trk_name;
  }
  if (route.name.empty()) route.name = doc_name;
  if (route.points.size() < 2)
    return Error{where +
                 ": expected a <rte> with <rtept> or a <trk> with <trkpt> points "
                 "(at least 2 with lat/lon), found " +
                 std::to_string(route.points.size())};
  return route;
}

Result<Route> parse_geojson(std::string_view text, const std::string& where) {
  JsonReader r(where);
  const nlohmann::json doc = r.parse(text);
  if (r.failed()) return r.error();
  const JsonValue root = r.root(doc);
  if (!root.object()) return r.error();
  // A string member's value, "" when it is absent or no string.
  const auto text_of = [](const JsonValue& j) {
    return j.is_string() ? j.string() : std::string();
  };
  Route route;
  std::optional<JsonValue> geometry = root;
  std::optional<JsonValue> properties;
  if (text_of(root["type"]) == "FeatureCollection") {
    geometry.reset();
    const JsonValue features = root["features"];
    const std::size_t count = features.is_array() ? features.size() : 0;
    for (std::size_t i = 0; i < count && !geometry; ++i) {
      const JsonValue f = features[i];
      if (!f.is_object() || !f["geometry"].is_object()) continue;
      const std::string t = text_of(f["geometry"]["type"]);
      if (t == "LineString" || t == "MultiLineString") {
        geometry = f["geometry"];
        properties = f["properties"];
      }
    }
    if (!geometry)
      return Error{where + ": the FeatureCollection has no LineString or MultiLineString feature"};
  } else if (text_of(root["type"]) == "Feature") {
    geometry = root["geometry"];
    properties = root["properties"];
    if (!geometry->object()) return r.error();
  }
  if (properties && properties->is_object() && (*properties)["name"].is_string())
    route.name = (*properties)["name"].string();
  enum class Line { single, multi };
  constexpr JsonName<Line> kLines[] = {{"LineString", Line::single},
                                       {"MultiLineString", Line::multi}};
  const std::optional<Line> type = (*geometry)["type"].enumeration(kLines);
  const JsonValue coordinates = (*geometry)["coordinates"];
  const std::size_t count = coordinates.array();
  if (r.failed()) return r.error();
  // Bad points are skipped and counted; the first few reasons are kept as warnings.
  auto add_point = [&](const JsonValue& c) {
    r.begin_item();
    GeoPoint p;
    const std::size_t n = c.array(2, JsonValue::kAnySize);
    if (n >= 2) {
      p.lon_deg = c[0].number(-180.0, 180.0);
      p.lat_deg = c[1].number(-90.0, 90.0);
      if (n >= 3 && c[2].is_number()) p.alt_m = c[2].number();
    }
    if (const std::optional<Error> bad = r.end_item()) {
      ++route.skipped_points;
      warn(route, bad->message + " (point skipped)");
      return;
    }
    route.points.push_back(p);
  };
  for (std::size_t i = 0; i < count; ++i) {
    const JsonValue c = coordinates[i];
    if (type != Line::multi) {
      add_point(c);
    } else if (c.is_array()) {  // a line of a MultiLineString that is no array is ignored
      for (std::size_t k = 0; k < c.size(); ++k) add_point(c[k]);
    }
  }
  if (route.points.size() < 2)
    return Error{where + ": expected at least 2 valid coordinates in the line, found " +
                 std::to_string(route.points.size())};
  return route;
}

Result<Route> load_route(const std::string& path) {
  Result<std::string> text = read_text_file(path);
  if (!text.ok()) return text.error();
  const auto ends_with = [&path](std::string_view ext) {
    return path.size() >= ext.size() &&
           path.compare(path.size() - ext.size(), ext.size(), ext) == 0;
  };
  if (ends_with(".gpx")) return parse_gpx(*text, path);
  if (ends_with(".geojson") || ends_with(".json")) return parse_geojson(*text, path);
  const std::size_t first = text->find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (*text)[first] == '{') return parse_geojson(*text, path);
  if (first != std::string::npos && (*text)[first] == '<') return parse_gpx(*text, path);
  return Error{path + ": expected a GPX (.gpx) or GeoJSON (.geojson) route file"};
}

std::string route_to_gpx(const Route& route) {
  std::string s =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<gpx version=\"1.1\" creator=\"berann\" xmlns=\"http://www.topografix.com/GPX/1/1\">\n"
      "  <rte>\n    <name>";
  for (const char c : route.name) {
    switch (c) {
      case '&':
        s += "&amp;";
        break;
      case '<':
        s += "&lt;";
        break;
      case '>':
        s += "&gt;";
        break;
      default:
        s += c;
    }
  }
  s += "</name>\n";
  for (const GeoPoint& p : route.points) {
    s += "    <rtept lat=\"";
    text::append_fixed(s, p.lat_deg, 8);
    s += "\" lon=\"";
    text::append_fixed(s, p.lon_deg, 8);
    s += "\"><ele>";
    text::append_fixed(s, p.alt_m, 2);
    s += "</ele></rtept>\n";
  }
  s += "  </rte>\n</gpx>\n";
  return s;
}

RoutePolyline to_enu_polyline(const Route& route, const LocalFrame& frame, double min_spacing_m) {
  RoutePolyline out;
  out.pos_enu.reserve(route.points.size());
  out.s_m.reserve(route.points.size());
  for (const GeoPoint& p : route.points) {
    const glm::dvec3 e = frame.to_enu(p);
    const glm::dvec2 q(e.x, e.y);
    if (!out.pos_enu.empty()) {
      const double d = glm::distance(out.pos_enu.back(), q);
      if (d < min_spacing_m) continue;
      out.s_m.push_back(out.s_m.back() + d);
    } else {
      out.s_m.push_back(0.0);
    }
    out.pos_enu.push_back(q);
  }
  return out;
}

glm::dvec2 RoutePolyline::point_at(double s) const {
  if (pos_enu.size() < 2) return pos_enu.empty() ? glm::dvec2(0.0) : pos_enu.front();
  const auto it = std::upper_bound(s_m.begin(), s_m.end(), s);
  const std::size_t i = std::clamp<std::size_t>(std::size_t(it - s_m.begin()), 1, s_m.size() - 1);
  const double seg = s_m[i] - s_m[i - 1];
  const double f = seg > 0.0 ? std::clamp((s - s_m[i - 1]) / seg, 0.0, 1.0) : 0.0;
  return glm::mix(pos_enu[i - 1], pos_enu[i], f);
}

}  // namespace berann
