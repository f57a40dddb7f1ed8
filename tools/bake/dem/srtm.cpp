#include "bake/dem/srtm.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <regex>

#include <berann/core/angle.hpp>
#include <berann/core/file_io.hpp>
#include "bake/dem/zip_archive.hpp"

namespace berann::bake {
namespace {

constexpr std::size_t kSrtm3Bytes = 1201u * 1201u * 2u;
constexpr std::size_t kSrtm1Bytes = 3601u * 3601u * 2u;

bool ends_with_hgt(const std::string& name) {
  if (name.size() < 4) return false;
  std::string tail = name.substr(name.size() - 4);
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == ".hgt" && name.find("__MACOSX") == std::string::npos;
}

bool ends_with_zip(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".zip";
}

// "N43E007" at the start of the file name -> SW corner.
Status parse_tile_name(const std::string& file_name, const std::string& path, SrtmTile& tile) {
  static const std::regex name(R"(^([NSns])(\d{1,2})([EWew])(\d{1,3}))");
  std::smatch m;
  if (!std::regex_search(file_name, m, name))
    return Error{path + ": tile name '" + file_name +
                 "' does not give the SW corner (expected like N43E007.hgt)"};
  const int lat = std::stoi(m[2].str());
  const int lon = std::stoi(m[4].str());
  const bool south = std::toupper(static_cast<unsigned char>(m[1].str()[0])) == 'S';
  const bool west = std::toupper(static_cast<unsigned char>(m[3].str()[0])) == 'W';
  if (lat > 89 || lon > 179)
    return Error{path + ": tile name '" + file_name + "' is outside the globe"};
  tile.south_lat_deg = south ? -lat : lat;
  tile.west_lon_deg = west ? -lon : lon;
  tile.name = m[0].str();
  return ok_status();
}

// "<path> (<entry>): <n> bytes is not an SRTM tile (expected ...)".
Error wrong_size(const std::string& path, const std::string& file_name, std::uintmax_t size) {
  return Error{path +
               (file_name != std::filesystem::path(path).filename().string()
                    ? " (" + file_name + ")"
                    : std::string()) +
               ": " + std::to_string(size) +
               " bytes is not an SRTM tile (expected 2884802 bytes for SRTM3 1201x1201 or "
               "25934402 for SRTM1 3601x3601)"};
}

// 1e-09, 0.5, 66.7: for messages.
std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", v);
  return text;
}

std::size_t index_of(const SrtmTile& t, int row, int col) {
  return static_cast<std::size_t>(row) * static_cast<std::size_t>(t.samples) +
         static_cast<std::size_t>(col);
}

// Voids: layer by layer from the outside in, each void the inverse-distance mean of its
// known 8-neighbours (known = valid or filled in an earlier layer); then Gauss-Seidel Laplace
// relaxation of the filled samples only, so large voids do not keep the layers' terraces.
void fill_voids(SrtmTile& t) {
  const int n = t.samples;
  std::vector<std::uint8_t> known(t.raw.size());
  t.filled_m.resize(t.raw.size());
  std::vector<std::size_t> voids;
  for (std::size_t k = 0; k < t.raw.size(); ++k) {
    known[k] = t.raw[k] != kSrtmVoid;
    t.filled_m[k] = known[k] ? static_cast<float>(t.raw[k]) : 0.0f;
    if (!known[k]) voids.push_back(k);
  }
  t.void_count = voids.size();
  if (voids.empty()) return;

  constexpr double kDiagonal = 1.0 / std::numbers::sqrt2;
  std::vector<std::size_t> pending = voids, next;
  std::vector<std::pair<std::size_t, float>> layer;
  while (!pending.empty()) {
    layer.clear();
    next.clear();
    for (std::size_t k : pending) {
      const int row = static_cast<int>(k / static_cast<std::size_t>(n));
      const int col = static_cast<int>(k % static_cast<std::size_t>(n));
      double sum = 0.0, weight = 0.0;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int r = row + dr, c = col + dc;
          if ((dr == 0 && dc == 0) || r < 0 || c < 0 || r >= n || c >= n) continue;
          const std::size_t q = index_of(t, r, c);
          if (!known[q]) continue;
          const double w = (dr != 0 && dc != 0) ? kDiagonal : 1.0;
          sum += w * static_cast<double>(t.filled_m[q]);
          weight += w;
        }
      }
      if (weight > 0.0)
        layer.emplace_back(k, static_cast<float>(sum / weight));
      else
        next.push_back(k);
    }
    if (layer.empty()) break;  // cannot happen while one valid sample exists
    for (const auto& [k, h] : layer) {
      t.filled_m[k] = h;
      known[k] = 1;
    }
    pending.swap(next);
  }

  for (int iteration = 0; iteration < 500; ++iteration) {
    double largest_change = 0.0;
    for (std::size_t k : voids) {
      const int row = static_cast<int>(k / static_cast<std::size_t>(n));
      const int col = static_cast<int>(k % static_cast<std::size_t>(n));
      double sum = 0.0;
      int count = 0;
      const int rs[4] = {row - 1, row + 1, row, row};
      const int cs[4] = {col, col, col - 1, col + 1};
      for (int e = 0; e < 4; ++e) {
        if (rs[e] < 0 || cs[e] < 0 || rs[e] >= n || cs[e] >= n) continue;
        sum += static_cast<double>(t.filled_m[index_of(t, rs[e], cs[e])]);
        ++count;
      }
      const auto h = static_cast<float>(sum / count);
      largest_change = std::max(largest_change, static_cast<double>(std::abs(h - t.filled_m[k])));
      t.filled_m[k] = h;
    }
    if (largest_change < 0.01) break;
  }
}

