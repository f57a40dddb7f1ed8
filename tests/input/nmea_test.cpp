#include <berann/input/nmea.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include <berann/input/gnss_fix.hpp>

namespace berann {
namespace {

std::vector<std::string> split_all(std::string_view bytes, std::size_t chunk = 1 << 20) {
  NmeaSplitter sp;
  std::vector<std::string> out;
  auto keep = [&](std::string_view s) { out.emplace_back(s); };
  for (std::size_t i = 0; i < bytes.size(); i += chunk) sp.feed(bytes.substr(i, chunk), keep);
  sp.finish(keep);
  return out;
}

struct VerdictCase {
  const char* name;
  std::string sentence;
  NmeaVerdict verdict;
  const char* message_part;  // in describe(); "" for parsed
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const VerdictCase& c, std::ostream* os) {
  *os << c.name;
}

class NmeaVerdictTable : public ::testing::TestWithParam<VerdictCase> {};

TEST_P(NmeaVerdictTable, ClassifiesAndExplains) {
  const VerdictCase& c = GetParam();
  const NmeaParse p = parse_nmea_sentence(c.sentence);
  EXPECT_EQ(p.verdict, c.verdict) << describe(p, c.sentence);
  if (c.verdict != NmeaVerdict::parsed && c.verdict != NmeaVerdict::unsupported) {
    EXPECT_NE(describe(p, c.sentence).find(c.message_part), std::string::npos)
        << describe(p, c.sentence);
  }
}

const std::string kRmc =
    nmea_with_checksum("GPRMC,123519.00,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W,A");

INSTANTIATE_TEST_SUITE_P(
    Malformed, NmeaVerdictTable,
    ::testing::Values(
        VerdictCase{"good_rmc", kRmc, NmeaVerdict::parsed, ""},
        VerdictCase{"good_gga_gn",
                    nmea_with_checksum(
                        "GNGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,"),
                    NmeaVerdict::parsed, ""},
        VerdictCase{"good_vtg_ga", nmea_with_checksum("GAVTG,054.7,T,034.4,M,005.5,N,010.2,K,A"),
                    NmeaVerdict::parsed, ""},
        VerdictCase{"good_gsa_gb41", nmea_with_checksum("GBGSA,A,3,01,02,,,,,,,,,,,1.8,1.0,1.5,4"),
                    NmeaVerdict::parsed, ""},
        VerdictCase{"good_gst_qz",
                    nmea_with_checksum("QZGST,172814.0,0.006,0.023,0.020,273.6,0.023,0.020,0.031"),
                    NmeaVerdict::parsed, ""},
        VerdictCase{"gsv_unsupported", nmea_with_checksum("GPGSV,1,1,00"), NmeaVerdict::unsupported,
                    ""},
        VerdictCase{"proprietary", nmea_with_checksum("PUBX,00,1"), NmeaVerdict::unsupported, ""},
        VerdictCase{"wrong_checksum", kRmc.substr(0, kRmc.size() - 2) + "00",
                    NmeaVerdict::bad_checksum, "does not match"},
        VerdictCase{"checksum_not_hex", kRmc.substr(0, kRmc.size() - 2) + "G1",
                    NmeaVerdict::bad_checksum, "two hex digits"},
        VerdictCase{"checksum_spliced", kRmc + "0,*4E", NmeaVerdict::bad_checksum,
                    "two hex digits"},
        VerdictCase{"truncated", kRmc.substr(0, 30), NmeaVerdict::no_checksum, "no '*hh'"},
        VerdictCase{"empty", "", NmeaVerdict::no_checksum, "starting with '$'"},
        VerdictCase{
            "latitude_91",
            nmea_with_checksum("GPRMC,123519,A,9100.000,N,01131.000,E,022.4,084.4,230394,,,A"),
            NmeaVerdict::invalid, "RMC field 3 (latitude"},
        VerdictCase{
            "hemisphere",
            nmea_with_checksum("GPGGA,123519,4807.038,X,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            NmeaVerdict::invalid, "GGA field 2"},
        VerdictCase{
            "time",
            nmea_with_checksum("GPGGA,25x519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            NmeaVerdict::invalid, "GGA field 1 (time"},
        VerdictCase{
            "time_nan",
            nmea_with_checksum("GPGGA,1235nan,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            NmeaVerdict::invalid, "GGA field 1 (time"},
        VerdictCase{
            "time_negative",
            nmea_with_checksum("GPGGA,-10000,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            NmeaVerdict::invalid, "GGA field 1 (time"},
        VerdictCase{
            "time_minus_minutes",
            nmea_with_checksum("GPRMC,10-100,A,4807.038,N,01131.000,E,1.0,084.4,230394,,,A"),
            NmeaVerdict::invalid, "RMC field 1 (time"},
        VerdictCase{
            "time_trailing",
            nmea_with_checksum("GPGGA,123519x,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            NmeaVerdict::invalid, "GGA field 1 (time"},
        VerdictCase{
            "latitude_nan",
            nmea_with_checksum("GPGGA,123519,48nan,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            NmeaVerdict::invalid, "GGA field 2 (latitude"},
        VerdictCase{"longitude_inf",
                    nmea_with_checksum("GPRMC,123519,A,4807.038,N,011inf,E,1.0,084.4,230394,,,A"),
                    NmeaVerdict::invalid, "RMC field 5 (longitude"},
        VerdictCase{
            "quality",
            nmea_with_checksum("GPGGA,123519,4807.038,N,01131.000,E,9,08,0.9,545.4,M,46.9,M,,"),
            NmeaVerdict::invalid, "fix quality"},
        VerdictCase{
            "speed_text",
            nmea_with_checksum("GPRMC,123519,A,4807.038,N,01131.000,E,fast,084.4,230394,,,A"),
            NmeaVerdict::invalid, "RMC field 7 (speed"},
        VerdictCase{
            "date",
            nmea_with_checksum("GPRMC,123519,A,4807.038,N,01131.000,E,1.0,084.4,320394,,,A"),
            NmeaVerdict::invalid, "date"},
        VerdictCase{"gsa_fix", nmea_with_checksum("GPGSA,A,7,,,,,,,,,,,,,1,1,1"),
                    NmeaVerdict::invalid, "fix type"},
        VerdictCase{"gst_sigma",
                    nmea_with_checksum("GPGST,172814.0,0.006,0.023,0.020,273.6,-1,0.020,0.031"),
                    NmeaVerdict::invalid, "latitude sigma"}),
    [](const ::testing::TestParamInfo<VerdictCase>& i) { return std::string(i.param.name); });

TEST(Nmea, RmcFieldsInSiUnits) {
  const NmeaParse p = parse_nmea_sentence(kRmc);
  ASSERT_EQ(p.verdict, NmeaVerdict::parsed);
  EXPECT_EQ(p.record.type, NmeaType::rmc);
  EXPECT_NEAR(p.record.lat_deg, 48.0 + 7.038 / 60.0, 1e-9);
  EXPECT_NEAR(p.record.lon_deg, 11.0 + 31.0 / 60.0, 1e-9);
  EXPECT_NEAR(p.record.speed_mps, 22.4 * 1852.0 / 3600.0, 1e-9);
  EXPECT_DOUBLE_EQ(p.record.course_deg, 84.4);
  EXPECT_DOUBLE_EQ(p.record.time_of_day_s, 12 * 3600 + 35 * 60 + 19);
  EXPECT_EQ(p.record.date_days, 8847);  // 1994-03-23
  EXPECT_EQ(p.record.quality, 1);
  EXPECT_EQ(std::string(p.record.talker.data()), "GP");
}

TEST(Nmea, SouthAndWestAreNegative) {
  const NmeaParse p = parse_nmea_sentence(
      nmea_with_checksum("GNGGA,000001,3356.000,S,15112.000,W,2,10,0.8,10.0,M,20.0,M,,"));
  ASSERT_EQ(p.verdict, NmeaVerdict::parsed);
  EXPECT_NEAR(p.record.lat_deg, -(33.0 + 56.0 / 60.0), 1e-9);
  EXPECT_NEAR(p.record.lon_deg, -(151.0 + 12.0 / 60.0), 1e-9);
  EXPECT_EQ(p.record.quality, 2);
}

TEST(NmeaSplitter, SentenceSplitAcrossReadsEqualsWhole) {
  const std::string bytes = kRmc + "\r\n" + kRmc + "\r\n";
  for (std::size_t chunk : {1u, 2u, 7u, 64u}) {
    const auto got = split_all(bytes, chunk);
    ASSERT_EQ(got.size(), 2u) << "chunk " << chunk;
    EXPECT_EQ(got[0], kRmc);
    EXPECT_EQ(got[1], kRmc);
  }
}

TEST(NmeaSplitter, ResynchronisesAtDollarAfterGarbageAndSplices) {
  std::string bytes = std::string("\x01\xff\x00zz", 5) + kRmc.substr(0, 20) + std::string(3, '\0') +
                      "junk" + kRmc + kRmc + "\n";
  NmeaSplitter sp;
  NmeaCounts counts;
  sp.feed(bytes, [&](std::string_view s) { counts.add(parse_nmea_sentence(s).verdict); });
  sp.finish([&](std::string_view s) { counts.add(parse_nmea_sentence(s).verdict); });
  EXPECT_EQ(counts.parsed, 2u);       // both whole RMCs, the second spliced onto the first
  EXPECT_EQ(counts.no_checksum, 1u);  // the truncated one cut by NUL bytes
  EXPECT_EQ(sp.garbage_bytes(), 5u + 3u + 4u);
}

TEST(NmeaSplitter, OverlongRunIsCutAndResyncs) {
  const std::string bytes = "$GP" + std::string(1000, 'A') + "\n" + kRmc + "\n";
  NmeaCounts counts;
  for (const auto& s : split_all(bytes)) counts.add(parse_nmea_sentence(s).verdict);
  EXPECT_EQ(counts.parsed, 1u);
  EXPECT_EQ(counts.no_checksum, 1u);
}

TEST(NmeaFuzz, RandomMutationsNeverCrashAndAreAllCounted) {
  std::mt19937 rng(1234);
  const std::string base =
      kRmc + "\r\n" +
      nmea_with_checksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,") + "\r\n";
  for (int trial = 0; trial < 2000; ++trial) {
    std::string s = base;
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0:
          s[at] = static_cast<char>(rng() % 256);
          break;
        case 1:
          s.erase(at, 1 + rng() % 5);
          break;
        default:
          s.insert(at, 1, static_cast<char>("$*,\r\n0A"[rng() % 7]));
          break;
      }
      if (s.empty()) s = "$";
    }
    NmeaSplitter sp;
    NmeaCounts counts;
    GnssFixAssembler as;
    std::uint64_t emitted = 0;
    auto on = [&](std::string_view x) {
      ++emitted;
      const NmeaParse p = parse_nmea_sentence(x);
      counts.add(p.verdict);
      if (p.verdict == NmeaVerdict::parsed) as.add(p.record, [](const GnssFix&) {});
    };
    sp.feed(s, on);
    sp.finish(on);
    EXPECT_LE(counts.parsed, 2u);
    EXPECT_EQ(counts.sentences(), emitted);  // every sentence got exactly one verdict
  }
}

std::vector<std::string> split_fields(const std::string& body) {
  std::vector<std::string> out(1);
  for (const char c : body) {
    if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

// A field that is present parses to a value in its range; an empty one stays unset.
void expect_field(const std::string& text, double value, double lo, double hi,
                  const std::string& s) {
  if (text.empty()) {
    EXPECT_TRUE(std::isnan(value)) << s;
  } else {
    EXPECT_TRUE(value >= lo && value <= hi) << value << " from '" << text << "' in " << s;
  }
}

// Mutates fields inside valid checksums, so every sentence reaches the field parsers.
TEST(NmeaFuzz, FieldMutationsParseToFiniteInRangeValuesOrAreInvalid) {
  std::mt19937 rng(4321);
  const std::vector<std::string> bases = {
      "GPGGA,123519.00,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",
      "GNRMC,123519.00,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W,A",
      "GPGST,172814.0,0.006,0.023,0.020,273.6,0.023,0.020,0.031",
      "GPVTG,054.7,T,034.4,M,005.5,N,010.2,K,A",
  };
  const char* tokens[] = {"nan",    "inf",      "-inf",     "NaN",       "1e999",
                          "-1",     "-0",       "+5",       "",          "0x1F",
                          "12nan",  "48nan",    "1235nan",  "-10000",    "10-100",
                          "235960", "4860.000", "9000.000", "18000.001", "1.5e3",
                          " 7",     "7 ",       "..",       "-",         "999999999"};
  NmeaCounts counts;
  for (int trial = 0; trial < 4000; ++trial) {
    std::vector<std::string> f = split_fields(bases[rng() % bases.size()]);
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      std::string& field = f[1 + rng() % (f.size() - 1)];
      if (rng() % 3 == 0 && !field.empty()) {
        field[rng() % field.size()] = "0123456789.-+eE"[rng() % 15];
      } else {
        field = tokens[rng() % std::size(tokens)];
      }
    }
    std::string body = f[0];
    for (std::size_t i = 1; i < f.size(); ++i) body += "," + f[i];
    const std::string s = nmea_with_checksum(body);
    const NmeaParse p = parse_nmea_sentence(s);
    counts.add(p.verdict);
    ASSERT_NE(p.verdict, NmeaVerdict::bad_checksum) << s;
    if (p.verdict != NmeaVerdict::parsed) continue;
    const NmeaRecord& r = p.record;
    for (const double v :
         {r.time_of_day_s, r.lat_deg, r.lon_deg, r.alt_msl_m, r.geoid_sep_m, r.speed_mps,
          r.course_deg, r.hdop, r.pdop, r.vdop, r.sigma_lat_m, r.sigma_lon_m, r.sigma_alt_m})
      EXPECT_FALSE(std::isinf(v)) << s;
    const bool has_time = r.type != NmeaType::vtg;
    if (has_time) expect_field(f[1], r.time_of_day_s, 0.0, 86401.0, s);
    if (r.type == NmeaType::gga) {
      expect_field(f[2], r.lat_deg, -90.0, 90.0, s);
      expect_field(f[4], r.lon_deg, -180.0, 180.0, s);
      expect_field(f[8], r.hdop, 0.0, 100.0, s);
    } else if (r.type == NmeaType::rmc) {
      expect_field(f[3], r.lat_deg, -90.0, 90.0, s);
      expect_field(f[5], r.lon_deg, -180.0, 180.0, s);
      expect_field(f[8], r.course_deg, 0.0, 360.0, s);
    } else if (r.type == NmeaType::gst) {
      expect_field(f[6], r.sigma_lat_m, 0.0, 1e5, s);
    } else if (r.type == NmeaType::vtg) {
      expect_field(f[1], r.course_deg, 0.0, 360.0, s);
    }
  }
  // Both outcomes are exercised: the mutations reach the field parsers.
  EXPECT_GT(counts.parsed, 400u);
  EXPECT_GT(counts.invalid, 400u);
}

TEST(GnssFixAssembler, MergesAnEpochAndTakesSigmaFromGst) {
  const std::vector<std::string> epoch = {
      nmea_with_checksum("GNRMC,101500.00,A,4345.000,N,00725.000,E,10.0,090.0,140526,,,A,V"),
      nmea_with_checksum("GNGGA,101500.00,4345.000,N,00725.000,E,1,12,0.9,50.0,M,48.0,M,,"),
      nmea_with_checksum("GNGST,101500.00,1.0,2.0,1.0,0.0,1.5,2.5,3.0"),
  };
  GnssFixAssembler as;
  std::vector<GnssFix> fixes;
  auto add = [&](const std::string& s) {
    const NmeaParse p = parse_nmea_sentence(s);
    ASSERT_EQ(p.verdict, NmeaVerdict::parsed) << describe(p, s);
    as.add(p.record, [&](const GnssFix& f) { fixes.push_back(f); });
  };
  for (const auto& s : epoch) add(s);
  EXPECT_TRUE(fixes.empty());  // the first epoch closes only when the next begins
  std::vector<std::string> next = epoch;
  for (auto& s : next) {
    std::string body = s.substr(1, s.size() - 4);
    body.replace(body.find("101500.00"), 9, "101501.00");
    s = nmea_with_checksum(body);
  }
  add(next[0]);
  ASSERT_EQ(fixes.size(), 1u);
  add(next[1]);
  add(next[2]);
  ASSERT_EQ(fixes.size(), 2u);  // learnt: emitted as soon as its GST arrived
  const GnssFix& f = fixes[0];
  EXPECT_TRUE(f.valid());
  EXPECT_NEAR(f.position.alt_m, 98.0, 1e-9);
  EXPECT_NEAR(f.speed_mps, 10.0 * 1852.0 / 3600.0, 1e-9);
  EXPECT_NEAR(f.horizontal_sigma_m(), std::sqrt(0.5 * (1.5 * 1.5 + 2.5 * 2.5)), 1e-9);
  EXPECT_NEAR(fixes[1].utc_s - f.utc_s, 1.0, 1e-9);
  EXPECT_NEAR(f.utc_s, 1778753700.0, 1e-6);  // 2026-05-14 10:15:00 UTC
}

TEST(GnssFixAssembler, VoidRmcMakesAnInvalidFix) {
  GnssFixAssembler as;
  std::vector<GnssFix> fixes;
  for (const char* body : {"GPRMC,101500.00,V,4345.000,N,00725.000,E,,,140526,,,N",
                           "GPRMC,101501.00,V,4345.000,N,00725.000,E,,,140526,,,N"}) {
    const NmeaParse p = parse_nmea_sentence(nmea_with_checksum(body));
    as.add(p.record, [&](const GnssFix& f) { fixes.push_back(f); });
  }
  as.finish([&](const GnssFix& f) { fixes.push_back(f); });
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_FALSE(fixes[0].valid());
}

}  // namespace
}  // namespace berann
