// SRTM import: the real Monaco tile (spot heights, voids), synthetic tiles written here (void
// filling against a known surface) and the bad-file errors by their messages.
#include <gtest/gtest.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "bake/dem/srtm.hpp"
#include "bake/dem/zip_archive.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace berann::test {
namespace {

using bake::ImportReport;
using bake::SrtmTile;

struct SpotHeight {
  const char* name;
  double lat_deg, lon_deg;
  int height_m;
};
// ../shared/data/README.md
const SpotHeight kSpots[] = {
    {"Prince's Palace", 43.73146, 7.42010, 58},
    {"Port Hercule water", 43.73500, 7.42400, 0},
    {"near Mont Agel", 43.77060, 7.42470, 1065},
};

// A void and the lowest and highest valid samples on its rim (8-connected both ways).
struct VoidRegion {
  std::vector<std::size_t> samples;
  float lowest_rim_m = 1e9f;
  float highest_rim_m = -1e9f;
};

std::vector<VoidRegion> void_regions(const SrtmTile& tile) {
  const int n = tile.samples;
  std::vector<std::uint8_t> seen(tile.raw.size());
  std::vector<VoidRegion> regions;
  for (std::size_t start = 0; start < tile.raw.size(); ++start) {
    if (tile.raw[start] != bake::kSrtmVoid || seen[start]) continue;
    VoidRegion region;
    std::vector<std::size_t> stack{start};
    seen[start] = 1;
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      region.samples.push_back(k);
      const int row = static_cast<int>(k) / n, col = static_cast<int>(k) % n;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int r = row + dr, c = col + dc;
          if (r < 0 || c < 0 || r >= n || c >= n) continue;
          const auto q = static_cast<std::size_t>(r * n + c);
          if (tile.raw[q] != bake::kSrtmVoid) {
            region.lowest_rim_m = std::min(region.lowest_rim_m, static_cast<float>(tile.raw[q]));
            region.highest_rim_m = std::max(region.highest_rim_m, static_cast<float>(tile.raw[q]));
          } else if (!seen[q]) {
            seen[q] = 1;
            stack.push_back(q);
          }
        }
    }
    regions.push_back(std::move(region));
  }
  return regions;
}

TEST(Srtm, MonacoTileSpotHeightsAndVoids) {
  BERANN_REQUIRE_DATA(path, "dem/N43E007.hgt.zip");
  auto tile = bake::read_srtm_tile(path);
  ASSERT_TRUE(tile.ok()) << tile.error().message;
  EXPECT_EQ(tile->name, "N43E007");
  EXPECT_EQ(tile->south_lat_deg, 43);
  EXPECT_EQ(tile->west_lon_deg, 7);
  EXPECT_EQ(tile->samples, 1201);
  EXPECT_EQ(tile->void_count, 1595u);
  for (const SpotHeight& s : kSpots) {
    EXPECT_EQ(bake::srtm_sample(*tile, s.lat_deg, s.lon_deg), s.height_m) << s.name;
    EXPECT_NEAR(bake::srtm_height_at(*tile, s.lat_deg, s.lon_deg), s.height_m, 10.0) << s.name;
  }
  const auto [lo, hi] = std::minmax_element(tile->filled_m.begin(), tile->filled_m.end());
  EXPECT_GE(*lo, -11.0f) << "no void survives the fill";
  EXPECT_LE(*hi, 2064.0f);
  // Every filled void lies within the range of the valid samples around its void (the fill
  // and the relaxation only average known neighbours: the maximum principle).
  std::size_t checked = 0;
  for (const VoidRegion& region : void_regions(*tile)) {
    for (std::size_t k : region.samples) {
      EXPECT_GE(tile->filled_m[k], region.lowest_rim_m - 0.01f) << "sample " << k;
      EXPECT_LE(tile->filled_m[k], region.highest_rim_m + 0.01f) << "sample " << k;
    }
    checked += region.samples.size();
  }
  EXPECT_EQ(checked, 1595u);
}

