#include "bake/osm/osm_tags.hpp"

#include <array>
#include <cstdlib>
#include <cstring>
#include <string_view>

namespace berann::bake::osm {

namespace {

bool equals(const char* value, std::string_view expected) {
  return value != nullptr && expected == value;
}

template <std::size_t N>
const char* one_of(const char* value, const std::array<std::string_view, N>& choices) {
  if (value == nullptr) return nullptr;
  for (std::string_view c : choices) {
    if (c == value) return value;
  }
  return nullptr;
}

std::optional<double> parse_number(const char* value) {
  if (value == nullptr) return std::nullopt;
  return parse_length_m(value);
}

}  // namespace

std::optional<double> parse_length_m(const std::string& text) {
  std::string s = text;
  for (char& c : s) {
    if (c == ',') c = '.';
  }
  const char* begin = s.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (end == begin || !(value >= 0.0) || value > 1000.0) return std::nullopt;
  std::string_view rest(end);
  while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
  if (rest.empty() || rest == "m") return value;
  if (rest == "'" || rest == "ft" || rest == "feet") return value * 0.3048;
  return std::nullopt;
}

double default_building_height_m(const char* building_value) {
  static constexpr std::array<std::string_view, 7> kSmall{"garage", "garages", "shed", "carport",
                                                          "hut",    "kiosk",   "roof"};
  if (one_of(building_value, kSmall) != nullptr) return 3.0;
  if (equals(building_value, "house") || equals(building_value, "detached")) return 6.0;
  return 9.0;  // three levels
}

HeightRule building_height(const TagLookup& tags) {
  HeightRule rule;
  const char* height = tags("height");
  const char* levels = tags("building:levels");
  if (height != nullptr) {
    if (auto h = parse_length_m(height)) {
      rule.height_m = *h;
      rule.source = HeightSource::tagged_height;
    } else {
      rule.problem = std::string("height=") + height + " is not a length";
    }
  }
  if (rule.source != HeightSource::tagged_height && levels != nullptr) {
    if (auto n = parse_number(levels)) {
      double roof_m = 0.0;
      if (auto roof = parse_number(tags("roof:height"))) {
        roof_m = *roof;
      } else if (auto roof_levels = parse_number(tags("roof:levels"))) {
        roof_m = *roof_levels * kMetresPerLevel;
      }
      rule.height_m = *n * kMetresPerLevel + roof_m;
      rule.source = HeightSource::levels;
    } else if (rule.problem.empty()) {
      rule.problem = std::string("building:levels=") + levels + " is not a number";
    }
  }
  if (rule.source == HeightSource::default_value) {
    rule.height_m = default_building_height_m(tags("building"));
  }
  if (auto min_h = parse_number(tags("min_height"))) {
    rule.min_height_m = *min_h;
  } else if (auto min_level = parse_number(tags("building:min_level"))) {
    rule.min_height_m = *min_level * kMetresPerLevel;
  }
  if (rule.min_height_m >= rule.height_m) rule.min_height_m = 0.0;
  return rule;
}

bool is_building(const TagLookup& tags) {
  const char* v = tags("building");
  return v != nullptr && !equals(v, "no");
}

bool is_building_part(const TagLookup& tags) {
  const char* v = tags("building:part");
  return v != nullptr && !equals(v, "no");
}

std::string landmark_kind(const TagLookup& tags) {
  if (equals(tags("amenity"), "place_of_worship")) return "place_of_worship";
  static constexpr std::array<std::string_view, 6> kWorship{"cathedral", "church", "chapel",
                                                            "mosque",    "temple", "synagogue"};
  if (one_of(tags("building"), kWorship) != nullptr) return "place_of_worship";
  static constexpr std::array<std::string_view, 3> kTowers{"tower", "lighthouse",
                                                           "communications_tower"};
  if (const char* v = one_of(tags("man_made"), kTowers)) return v;
  static constexpr std::array<std::string_view, 4> kHistoric{"castle", "monument", "palace",
                                                             "fort"};
  if (const char* v = one_of(tags("historic"), kHistoric)) return v;
  static constexpr std::array<std::string_view, 3> kTourism{"attraction", "museum", "viewpoint"};
  if (const char* v = one_of(tags("tourism"), kTourism)) return v;
  return "";
}

bool is_landmark(const TagLookup& tags, double height_m) {
  if (!landmark_kind(tags).empty()) return true;
  if (tags("wikidata") != nullptr && is_building(tags)) return true;
  return height_m >= 60.0;
}

bool is_highway(const TagLookup& tags) {
  return tags("highway") != nullptr;
}

bool is_railway(const TagLookup& tags) {
  static constexpr std::array<std::string_view, 6> kRail{"rail",   "tram",         "light_rail",
                                                         "subway", "narrow_gauge", "monorail"};
  return one_of(tags("railway"), kRail) != nullptr;
}

std::optional<StreetClass> street_class(const TagLookup& tags) {
  const char* h = tags("highway");
  if (h == nullptr) {
    if (is_railway(tags)) return StreetClass::rail;
    return std::nullopt;
  }
  std::string_view v(h);
  if (v.size() > 5 && v.substr(v.size() - 5) == "_link") v.remove_suffix(5);
  struct Entry {
    std::string_view value;
    StreetClass cls;
  };
  static constexpr std::array<Entry, 20> kTable{{
      {"motorway", StreetClass::motorway},
      {"trunk", StreetClass::trunk},
      {"primary", StreetClass::primary},
      {"secondary", StreetClass::secondary},
      {"tertiary", StreetClass::tertiary},
      {"residential", StreetClass::residential},
      {"unclassified", StreetClass::residential},
      {"living_street", StreetClass::residential},
      {"road", StreetClass::residential},
      {"service", StreetClass::service},
      {"pedestrian", StreetClass::pedestrian},
      {"footway", StreetClass::path},
      {"path", StreetClass::path},
      {"cycleway", StreetClass::path},
      {"steps", StreetClass::path},
      {"track", StreetClass::path},
      {"bridleway", StreetClass::path},
      {"corridor", StreetClass::path},
      {"busway", StreetClass::service},
      {"raceway", StreetClass::service},
  }};
  for (const Entry& e : kTable) {
    if (e.value == v) return e.cls;
  }
  return std::nullopt;  // proposed, construction, platform, elevator, bus_stop, ...
}

double street_width_m(StreetClass street_class, const TagLookup& tags) {
  if (auto w = parse_number(tags("width")); w && *w > 0.5 && *w < 100.0) return *w;
  if (auto lanes = parse_number(tags("lanes")); lanes && *lanes >= 1.0 && *lanes <= 12.0) {
    return *lanes * 3.25;
  }
  switch (street_class) {
    case StreetClass::motorway:
      return 14.0;
    case StreetClass::trunk:
      return 12.0;
    case StreetClass::primary:
      return 10.0;
    case StreetClass::secondary:
      return 9.0;
    case StreetClass::tertiary:
      return 8.0;
    case StreetClass::residential:
      return 6.0;
    case StreetClass::service:
      return 4.0;
    case StreetClass::pedestrian:
      return 4.0;
    case StreetClass::path:
      return 2.0;
    case StreetClass::rail:
      return 3.0;
  }
  return 6.0;
}

std::string street_class_name(StreetClass street_class) {
  switch (street_class) {
    case StreetClass::motorway:
      return "motorway";
    case StreetClass::trunk:
      return "trunk";
    case StreetClass::primary:
      return "primary";
    case StreetClass::secondary:
      return "secondary";
    case StreetClass::tertiary:
      return "tertiary";
    case StreetClass::residential:
      return "residential";
    case StreetClass::service:
      return "service";
    case StreetClass::pedestrian:
      return "pedestrian";
    case StreetClass::path:
      return "path";
    case StreetClass::rail:
      return "rail";
  }
  return "residential";
}

bool is_major_street(StreetClass street_class) {
  return street_class <= StreetClass::tertiary;
}

bool is_water_area(const TagLookup& tags, std::string* kind) {
  std::string k;
  if (equals(tags("natural"), "water")) {
    const char* water = tags("water");
    k = water != nullptr ? water : "water";
  } else if (equals(tags("waterway"), "riverbank")) {
    k = "river";
  } else if (equals(tags("landuse"), "reservoir") || equals(tags("landuse"), "basin")) {
    k = tags("landuse");
  } else if (equals(tags("natural"), "bay")) {
    k = "sea";
  } else {
    return false;
  }
  if (kind != nullptr) *kind = k;
  return true;
}

bool is_waterway_line(const TagLookup& tags, double* width_m) {
  const char* v = tags("waterway");
  double w = 0.0;
  if (equals(v, "river")) {
    w = 20.0;
  } else if (equals(v, "canal")) {
    w = 12.0;
  } else if (equals(v, "stream")) {
    w = 3.0;
  } else if (equals(v, "drain") || equals(v, "ditch")) {
    w = 1.5;
  } else {
    return false;
  }
  if (auto tagged = parse_number(tags("width")); tagged && *tagged > 0.3) w = *tagged;
  if (width_m != nullptr) *width_m = w;
  return true;
}

bool is_green_area(const TagLookup& tags, std::string* kind) {
  static constexpr std::array<std::string_view, 5> kLeisure{"park", "garden", "golf_course",
                                                            "pitch", "nature_reserve"};
  static constexpr std::array<std::string_view, 7> kLanduse{
      "grass", "forest", "meadow", "recreation_ground", "village_green", "cemetery", "orchard"};
  static constexpr std::array<std::string_view, 4> kNatural{"wood", "scrub", "grassland", "heath"};
  const char* k = one_of(tags("leisure"), kLeisure);
  if (k == nullptr) k = one_of(tags("landuse"), kLanduse);
  if (k == nullptr) k = one_of(tags("natural"), kNatural);
  if (k == nullptr) return false;
  if (kind != nullptr) *kind = k;
  return true;
}

bool is_coastline(const TagLookup& tags) {
  return equals(tags("natural"), "coastline");
}

}  // namespace berann::bake::osm