double fractional_row(const SrtmTile& t, double lat_deg) {
  return (t.south_lat_deg + 1.0 - lat_deg) / t.step_deg();
}
double fractional_col(const SrtmTile& t, double lon_deg) {
  return (lon_deg - t.west_lon_deg) / t.step_deg();
}

}  // namespace

Result<SrtmTile> read_srtm_tile(const std::string& path) {
  std::vector<std::uint8_t> bytes;
  std::string file_name = std::filesystem::path(path).filename().string();
  if (ends_with_zip(path)) {
    std::string entry;
    Result<std::vector<std::uint8_t>> read =
        read_zip_entry(path, ends_with_hgt, "*.hgt", kSrtm1Bytes, &entry);
    if (!read) return read.error();
    bytes = std::move(*read);
    file_name = std::filesystem::path(entry).filename().string();
  } else {
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > kSrtm1Bytes) return wrong_size(path, file_name, size);  // not read at all
    Result<std::vector<std::uint8_t>> read = read_binary_file(path);
    if (!read) return read.error();
    bytes = std::move(*read);
  }
  SrtmTile tile;
  if (bytes.size() == kSrtm3Bytes) {
    tile.samples = 1201;
  } else if (bytes.size() == kSrtm1Bytes) {
    tile.samples = 3601;
  } else {
    return wrong_size(path, file_name, bytes.size());
  }
  Status named = parse_tile_name(file_name, path, tile);
  if (!named) return named.error();
  tile.raw.resize(bytes.size() / 2);
  std::size_t valid = 0;
  for (std::size_t k = 0; k < tile.raw.size(); ++k) {
    tile.raw[k] = static_cast<std::int16_t>(static_cast<std::uint16_t>(bytes[2 * k] << 8) |
                                            static_cast<std::uint16_t>(bytes[2 * k + 1]));
    valid += tile.raw[k] != kSrtmVoid;
  }
  if (valid == 0) return Error{path + ": every sample is void (-32768); nothing to fill from"};
  fill_voids(tile);
  return tile;
}

std::int16_t srtm_sample(const SrtmTile& tile, double lat_deg, double lon_deg) {
  const int row =
      std::clamp(static_cast<int>(std::lround(fractional_row(tile, lat_deg))), 0, tile.samples - 1);
  const int col =
      std::clamp(static_cast<int>(std::lround(fractional_col(tile, lon_deg))), 0, tile.samples - 1);
  return tile.raw[index_of(tile, row, col)];
}

double srtm_height_at(const SrtmTile& tile, double lat_deg, double lon_deg) {
  const double last = tile.samples - 1;
  const double r = std::clamp(fractional_row(tile, lat_deg), 0.0, last);
  const double c = std::clamp(fractional_col(tile, lon_deg), 0.0, last);
  const int r0 = std::min(static_cast<int>(r), tile.samples - 2);
  const int c0 = std::min(static_cast<int>(c), tile.samples - 2);
  const double fr = r - r0, fc = c - c0;
  auto h = [&](int row, int col) {
    return static_cast<double>(tile.filled_m[index_of(tile, row, col)]);
  };
  return (h(r0, c0) * (1.0 - fc) + h(r0, c0 + 1) * fc) * (1.0 - fr) +
         (h(r0 + 1, c0) * (1.0 - fc) + h(r0 + 1, c0 + 1) * fc) * fr;
}