TEST(Srtm, MonacoGridAndMeshCarryNoVoid) {
  BERANN_REQUIRE_DATA(path, "dem/N43E007.hgt.zip");
  LocalFrame frame(GeoPoint{43.7384, 7.4246, 0.0});
  ImportReport report;
  auto grid =
      bake::import_srtm(path, frame, glm::dvec2(-3000, -2000), glm::dvec2(3000, 5000), report);
  ASSERT_TRUE(grid.ok()) << grid.error().message;
  EXPECT_EQ(report.get("dem:sample"), 1201u * 1201u);
  EXPECT_EQ(report.get("dem:void_filled"), 1595u);
  EXPECT_EQ(report.get("dem:outside_tile"), 0u);
  EXPECT_EQ(grid->origin, glm::dvec2(-3000, -2000));
  EXPECT_NEAR(grid->origin.x + (grid->columns - 1) * grid->spacing_x_m, 3000.0, 1e-6);
  EXPECT_NEAR(grid->origin.y + (grid->rows - 1) * grid->spacing_y_m, 5000.0, 1e-6);
  EXPECT_LT(grid->spacing_x_m, 70.0);  // about the tile's 3" east-west spacing (67 m)
  for (const SpotHeight& s : kSpots) {
    const glm::dvec3 at =
        frame.to_enu(GeoPoint{s.lat_deg, s.lon_deg, static_cast<double>(s.height_m)});
    EXPECT_NEAR(bake::terrain_height_at(*grid, at.x, at.y), at.z, 10.0) << s.name;
  }
  const Mesh mesh = bake::build_terrain_mesh(*grid, 42);
  ASSERT_EQ(mesh.vertices.size(), grid->heights_m.size());
  for (const MeshVertex& v : mesh.vertices) {
    ASSERT_GT(v.position.z, -100.0f) << "a void (-32768) reached the mesh";
    ASSERT_LT(v.position.z, 2100.0f);
  }
}

// A synthetic SRTM3 tile: a tilted plane h = row + 2 col (every sample in range), with
// `voids` written as -32768.
std::string plane_tile_bytes(const std::function<bool(int, int)>& is_void) {
  std::string bytes(1201u * 1201u * 2u, '\0');
  for (int row = 0; row < 1201; ++row) {
    for (int col = 0; col < 1201; ++col) {
      const auto h =
          static_cast<std::uint16_t>(is_void(row, col) ? bake::kSrtmVoid : row / 4 + col / 2);
      const std::size_t k =
          2u * (static_cast<std::size_t>(row) * 1201u + static_cast<std::size_t>(col));
      bytes[k] = static_cast<char>(h >> 8);
      bytes[k + 1] = static_cast<char>(h & 0xFF);
    }
  }
  return bytes;
}

TEST(Srtm, VoidFillRecoversASmoothSurface) {
  TempDir dir;
  // A 40 x 40 hole in the middle and a void corner (filled from one side only).
  const auto hole = [](int r, int c) {
    return (r >= 500 && r < 540 && c >= 600 && c < 640) || (r < 3 && c < 3);
  };
  const std::string path = dir.write("S12W077.hgt", plane_tile_bytes(hole));
  auto tile = bake::read_srtm_tile(path);
  ASSERT_TRUE(tile.ok()) << tile.error().message;
  EXPECT_EQ(tile->south_lat_deg, -12);
  EXPECT_EQ(tile->west_lon_deg, -77);
  EXPECT_EQ(tile->void_count, 40u * 40u + 9u);
  double worst = 0.0;
  for (int r = 0; r < 1201; ++r)
    for (int c = 0; c < 1201; ++c)
      if (hole(r, c))
        worst = std::max(
            worst,
            std::abs(static_cast<double>(tile->filled_m[static_cast<std::size_t>(r) * 1201 + c]) -
                     (r / 4.0 + c / 2.0)));
  // The relaxation reproduces a plane (harmonic) up to the integer steps of the samples.
  EXPECT_LT(worst, 1.5);
  EXPECT_EQ(bake::srtm_sample(*tile, -12.0 + 1.0 - 520.0 / 1200.0, -77.0 + 620.0 / 1200.0),
            bake::kSrtmVoid);
}

