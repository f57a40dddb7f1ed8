#include "bake/synth/synth_city.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/file_io.hpp>
#include <berann/geo/route_file.hpp>

namespace berann::bake {

namespace {

using Tags = std::vector<std::pair<std::string, std::string>>;

// xorshift64*: the same sequence on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 1) {}
  std::uint64_t next() {
    state_ ^= state_ >> 12;
    state_ ^= state_ << 25;
    state_ ^= state_ >> 27;
    return state_ * 0x2545F4914F6CDD1Dull;
  }
  double uniform(double a, double b) {
    return a + (b - a) * static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
  }
  int range(int a, int b) {
    return a + static_cast<int>(next() % static_cast<std::uint64_t>(b - a + 1));
  }

 private:
  std::uint64_t state_;
};

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

class OsmWriter {
 public:
  explicit OsmWriter(const LocalFrame& frame) : frame_(frame) {}

  std::int64_t node(const glm::dvec2& enu, const Tags& tags = {}) {
    const GeoPoint g = frame_.to_geo({enu.x, enu.y, 0.0});
    char line[160];
    std::snprintf(line, sizeof line, "  <node id=\"%lld\" version=\"1\" lat=\"%.7f\" lon=\"%.7f\"",
                  static_cast<long long>(next_node_), g.lat_deg, g.lon_deg);
    nodes_ += line;
    write_tags(nodes_, tags, "node");
    return next_node_++;
  }

  std::int64_t way(const std::vector<glm::dvec2>& points, const Tags& tags, bool closed) {
    std::vector<std::int64_t> ids;
    for (const auto& p : points) ids.push_back(node(p));
    if (closed) ids.push_back(ids.front());
    ways_ += "  <way id=\"" + std::to_string(next_way_) + "\" version=\"1\">\n";
    for (std::int64_t id : ids) ways_ += "    <nd ref=\"" + std::to_string(id) + "\"/>\n";
    for (const auto& [k, v] : tags)
      ways_ += "    <tag k=\"" + k + "\" v=\"" + xml_escape(v) + "\"/>\n";
    ways_ += "  </way>\n";
    return next_way_++;
  }

  void multipolygon(std::int64_t outer, std::int64_t inner, const Tags& tags) {
    relations_ += "  <relation id=\"" + std::to_string(next_relation_++) + "\" version=\"1\">\n";
    relations_ +=
        "    <member type=\"way\" ref=\"" + std::to_string(outer) + "\" role=\"outer\"/>\n";
    relations_ +=
        "    <member type=\"way\" ref=\"" + std::to_string(inner) + "\" role=\"inner\"/>\n";
    relations_ += "    <tag k=\"type\" v=\"multipolygon\"/>\n";
    for (const auto& [k, v] : tags) {
      relations_ += "    <tag k=\"" + k + "\" v=\"" + xml_escape(v) + "\"/>\n";
    }
    relations_ += "  </relation>\n";
  }

  std::string finish(double half_size_m) const {
    const GeoPoint sw = frame_.to_geo({-half_size_m, -half_size_m, 0.0});
    const GeoPoint ne = frame_.to_geo({half_size_m, half_size_m, 0.0});
    char bounds[200];
    std::snprintf(bounds, sizeof bounds,
                  "  <bounds minlat=\"%.7f\" minlon=\"%.7f\" maxlat=\"%.7f\" maxlon=\"%.7f\"/>\n",
                  sw.lat_deg, sw.lon_deg, ne.lat_deg, ne.lon_deg);
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<osm version=\"0.6\" "
           "generator=\"berann-bake synth\">\n" +
           std::string(bounds) + nodes_ + ways_ + relations_ + "</osm>\n";
  }

 private:
  static void write_tags(std::string& out, const Tags& tags, const char* element) {
    if (tags.empty()) {
      out += "/>\n";
      return;
    }
    out += ">\n";
    for (const auto& [k, v] : tags)
      out += "    <tag k=\"" + k + "\" v=\"" + xml_escape(v) + "\"/>\n";
    out += std::string("  </") + element + ">\n";
  }

