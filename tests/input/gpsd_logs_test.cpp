// The gpsd regression logs: every sentence counted as parsed, bad checksum, no checksum,
// unsupported or invalid, with the counts asserted per file; fixes of the car drives give a
// plausible track.
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <vector>

#include <berann/core/file_io.hpp>
#include <berann/geo/local_frame.hpp>
#include <berann/input/gnss_fix.hpp>
#include <berann/input/nmea.hpp>
#include "support/test_data.hpp"

namespace berann {
namespace {

struct LogResult {
  NmeaCounts counts;
  std::uint64_t void_rmc = 0;
  std::vector<GnssFix> fixes;
};

LogResult read_log(const std::string& path) {
  LogResult r;
  Result<std::string> text = read_text_file(path);
  EXPECT_TRUE(text.ok()) << path;
  if (!text.ok()) return r;
  NmeaSplitter sp;
  GnssFixAssembler as;
  auto on = [&](std::string_view s) {
    const NmeaParse p = parse_nmea_sentence(s);
    r.counts.add(p.verdict);
    if (p.verdict != NmeaVerdict::parsed) return;
    if (p.record.type == NmeaType::rmc && p.record.quality == 0) ++r.void_rmc;
    as.add(p.record, [&](const GnssFix& f) { r.fixes.push_back(f); });
  };
  // Feed in uneven chunks, as a serial port would.
  const std::string_view all = *text;
  for (std::size_t i = 0, n = 1; i < all.size(); i += n, n = n % 97 + 13)
    sp.feed(all.substr(i, n), on);
  sp.finish(on);
  as.finish([&](const GnssFix& f) { r.fixes.push_back(f); });
  r.counts.garbage_bytes = sp.garbage_bytes();
  r.counts.comment_lines = sp.comment_lines();
  return r;
}

struct LogCase {
  const char* file;
  std::uint64_t parsed, bad_checksum, no_checksum, unsupported, invalid, void_rmc;
  std::size_t valid_fixes;
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const LogCase& c, std::ostream* os) {
  *os << c.file;
}

class GpsdLog : public ::testing::TestWithParam<LogCase> {};

TEST_P(GpsdLog, EverySentenceIsCounted) {
  const LogCase& c = GetParam();
  BERANN_REQUIRE_DATA(path, std::string("nmea/") + c.file);
  const LogResult r = read_log(path);
  EXPECT_EQ(r.counts.parsed, c.parsed);
  EXPECT_EQ(r.counts.bad_checksum, c.bad_checksum);
  EXPECT_EQ(r.counts.no_checksum, c.no_checksum);
  EXPECT_EQ(r.counts.unsupported, c.unsupported);
  EXPECT_EQ(r.counts.invalid, c.invalid);
  EXPECT_EQ(r.void_rmc, c.void_rmc);
  std::size_t valid = 0;
  for (const GnssFix& f : r.fixes) valid += f.valid();
  EXPECT_EQ(valid, c.valid_fixes);
  std::printf(
      "%s: %llu parsed, %llu bad checksum, %llu no checksum, %llu unsupported, "
      "%llu invalid, %llu garbage bytes, %zu valid fixes\n",
      c.file, static_cast<unsigned long long>(r.counts.parsed),
      static_cast<unsigned long long>(r.counts.bad_checksum),
      static_cast<unsigned long long>(r.counts.no_checksum),
      static_cast<unsigned long long>(r.counts.unsupported),
      static_cast<unsigned long long>(r.counts.invalid),
      static_cast<unsigned long long>(r.counts.garbage_bytes), valid);
}

// Counts checked by hand against the files (grep of the '$' sentences; see docs/pose.md).
INSTANTIATE_TEST_SUITE_P(
    Files, GpsdLog,
    ::testing::Values(LogCase{"gpsd_bt451.log", 68, 0, 0, 76, 0, 4, 14},
                      LogCase{"gpsd_nl2008u.log", 45, 0, 0, 82, 0, 0, 9},
                      LogCase{"gpsd_telit-he910.log", 896, 0, 0, 662, 0, 37, 187},
                      LogCase{"gpsd_ublox-zed-f9p-nmea.log", 232, 0, 0, 783, 0, 0, 29},
                      LogCase{"gpsd_gp-320fw-2019-04-07-coldboot.log", 51, 36, 8, 42, 0, 15, 2}),
    [](const ::testing::TestParamInfo<LogCase>& i) {
      std::string n = i.param.file;
      for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

// Distance between successive fixes against the speed they report, over the moving part.
TEST(GpsdLog, CarDrivesGiveAPlausibleTrack) {
  for (const char* file : {"gpsd_bt451.log", "gpsd_nl2008u.log"}) {
    BERANN_REQUIRE_DATA(path, std::string("nmea/") + file);
    const LogResult r = read_log(path);
    double dist_m = 0.0;
    double speed_dist_m = 0.0;
    int pairs = 0;
    for (std::size_t i = 1; i < r.fixes.size(); ++i) {
      const GnssFix& a = r.fixes[i - 1];
      const GnssFix& b = r.fixes[i];
      if (!a.valid() || !b.valid() || std::isnan(a.utc_s) || std::isnan(b.utc_s)) continue;
      const double dt = b.utc_s - a.utc_s;
      if (dt <= 0.0 || dt > 2.0 || !(a.speed_mps > 2.0) || !(b.speed_mps > 2.0)) continue;
      const LocalFrame frame(a.position);
      const glm::dvec3 e = frame.to_enu(b.position);
      dist_m += std::hypot(e.x, e.y);
      speed_dist_m += 0.5 * (a.speed_mps + b.speed_mps) * dt;
      ++pairs;
    }
    ASSERT_GE(pairs, 3) << file << ": expected a moving stretch";
    EXPECT_NEAR(dist_m / speed_dist_m, 1.0, 0.10) << file << ": " << pairs << " pairs";
  }
}

}  // namespace
}  // namespace berann