TEST(Srtm, Srtm1TilesAreReadByTheirSize) {
  TempDir dir;
  // 3601 x 3601 samples of 0x0102 = 258 m, one void at row 100, column 200.
  std::string bytes(3601u * 3601u * 2u, '\0');
  for (std::size_t k = 0; k < bytes.size(); k += 2) {
    bytes[k] = '\x01';
    bytes[k + 1] = '\x02';
  }
  const std::size_t void_at = 2u * (100u * 3601u + 200u);
  bytes[void_at] = '\x80';
  bytes[void_at + 1] = '\0';
  auto tile = bake::read_srtm_tile(dir.write("n47e008.hgt", bytes));
  ASSERT_TRUE(tile.ok()) << tile.error().message;
  EXPECT_EQ(tile->samples, 3601);
  EXPECT_EQ(tile->south_lat_deg, 47);
  EXPECT_EQ(tile->west_lon_deg, 8);
  EXPECT_EQ(tile->void_count, 1u);
  EXPECT_EQ(bake::srtm_sample(*tile, 48.0 - 100.0 / 3600.0, 8.0 + 200.0 / 3600.0), bake::kSrtmVoid);
  EXPECT_EQ(bake::srtm_sample(*tile, 47.5, 8.5), 258);
  EXPECT_FLOAT_EQ(tile->filled_m[100u * 3601u + 200u], 258.0f);
}

struct BadDem {
  const char* name;
  std::string file_name;
  std::size_t size_bytes;
  std::string expected;  // after "<path>: "
};

class SrtmError : public ::testing::TestWithParam<BadDem> {};

TEST_P(SrtmError, NamesFileAndWhat) {
  const BadDem& c = GetParam();
  TempDir dir;
  const std::string path = dir.write(c.file_name, std::string(c.size_bytes, '\x01'));
  LocalFrame frame(GeoPoint{43.7, 7.4, 0.0});
  ImportReport report;
  auto grid = bake::import_srtm(path, frame, glm::dvec2(-100), glm::dvec2(100), report);
  ASSERT_FALSE(grid.ok());
  EXPECT_EQ(grid.error().message, path + ": " + c.expected);
}

INSTANTIATE_TEST_SUITE_P(
    BadFiles, SrtmError,
    ::testing::Values(
        BadDem{"wrong_size", "N43E007.hgt", 1000,
               "1000 bytes is not an SRTM tile (expected 2884802 bytes for SRTM3 1201x1201 or "
               "25934402 for SRTM1 3601x3601)"},
        BadDem{"one_row_short", "N43E007.hgt", 1201u * 1200u * 2u,
               "2882400 bytes is not an SRTM tile (expected 2884802 bytes for SRTM3 1201x1201 or "
               "25934402 for SRTM1 3601x3601)"},
        BadDem{"no_corner_in_name", "monaco.hgt", 1201u * 1201u * 2u,
               "tile name 'monaco.hgt' does not give the SW corner (expected like N43E007.hgt)"}),
    [](const ::testing::TestParamInfo<BadDem>& p) { return std::string(p.param.name); });

TEST(Srtm, OtherErrorsNameTheFile) {
  TempDir dir;
  LocalFrame frame(GeoPoint{43.7, 7.4, 0.0});
  ImportReport report;
  // Every sample 0x8000 = -32768.
  std::string voids(1201u * 1201u * 2u, '\0');
  for (std::size_t k = 0; k < voids.size(); k += 2) voids[k] = '\x80';
  const std::string void_path = dir.write("N44E007.hgt", voids);
  auto a = bake::read_srtm_tile(void_path);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().message, void_path + ": every sample is void (-32768); nothing to fill from");

  const std::string not_zip = dir.write("N43E007.hgt.zip", "not a zip");
  auto b = bake::read_srtm_tile(not_zip);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().message,
            "cannot open " + not_zip + " as a zip archive (missing or not a zip)");

  auto c = bake::import_srtm(void_path, frame, glm::dvec2(0), glm::dvec2(0, 10), report);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().message,
            void_path + ": empty terrain extent (max_enu must exceed min_enu on both axes)");
}

TEST(Srtm, GridSpacingAndSizeAreChecked) {
  TempDir dir;
  const std::string path =
      dir.write("N43E007.hgt", plane_tile_bytes([](int, int) { return false; }));
  LocalFrame frame(GeoPoint{43.7, 7.4, 0.0});
  const std::string spacing_error =
      " is not usable (expected 0 for the tile's own spacing, or at least 0.1 m)";
  struct Case {
    double spacing_m;
    glm::dvec2 max_enu;
    std::string expected;  // after "<path>: "
  };
  const Case cases[] = {
      {1e-9, glm::dvec2(100), "terrain grid spacing_m 1e-09" + spacing_error},
      {-5.0, glm::dvec2(100), "terrain grid spacing_m -5" + spacing_error},
      {std::nan(""), glm::dvec2(100), "terrain grid spacing_m nan" + spacing_error},
      {1.0, glm::dvec2(1e5),
       "terrain grid of 100001 x 100001 points at spacing 1 m exceeds 16777216 points "
       "(expected a smaller extent or a larger spacing_m)"},
      {30.0, glm::dvec2(INFINITY, 100),
       "empty terrain extent (max_enu must exceed min_enu on both axes)"},
  };
  for (const Case& c : cases) {
    ImportReport report;
    auto grid = bake::import_srtm(path, frame, glm::dvec2(0), c.max_enu, report, {c.spacing_m});
    ASSERT_FALSE(grid.ok()) << c.expected;
    EXPECT_EQ(grid.error().message, path + ": " + c.expected);
  }
  ImportReport report;
  auto fine = bake::import_srtm(path, frame, glm::dvec2(0), glm::dvec2(100), report, {0.5});
  ASSERT_TRUE(fine.ok()) << fine.error().message;
  EXPECT_EQ(fine->columns, 201);
}

