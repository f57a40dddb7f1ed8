// gpsd's JSON reports into GnssFix: the lines as gpsd 3.22 writes them (captured from gpsfake
// on the shared u-blox ZED-F9P log), split anywhere, and every kind of bad line counted.
#include <berann/input/gpsd_json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace berann {
namespace {

const std::string kVersion =
    R"({"class":"VERSION","release":"3.22","rev":"3.22","proto_major":3,"proto_minor":14})";
const std::string kTpvNoTime =
    R"({"class":"TPV","device":"/dev/pts/3","mode":2,"lat":-45.877567167,"lon":170.500112167})";
const std::string kTpv =
    R"({"class":"TPV","device":"/dev/pts/3","mode":3,"time":"2019-04-12T00:39:58.000Z",)"
    R"("ept":0.005,"lat":-45.877567167,"lon":170.500112000,"altHAE":16.0000,"altMSL":14.2000,)"
    R"("alt":14.2000,"epx":3.500,"epy":2.300,"epv":4.000,"magvar":25.7,"speed":0.010,)"
    R"("track":271.5,"eps":7.00,"epc":8.00,"geoidSep":1.800,"eph":13.490,"sep":22.610})";

std::vector<GnssFix> feed(GpsdReader& reader, const std::string& bytes, std::size_t chunk) {
  std::vector<GnssFix> fixes;
  for (std::size_t i = 0; i < bytes.size(); i += chunk)
    reader.add_bytes(7.5, std::string_view(bytes).substr(i, chunk),
                     [&](const GnssFix& f) { fixes.push_back(f); });
  return fixes;
}

TEST(GpsdReader, TakesTpvReportsAsFixesWithTimeSigmaAndHeightAboveTheEllipsoid) {
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}}) {
    GpsdReader reader;
    const auto fixes = feed(reader, kVersion + "\n" + kTpvNoTime + "\n" + kTpv + "\r\n", chunk);
    ASSERT_EQ(fixes.size(), 2u) << "chunk " << chunk;
    EXPECT_TRUE(std::isnan(fixes[0].utc_s));  // gpsd's first report of a cold start
    EXPECT_EQ(fixes[0].fix_dim, 2);
    const GnssFix& f = fixes[1];
    EXPECT_TRUE(f.valid());
    EXPECT_DOUBLE_EQ(f.utc_s, 1555029598.0);  // 2019-04-12T00:39:58Z
    EXPECT_DOUBLE_EQ(f.time_of_day_s, 39.0 * 60.0 + 58.0);
    EXPECT_DOUBLE_EQ(f.received_s, 7.5);
    EXPECT_DOUBLE_EQ(f.position.lat_deg, -45.877567167);
    EXPECT_DOUBLE_EQ(f.position.lon_deg, 170.500112);
    EXPECT_DOUBLE_EQ(f.position.alt_m, 16.0);  // altHAE, not altMSL
    EXPECT_DOUBLE_EQ(f.sigma_lat_m, 2.3);      // epy: the receiver's GST latitude sigma
    EXPECT_DOUBLE_EQ(f.sigma_lon_m, 3.5);
    EXPECT_DOUBLE_EQ(f.speed_mps, 0.01);
    EXPECT_DOUBLE_EQ(f.course_deg, 271.5);
    EXPECT_EQ(f.fix_dim, 3);
    EXPECT_EQ(f.quality, 1);
    EXPECT_EQ(reader.counts().lines, 3u);
    EXPECT_EQ(reader.counts().tpv, 2u);
    EXPECT_EQ(reader.counts().fixes, 2u);
    EXPECT_EQ(reader.counts().other, 1u);
    EXPECT_EQ(reader.counts().bad, 0u);
  }
}