  const LocalFrame& frame_;
  std::string nodes_, ways_, relations_;
  std::int64_t next_node_ = 1, next_way_ = 1, next_relation_ = 1;
};

constexpr double kBlockM = 130.0;
constexpr double kRiverHalfWidthM = 18.0;

double river_x(double y) {
  return 350.0 + 180.0 * std::sin(y / 420.0);
}
double arterial_y(double x) {
  return -150.0 + 260.0 * std::sin(x / 520.0 + 0.3);
}

const char* const kStreetNames[] = {
    "Rue des Tilleuls",  "Avenue du Port", "Rue de la Gare", "Boulevard Berann", "Rue des Écoles",
    "Quai de l'Écluse",  "Rue Haute",      "Rue du Moulin",  "Avenue des Pins",  "Rue Saint-Roch",
    "Chemin des Vignes", "Rue Neuve",      "Rue du Château", "Avenue de la Mer", "Rue des Arts"};

std::string street_name(int index) {
  constexpr int n = sizeof(kStreetNames) / sizeof(kStreetNames[0]);
  std::string name = kStreetNames[index % n];
  if (index >= n) name += " " + std::to_string(index / n + 1);
  return name;
}

// A street split into ways at river crossings, with bridge=yes and layer=1 on the crossing.
void write_street(OsmWriter& osm, const std::vector<glm::dvec2>& points, const Tags& tags,
                  std::size_t& streets) {
  std::vector<glm::dvec2> piece;
  bool on_bridge = false;
  auto flush = [&](bool bridge) {
    if (piece.size() < 2) return;
    Tags t = tags;
    if (bridge) {
      t.emplace_back("bridge", "yes");
      t.emplace_back("layer", "1");
    }
    osm.way(piece, t, false);
    ++streets;
  };
  for (std::size_t k = 0; k < points.size(); ++k) {
    const glm::dvec2& p = points[k];
    const bool over_river = std::abs(p.x - river_x(p.y)) < kRiverHalfWidthM + 10.0;
    if (k > 0 && over_river != on_bridge) {
      piece.push_back(p);
      flush(on_bridge);
      piece.clear();
    }
    on_bridge = over_river;
    piece.push_back(p);
  }
  flush(on_bridge);
}

std::vector<glm::dvec2> straight(glm::dvec2 a, glm::dvec2 b) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  const int steps = std::max(1, static_cast<int>(length / 26.0));
  std::vector<glm::dvec2> points;
  for (int k = 0; k <= steps; ++k) points.push_back(a + (b - a) * (static_cast<double>(k) / steps));
  return points;
}

std::vector<glm::dvec2> arterial_points(double half) {
  std::vector<glm::dvec2> pts;
  for (double x = -half + 20.0; x <= half - 20.0; x += 25.0) pts.emplace_back(x, arterial_y(x));
  return pts;
}

std::vector<glm::dvec2> rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

struct Block {
  double x0, y0, x1, y1;
  glm::dvec2 center() const { return {0.5 * (x0 + x1), 0.5 * (y0 + y1)}; }
};

void write_buildings(OsmWriter& osm, const Block& b, Rng& rng, std::size_t& count,
                     std::size_t target, double half) {
  const double margin = 12.0;
  const double inner_w = (b.x1 - b.x0) - 2 * margin;
  const double inner_h = (b.y1 - b.y0) - 2 * margin;
  const double cell_w = inner_w / 3.0;
  const double cell_h = inner_h / 3.0;
  const double dist = std::hypot(b.center().x, b.center().y);
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3 && count < target; ++i) {
      if (i == 1 && j == 1 && rng.range(0, 2) != 0) continue;  // courtyards
      const double w = cell_w * rng.uniform(0.6, 0.9);
      const double h = cell_h * rng.uniform(0.6, 0.9);
      const double cx = b.x0 + margin + cell_w * (i + 0.5);
      const double cy = b.y0 + margin + cell_h * (j + 0.5);
      int levels = rng.range(2, 5);
      if (dist < 0.4 * half) levels += rng.range(0, 7);
      Tags tags{{"building", levels > 6 ? "apartments" : "residential"}};
      if (rng.range(0, 4) == 0) {
        char height[16];
        std::snprintf(height, sizeof height, "%.1f", levels * 3.2);
        tags.emplace_back("height", height);
      } else {
        tags.emplace_back("building:levels", std::to_string(levels));
      }
      osm.way(rect(cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2), tags, true);
      ++count;
    }
  }
}

Status write_dem(const std::string& path, const LocalFrame& frame) {
  constexpr int kSamples = 1201;
  const double lat0 = std::floor(frame.origin().lat_deg);
  const double lon0 = std::floor(frame.origin().lon_deg);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(kSamples) * kSamples * 2);
  // Equirectangular approximation around the origin: the synthetic hills need no geodesy.
  const double m_per_deg_lat = 111132.0;
  const double m_per_deg_lon =
      111320.0 * std::cos(frame.origin().lat_deg * 3.14159265358979 / 180.0);
  for (int r = 0; r < kSamples; ++r) {
    const double lat = lat0 + 1.0 - r / 1200.0;
    for (int c = 0; c < kSamples; ++c) {
      const double lon = lon0 + c / 1200.0;
      const double x = (lon - frame.origin().lon_deg) * m_per_deg_lon;
      const double y = (lat - frame.origin().lat_deg) * m_per_deg_lat;
      const auto h = static_cast<std::int16_t>(std::lround(synth_terrain_height_m(x, y)));
      const std::size_t i = (static_cast<std::size_t>(r) * kSamples + c) * 2;
      bytes[i] = static_cast<std::uint8_t>((static_cast<std::uint16_t>(h) >> 8) & 0xFF);
      bytes[i + 1] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(h) & 0xFF);
    }
  }
  return write_binary_file(path, bytes.data(), bytes.size());
}

}  // namespace