Result<TerrainGrid> import_srtm(const std::string& path, const LocalFrame& frame,
                                const glm::dvec2& min_enu, const glm::dvec2& max_enu,
                                ImportReport& report, const SrtmOptions& options) {
  if (!std::isfinite(min_enu.x) || !std::isfinite(min_enu.y) || !std::isfinite(max_enu.x) ||
      !std::isfinite(max_enu.y) || !(max_enu.x > min_enu.x) || !(max_enu.y > min_enu.y))
    return Error{path + ": empty terrain extent (max_enu must exceed min_enu on both axes)"};
  if (options.spacing_m != 0.0 && !(options.spacing_m >= kMinSpacing_m))
    return Error{path + ": terrain grid spacing_m " + number_text(options.spacing_m) +
                 " is not usable (expected 0 for the tile's own spacing, or at least " +
                 number_text(kMinSpacing_m) + " m)"};
  Result<SrtmTile> read = read_srtm_tile(path);
  if (!read) return read.error();
  const SrtmTile& tile = *read;
  report.count("dem:sample", tile.raw.size());
  if (tile.void_count > 0) report.count("dem:void_filled", tile.void_count);

  double spacing = options.spacing_m;
  if (!(spacing > 0.0)) {
    constexpr double kMetresPerDegree = 6378137.0 * std::numbers::pi / 180.0;
    spacing = tile.step_deg() * kMetresPerDegree *
              std::cos(Degrees(frame.origin().lat_deg).radians().value);
  }
  // In doubles first: a fine spacing over a wide extent must not overflow an int.
  const double columns = std::max(2.0, std::ceil((max_enu.x - min_enu.x) / spacing) + 1.0);
  const double rows = std::max(2.0, std::ceil((max_enu.y - min_enu.y) / spacing) + 1.0);
  if (columns * rows > static_cast<double>(kMaxGridPoints))
    return Error{path + ": terrain grid of " + number_text(columns) + " x " + number_text(rows) +
                 " points at spacing " + number_text(spacing) + " m exceeds " +
                 std::to_string(kMaxGridPoints) +
                 " points (expected a smaller extent or a larger spacing_m)"};
  TerrainGrid grid;
  grid.origin = min_enu;
  grid.columns = static_cast<int>(columns);
  grid.rows = static_cast<int>(rows);
  grid.spacing_x_m = (max_enu.x - min_enu.x) / (grid.columns - 1);
  grid.spacing_y_m = (max_enu.y - min_enu.y) / (grid.rows - 1);
  grid.heights_m.resize(static_cast<std::size_t>(grid.columns) *
                        static_cast<std::size_t>(grid.rows));

  std::size_t outside = 0;
  for (int j = 0; j < grid.rows; ++j) {
    for (int i = 0; i < grid.columns; ++i) {
      const glm::dvec3 enu(min_enu.x + i * grid.spacing_x_m, min_enu.y + j * grid.spacing_y_m, 0.0);
      GeoPoint geo = frame.to_geo(enu);
      if (geo.lat_deg < tile.south_lat_deg || geo.lat_deg > tile.south_lat_deg + 1 ||
          geo.lon_deg < tile.west_lon_deg || geo.lon_deg > tile.west_lon_deg + 1)
        ++outside;
      geo.alt_m = srtm_height_at(tile, geo.lat_deg, geo.lon_deg);
      grid.heights_m[static_cast<std::size_t>(j) * static_cast<std::size_t>(grid.columns) +
                     static_cast<std::size_t>(i)] = static_cast<float>(frame.to_enu(geo).z);
    }
  }
  if (outside > 0) {
    report.count("dem:outside_tile", outside);
    report.warn(path + ": " + std::to_string(outside) + " terrain grid points lie outside tile " +
                tile.name + "; they take the tile's edge height");
  }
  report.count("terrain_grid_point", grid.heights_m.size());
  return grid;
}

}  // namespace berann::bake