// A stored (uncompressed) zip of one entry, written byte by byte; its headers claim
// `claimed_bytes` uncompressed.
std::uint32_t crc32_of(const std::string& bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char ch : bytes) {
    crc ^= static_cast<std::uint8_t>(ch);
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::string stored_zip(const std::string& name, const std::string& data,
                       std::uint32_t claimed_bytes) {
  std::string out;
  auto u16 = [&](std::uint32_t v) {
    for (int i = 0; i < 2; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
  };
  auto u32 = [&](std::uint64_t v) {
    for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
  };
  const std::uint32_t crc = crc32_of(data);
  u32(0x04034b50);  // local file header
  u16(20), u16(0), u16(0), u16(0), u16(0), u32(crc), u32(data.size());
  u32(claimed_bytes);
  u16(static_cast<std::uint32_t>(name.size())), u16(0);
  out += name + data;
  const std::size_t directory_at = out.size();
  u32(0x02014b50);  // central directory record
  u16(45), u16(45), u16(0), u16(0), u16(0), u16(0), u32(crc), u32(data.size());
  u32(claimed_bytes);
  u16(static_cast<std::uint32_t>(name.size())), u16(0), u16(0), u16(0), u16(0);
  u32(0), u32(0);
  out += name;
  const std::size_t directory_bytes = out.size() - directory_at;
  u32(0x06054b50);  // end of central directory
  u16(0), u16(0), u16(1), u16(1), u32(directory_bytes), u32(directory_at), u16(0);
  return out;
}

TEST(Srtm, ZipClaimingGigabytesIsAnErrorBeforeAllocating) {
  TempDir dir;
  const std::string data = "not a tile, only 30 bytes long";
  // The writer is right: an honest archive reads back.
  const std::string honest = dir.write(
      "honest.zip", stored_zip("N43E007.hgt", data, static_cast<std::uint32_t>(data.size())));
  auto bytes = bake::read_zip_entry(
      honest, [](const std::string&) { return true; }, "*", 1000);
  ASSERT_TRUE(bytes.ok()) << bytes.error().message;
  EXPECT_EQ(std::string(bytes->begin(), bytes->end()), data);

  // 4 GiB less a byte: the most a directory record claims without a zip64 extra field.
  const std::string zip =
      dir.write("N43E007.hgt.zip", stored_zip("N43E007.hgt", data, 0xFFFFFFFFu));
  auto tile = bake::read_srtm_tile(zip);
  ASSERT_FALSE(tile.ok());
  EXPECT_EQ(tile.error().message, zip +
                                      ": entry N43E007.hgt claims 4294967295 bytes uncompressed, "
                                      "more than the 25934402 expected of *.hgt");
  // A claim under the limit but longer than the data is caught by the read itself.
  const std::string lying = dir.write("N44E007.hgt.zip", stored_zip("N44E007.hgt", data, 1000));
  auto short_tile = bake::read_srtm_tile(lying);
  ASSERT_FALSE(short_tile.ok());
  EXPECT_EQ(short_tile.error().message,
            lying + ": entry N44E007.hgt is truncated or fails its CRC check");
}

TEST(Srtm, ZipWithoutHgtIsAnError) {
  BERANN_REQUIRE_DATA(zip, "citymodel/DenHaag_01.zip");
  auto tile = bake::read_srtm_tile(zip);
  ASSERT_FALSE(tile.ok());
  EXPECT_EQ(tile.error().message, "no entry matching *.hgt in " + zip);
}

}  // namespace
}  // namespace berann::test