double synth_terrain_height_m(double x, double y) {
  auto bump = [](double dx, double dy, double sigma) {
    return std::exp(-(dx * dx + dy * dy) / (2.0 * sigma * sigma));
  };
  const double r = std::abs(x - river_x(y));
  double h = 20.0 + 70.0 * bump(x - 900.0, y - 800.0, 500.0) +
             55.0 * bump(x + 1000.0, y + 900.0, 450.0) +
             10.0 * std::sin(x / 700.0) * std::cos(y / 900.0);
  h -= 12.0 * std::exp(-r * r / (2.0 * 90.0 * 90.0));  // the river's valley
  return std::max(h, 2.0);
}

double synth_half_size_m(std::size_t buildings) {
  return 1300.0 * std::sqrt(std::max(1.0, double(buildings) / 3000.0));
}

Result<SynthFiles> write_synth_city(const std::string& dir, const SynthOptions& options) {
  if (Status s = validate(options.center); !s.ok()) return s.error();
  if (options.target_buildings > kMaxSynthBuildings)
    return Error{"synth: --buildings " + std::to_string(options.target_buildings) +
                 " is more than a synthetic city holds (" + std::to_string(kMaxSynthBuildings) +
                 ": it is written from memory, ~1.6 GB resident a million buildings)"};
  if (Status s = make_directories(dir); !s.ok()) return s.error();
  const LocalFrame frame(options.center);
  OsmWriter osm(frame);
  Rng rng(options.seed);
  SynthFiles files;
  const double half =
      options.half_size_m > 0.0 ? options.half_size_m : synth_half_size_m(options.target_buildings);
  files.half_size_m = half;
  const int lines = static_cast<int>(2 * half / kBlockM);

  // Streets: a grid (every fourth line secondary), skipped where it would run along the river.
  int name_index = 0;
  for (int i = 0; i <= lines; ++i) {
    const double v = -half + i * kBlockM;
    const Tags cls{{"highway", i % 4 == 0 ? "secondary" : "residential"}};
    Tags ew = cls;
    ew.emplace_back("name", street_name(name_index++));
    write_street(osm, straight({-half, v}, {half, v}), ew, files.streets);
    bool near_river = false;
    for (double y = -half; y <= half; y += 50.0) near_river |= std::abs(v - river_x(y)) < 60.0;
    if (near_river) continue;
    Tags ns = cls;
    ns.emplace_back("name", street_name(name_index++));
    write_street(osm, straight({v, -half}, {v, half}), ns, files.streets);
  }
  // The curved arterial (primary, 4 lanes), bridged over the river.
  write_street(osm, arterial_points(half),
               {{"highway", "primary"}, {"lanes", "4"}, {"name", "Boulevard du Panorama"}},
               files.streets);
  // The river: a centreline and its water area.
  {
    std::vector<glm::dvec2> center, bank;
    for (double y = -half - 100.0; y <= half + 100.0; y += 20.0) center.emplace_back(river_x(y), y);
    for (const auto& p : center) bank.emplace_back(p.x + kRiverHalfWidthM, p.y);
    for (auto it = center.rbegin(); it != center.rend(); ++it)
      bank.emplace_back(it->x - kRiverHalfWidthM, it->y);
    osm.way(center, {{"waterway", "river"}, {"name", "La Berane"}}, false);
    osm.way(bank, {{"natural", "water"}, {"water", "river"}, {"name", "La Berane"}}, true);
  }

  // Blocks: parks, a wood, landmarks, else buildings.
  const glm::dvec2 park_min{-half + 2 * kBlockM, -half + 13 * kBlockM};
  for (int j = 0; j < lines; ++j) {
    for (int i = 0; i < lines; ++i) {
      const Block b{-half + i * kBlockM + 8, -half + j * kBlockM + 8, -half + (i + 1) * kBlockM - 8,
                    -half + (j + 1) * kBlockM - 8};
      const glm::dvec2 c = b.center();
      if (std::abs(c.x - river_x(c.y)) < 110.0) continue;
      if (std::abs(c.y - arterial_y(c.x)) < 90.0) continue;
      if (i == 2 && j == 13) {
        // A park of 2 x 2 blocks with a pond: a multipolygon with a hole, and the pond itself.
        const double x0 = park_min.x + 8, y0 = park_min.y + 8;
        const double x1 = x0 + 2 * kBlockM - 16, y1 = y0 + 2 * kBlockM - 16;
        const std::int64_t outer = osm.way(rect(x0, y0, x1, y1), {}, true);
        std::vector<glm::dvec2> pond;
        for (int k = 0; k < 24; ++k) {
          const double a = -k * 2.0 * 3.14159265358979 / 24.0;  // clockwise
          pond.emplace_back(x0 + kBlockM + 45.0 * std::cos(a), y0 + kBlockM + 30.0 * std::sin(a));
        }
        const std::int64_t inner = osm.way(pond, {{"natural", "water"}, {"water", "pond"}}, true);
        osm.multipolygon(outer, inner, {{"leisure", "park"}, {"name", "Parc des Collines"}});
        osm.way({{x0 + 20, y0 + 20}, {x1 - 20, y1 - 20}}, {{"highway", "footway"}}, false);
        ++files.streets;
        continue;
      }
      if ((i == 3 || i == 2) && (j == 13 || j == 14)) continue;  // the park's other blocks
      if (i == lines - 4 && j == 3) {
        osm.way(rect(b.x0, b.y0, b.x1, b.y1),
                {{"natural", "wood"}, {"leaf_type", "broadleaved"}, {"name", "Bois Berann"}}, true);
        continue;
      }
      if (i == 5 && j == 4) {
        osm.way(rect(b.x0, b.y0, b.x1, b.y1), {{"landuse", "grass"}}, true);
        continue;
      }
      if (i == lines / 2 - 2 && j == lines / 2 + 2) {
        osm.way(rect(c.x - 30, c.y - 15, c.x + 30, c.y + 15),
                {{"building", "cathedral"},
                 {"amenity", "place_of_worship"},
                 {"height", "45"},
                 {"name", "Cathédrale Saint-Berann"}},
                true);
        ++files.buildings;
        continue;
      }
      if (i == lines / 2 + 4 && j == lines / 2 - 1) {
        osm.way(rect(c.x - 15, c.y - 15, c.x + 15, c.y + 15),
                {{"building", "office"},
                 {"height", "96"},
                 {"wikidata", "Q0"},
                 {"name", "Tour Panorama"}},
                true);
        ++files.buildings;
        continue;
      }
      if (i == lines / 2 - 5 && j == lines / 2 - 4) {
        osm.way(rect(c.x - 35, c.y - 25, c.x + 35, c.y + 25),
                {{"building", "museum"},
                 {"tourism", "museum"},
                 {"building:levels", "3"},
                 {"name", "Musée de la Carte"}},
                true);
        ++files.buildings;
        continue;
      }
      write_buildings(osm, b, rng, files.buildings, options.target_buildings, half);
    }
  }
  // A TV tower on the eastern hill, as a point landmark.
  osm.node({900.0, 800.0},
           {{"man_made", "tower"}, {"height", "140"}, {"name", "Tour de Télévision"}});

  files.osm_path = dir + "/city.osm";
  if (Status s = write_text_file(files.osm_path, osm.finish(half)); !s.ok()) return s.error();

  Route route;
  route.name = "Boulevard du Panorama";
  for (const auto& p : arterial_points(half)) route.points.push_back(frame.to_geo({p.x, p.y, 0.0}));
  files.route_path = dir + "/route.gpx";
  if (Status s = write_text_file(files.route_path, route_to_gpx(route)); !s.ok()) return s.error();

  char dem_name[32];
  std::snprintf(dem_name, sizeof dem_name, "N%02dE%03d.hgt",
                static_cast<int>(std::floor(options.center.lat_deg)),
                static_cast<int>(std::floor(options.center.lon_deg)));
  files.dem_path = dir + "/" + dem_name;
  if (Status s = write_dem(files.dem_path, frame); !s.ok()) return s.error();
  return files;
}

BakeInputs synth_city_bake_inputs(const SynthFiles& files) {
  BakeInputs in;
  in.osm_path = files.osm_path;
  in.dem_path = files.dem_path;
  in.route_path = files.route_path;
  // The whole synthetic city lies within 2 km of its route (a larger city: its half extent
  // and a margin).
  in.corridor_m = std::max(2000.0, files.half_size_m + 700.0);
  return in;
}

}  // namespace berann::bake
