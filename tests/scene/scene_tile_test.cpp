// Draco tiles the loader must refuse before or after decoding: attributes of the wrong type or
// size, and headers that claim more faces and points than the tile's bytes can hold.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include <berann/core/check.hpp>
#include <berann/scene/scene_pack.hpp>
#include <berann/scene/scene_pack_format.hpp>

namespace berann {
namespace {

struct AttributeSpec {
  draco::DataType type;
  int components;
};

// The scene pack's layout: position, normal, feature id, feature class.
constexpr std::array<AttributeSpec, 4> kPackLayout = {
    {{draco::DT_FLOAT32, 3}, {draco::DT_FLOAT32, 3}, {draco::DT_UINT32, 1}, {draco::DT_UINT8, 1}}};

template <typename T>
void append_as(std::vector<std::uint8_t>& bytes, double v) {
  const T t = static_cast<T>(v);
  const auto* p = reinterpret_cast<const std::uint8_t*>(&t);
  bytes.insert(bytes.end(), p, p + sizeof(T));
}

void append_value(std::vector<std::uint8_t>& bytes, draco::DataType type, double v) {
  switch (type) {
    case draco::DT_UINT8:
      return append_as<std::uint8_t>(bytes, v);
    case draco::DT_UINT32:
      return append_as<std::uint32_t>(bytes, v);
    case draco::DT_FLOAT32:
      return append_as<float>(bytes, v);
    case draco::DT_FLOAT64:
      return append_as<double>(bytes, v);
    default:
      BERANN_CHECK(false, "append_value: a type the tests use");
  }
}

// One triangle with four attributes in the pack's order, of the given types and sizes, encoded
// at Draco `speed` (10: sequential connectivity, below: edgebreaker); `x0` is the first
// point's x.
std::vector<std::uint8_t> triangle_tile(const std::array<AttributeSpec, 4>& layout, int speed,
                                        double x0 = 0.0) {
  using G = draco::GeometryAttribute;
  const G::Type kinds[] = {G::POSITION, G::NORMAL, G::GENERIC, G::GENERIC};
  draco::Mesh mesh;
  mesh.set_num_points(3);
  for (int a = 0; a < 4; ++a) {
    const AttributeSpec& spec = layout[a];
    G attribute;
    attribute.Init(kinds[a], nullptr, static_cast<std::uint8_t>(spec.components), spec.type, false,
                   draco::DataTypeLength(spec.type) * spec.components, 0);
    const int id = mesh.AddAttribute(attribute, true, 3);
    for (std::uint32_t p = 0; p < 3; ++p) {
      std::vector<std::uint8_t> value;
      for (int c = 0; c < spec.components; ++c)
        append_value(value, spec.type, a == 0 && p == 0 && c == 0 ? x0 : p + c);
      mesh.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(p), value.data());
    }
  }
  mesh.AddFace({draco::PointIndex(0), draco::PointIndex(1), draco::PointIndex(2)});
  draco::Encoder encoder;
  encoder.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  BERANN_CHECK(status.ok(), "the test tile encodes");
  return std::vector<std::uint8_t>(buffer.data(), buffer.data() + buffer.size());
}

Result<Mesh> decode(const std::vector<std::uint8_t>& bytes) {
  return decode_scene_tile(bytes.data(), bytes.size(), "t.drc", 0, nullptr);
}

TEST(SceneTile, ThePackLayoutDecodesWithBothConnectivityEncodings) {
  for (const int speed : {0, 5, 10}) {
    Result<Mesh> mesh = decode(triangle_tile(kPackLayout, speed));
    ASSERT_TRUE(mesh.ok()) << "speed " << speed << ": " << mesh.error().message;
    EXPECT_EQ(mesh->vertices.size(), 3u);
    EXPECT_EQ(mesh->indices.size(), 3u);
  }
}

// A feature id stored as a float or as three values was converted anyway (undefined for
// out-of-range floats); now the tile is refused, naming the attribute.
TEST(SceneTile, AttributesOfTheWrongTypeOrSizeAreRefused) {
  struct Case {
    int attribute;
    AttributeSpec spec;
    const char* message;
  };
  const Case cases[] = {
      {2,
       {draco::DT_FLOAT32, 1},
       "Draco attribute 2 (feature id) is float32 x1, the scene pack format has uint32 x1"},
      {2, {draco::DT_UINT32, 3}, "Draco attribute 2 (feature id) is uint32 x3"},
      {3,
       {draco::DT_UINT32, 1},
       "Draco attribute 3 (feature class) is uint32 x1, the scene pack format has uint8 x1"},
      {3, {draco::DT_UINT8, 2}, "Draco attribute 3 (feature class) is uint8 x2"},
      {1, {draco::DT_FLOAT64, 3}, "Draco attribute 1 (normal) is float64 x3"},
      {0, {draco::DT_FLOAT32, 2}, "Draco attribute 0 (position) is float32 x2"},
  };
  for (const Case& c : cases) {
    std::array<AttributeSpec, 4> layout = kPackLayout;
    layout[c.attribute] = c.spec;
    for (const int speed : {5, 10}) {
      Result<Mesh> mesh = decode(triangle_tile(layout, speed));
      ASSERT_FALSE(mesh.ok()) << c.message;
      EXPECT_EQ(mesh.error().message.find(std::string("t.drc: ") + c.message), 0u)
          << mesh.error().message;
    }
  }
}

// Positions are checked once decoded: a corrupt tile decoding to 1e30 or NaN would overflow
// the grids built from it (the height fields, the bounds).
TEST(SceneTile, PositionsBeyondReachOrNotANumberAreRefused) {
  for (const double x0 : {1e30, -2e6, std::nan("")}) {
    Result<Mesh> mesh = decode(triangle_tile(kPackLayout, 5, x0));
    ASSERT_FALSE(mesh.ok()) << x0;
    // Draco may reorder the points: the vertex number is whichever the bad one became.
    const std::string& m = mesh.error().message;
    EXPECT_EQ(m.rfind("t.drc: vertex ", 0), 0u) << m;
    EXPECT_NE(m.find(" lies beyond 1000 km of the tile origin or is not a number"),
              std::string::npos)
        << m;
  }
  EXPECT_TRUE(decode(triangle_tile(kPackLayout, 5, 9e5)).ok());
}

// A Draco header as the decoder reads it: magic, version, geometry type, method, flags.
std::vector<std::uint8_t> header(int major, int minor, int type, int method, int flags_hi = 0) {
  std::vector<std::uint8_t> b = {'D', 'R', 'A', 'C', 'O'};
  for (const int v : {major, minor, type, method, 0, flags_hi})
    b.push_back(static_cast<std::uint8_t>(v));
  return b;
}

void varint(std::vector<std::uint8_t>& b, std::uint64_t v) {
  do {
    b.push_back(static_cast<std::uint8_t>((v & 0x7F) | (v >= 0x80 ? 0x80 : 0)));
    v >>= 7;
  } while (v != 0);
}

// A 527-byte tile made the decoder allocate 400 MB before it was rejected: the counts in the
// header are now checked against what a tile of that size may hold, and it is not decoded.
TEST(SceneTile, ATileClaimingMoreThanItsSizeIsRefusedBeforeDecoding) {
  const std::uint64_t max_faces = scene_pack::max_tile_faces(527);
  const std::uint64_t max_points = scene_pack::max_tile_points(527);
  ASSERT_EQ(max_faces, 65536u + 64u * 527u);
  const std::string limit = "a tile this size may hold at most " + std::to_string(max_faces) +
                            " faces and " + std::to_string(max_points) + " points (not decoded)";
  struct Case {
    const char* name;
    std::vector<std::uint8_t> bytes;
    std::string message;  // after "t.drc: "
  };
  std::vector<Case> cases;
  {
    std::vector<std::uint8_t> b = header(2, 2, 1, 1);  // edgebreaker: traversal, points, faces
    b.push_back(0);
    varint(b, 3000000);
    varint(b, 1000000);
    cases.push_back({"edgebreaker", b,
                     "the tile claims 1000000 faces and 3000000 points in 527 bytes; " + limit});
  }
  {
    std::vector<std::uint8_t> b = header(2, 2, 1, 0);  // sequential: faces, points
    varint(b, 10);
    varint(b, 4000000000u);
    cases.push_back(
        {"sequential", b, "the tile claims 10 faces and 4000000000 points in 527 bytes; " + limit});
  }
  {
    std::vector<std::uint8_t> b = header(2, 1, 1, 0);  // 2.1: 32-bit counts
    for (const std::uint32_t v : {200000u, 3u}) {
      for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    cases.push_back(
        {"sequential_2_1", b, "the tile claims 200000 faces and 3 points in 527 bytes; " + limit});
  }
  cases.push_back({"metadata", header(2, 2, 1, 1, 0x80),
                   "not a valid Draco mesh (it carries metadata, which tiles never have)"});
  cases.push_back({"point_cloud", header(2, 3, 0, 0),
                   "not a valid Draco mesh (bitstream 2.3, this runtime reads 2.0 .. 2.2; re-bake "
                   "the pack)"});
  cases.push_back({"points", header(2, 2, 0, 0),
                   "not a valid Draco mesh (a point cloud, not a triangle mesh)"});
  cases.push_back({"old", header(1, 3, 1, 1),
                   "not a valid Draco mesh (bitstream 1.3, this runtime reads 2.0 .. 2.2; re-bake "
                   "the pack)"});
  cases.push_back(
      {"method", header(2, 2, 1, 7), "not a valid Draco mesh (unknown connectivity method 7)"});
  for (Case& c : cases) {
    c.bytes.resize(527, 0x5A);
    Result<Mesh> mesh = decode(c.bytes);
    ASSERT_FALSE(mesh.ok()) << c.name;
    EXPECT_EQ(mesh.error().message, "t.drc: " + c.message) << c.name;
  }
  // Cut short: the header itself, then the counts.
  std::vector<std::uint8_t> cut = header(2, 2, 1, 1);
  cut.resize(9);
  EXPECT_EQ(decode(cut).error().message, "t.drc: not a valid Draco mesh (the header is cut short)");
  cut = header(2, 2, 1, 1);
  cut.push_back(0);
  cut.push_back(0x80);  // a varint that never ends
  EXPECT_EQ(decode(cut).error().message,
            "t.drc: not a valid Draco mesh (the connectivity header is cut short)");
}

}  // namespace
}  // namespace berann