TEST(GpsdReader, MapsModeAndStatusToFixDimensionAndQuality) {
  struct Case {
    const char* fields;
    bool valid;
    int quality;
  };
  const Case cases[] = {
      {R"("mode":1)", false, 0},                             // no fix: an invalid epoch
      {R"("mode":0)", false, 0},                             // mode unknown
      {R"("mode":3,"lat":1,"lon":2,"status":2)", true, 2},   // DGPS
      {R"("mode":3,"lat":1,"lon":2,"status":3)", true, 4},   // RTK fixed
      {R"("mode":3,"lat":1,"lon":2,"status":4)", true, 5},   // RTK float
      {R"("mode":3,"lat":1,"lon":2,"status":6)", false, 6},  // GNSS + dead reckoning
  };
  for (const Case& c : cases) {
    GpsdReader reader;
    const auto fixes = feed(reader, std::string(R"({"class":"TPV",)") + c.fields + "}\n", 64);
    ASSERT_EQ(fixes.size(), 1u) << c.fields;
    EXPECT_EQ(fixes[0].valid(), c.valid) << c.fields;
    EXPECT_EQ(fixes[0].quality, c.quality) << c.fields;
  }
}

TEST(GpsdReader, CountsBadLinesErrorsAndLostDevicesAndKeepsTheGoodOnes) {
  struct Case {
    std::string line;
    const char* problem;  // in last_problem()
  };
  const Case cases[] = {
      {"not json", "gpsd line 1: not valid JSON"},
      {R"({"mode":3})", "gpsd line 1: class: missing"},
      {R"([1,2])", "gpsd line 1: expected an object"},
      {R"({"class":"TPV","mode":3,"lat":95,"lon":2})", "gpsd line 1: lat:"},
      {R"({"class":"TPV","mode":3,"lon":2})", "gpsd line 1: lat: missing"},
      {R"({"class":"TPV","mode":3,"lat":1,"lon":2,"time":"yesterday"})",
       "gpsd line 1: time: expected an ISO 8601 UTC time"},
      {R"({"class":"TPV","mode":7})", "gpsd line 1: mode:"},
      {std::string(GpsdReader::kMaxLineBytes + 5, 'x'), "longer than 16384 bytes"},
  };
  for (const Case& c : cases) {
    GpsdReader reader;
    const auto fixes = feed(reader, c.line + "\n" + kTpv + "\n", 1000);
    EXPECT_EQ(fixes.size(), 1u) << c.line.substr(0, 60);  // the good line after it still counts
    EXPECT_EQ(reader.counts().bad, 1u) << c.line.substr(0, 60);
    EXPECT_NE(reader.last_problem().find(c.problem), std::string::npos)
        << c.line.substr(0, 60) << " -> " << reader.last_problem();
  }
  GpsdReader reader;
  feed(reader,
       R"({"class":"ERROR","message":"Unrecognized request 'FOO'"})"
       "\n"
       R"({"class":"DEVICE","path":"/dev/ttyACM0","activated":0})"
       "\n",
       1000);
  EXPECT_EQ(reader.counts().errors, 1u);
  EXPECT_EQ(reader.counts().devices_lost, 1u);
  EXPECT_EQ(reader.last_problem(), "gpsd: device /dev/ttyACM0 deactivated");
  reader.add_bytes(0.0, R"({"class":"TP)", [](const GnssFix&) {});
  reader.reset();  // the connection ended inside a line
  EXPECT_EQ(reader.counts().bad, 1u);
  const auto fixes = feed(reader, kTpv + "\n", 1000);  // a new connection starts clean
  EXPECT_EQ(fixes.size(), 1u);
}

TEST(GpsdReader, ParsesGpsdTimes) {
  EXPECT_DOUBLE_EQ(parse_iso8601_utc("1970-01-01T00:00:00Z"), 0.0);
  EXPECT_DOUBLE_EQ(parse_iso8601_utc("2019-04-12T00:39:58.250Z"), 1555029598.25);
  EXPECT_DOUBLE_EQ(parse_iso8601_utc("2016-12-31T23:59:60.000Z"), 1483228800.0);  // leap second
  for (const char* bad : {"", "2019-04-12", "2019-04-12T00:39:58", "2019-13-12T00:39:58Z",
                          "2019-04-12T24:00:00Z", "2019-04-12T00:39:58Zjunk"})
    EXPECT_TRUE(std::isnan(parse_iso8601_utc(bad))) << bad;
}

}  // namespace
}  // namespace berann
