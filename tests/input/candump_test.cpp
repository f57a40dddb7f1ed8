#include <berann/input/candump.hpp>

#include <gtest/gtest.h>

#include <limits>
#include <ostream>
#include <random>

namespace berann {
namespace {

struct GoodLine {
  const char* line;
  std::uint32_t id;
  bool extended, fd, rtr, error;
  int len;
  std::uint8_t first_byte;
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const GoodLine& c, std::ostream* os) {
  *os << c.line;
}

class CandumpGood : public ::testing::TestWithParam<GoodLine> {};

TEST_P(CandumpGood, ParsesAndFormatsBack) {
  const GoodLine& c = GetParam();
  Result<CandumpLine> r = parse_candump_line(c.line);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const CanFrame& f = r->frame;
  EXPECT_EQ(f.id, c.id);
  EXPECT_EQ(f.extended, c.extended);
  EXPECT_EQ(f.fd, c.fd);
  EXPECT_EQ(f.rtr, c.rtr);
  EXPECT_EQ(f.error, c.error);
  EXPECT_EQ(f.len, c.len);
  if (c.len > 0) {
    EXPECT_EQ(f.data[0], c.first_byte);
  }
  EXPECT_EQ(r->interface, "can0");
  // Formatting and parsing again gives the same frame.
  const std::string again = format_candump_line(r->time_s, r->interface, f);
  Result<CandumpLine> r2 = parse_candump_line(again);
  ASSERT_TRUE(r2.ok()) << again;
  EXPECT_EQ(r2->frame.id, f.id);
  EXPECT_EQ(r2->frame.len, f.len);
  EXPECT_EQ(r2->frame.data, f.data);
  EXPECT_NEAR(r2->time_s, r->time_s, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(
    Lines, CandumpGood,
    ::testing::Values(
        GoodLine{"(1436509052.249713) can0 123#DEADBEEF", 0x123, false, false, false, false, 4,
                 0xDE},
        GoodLine{"(1.000000) can0 1D0#", 0x1D0, false, false, false, false, 0, 0},
        GoodLine{"(2.5) can0 12345678#0102030405060708", 0x12345678, true, false, false, false, 8,
                 1},
        GoodLine{"(3.0) can0 123##1112233445566778899AABBCC", 0x123, false, true, false, false, 12,
                 0x11},
        GoodLine{"(4.0) can0 321#R", 0x321, false, false, true, false, 0, 0},
        GoodLine{"(4.0) can0 321#R3", 0x321, false, false, true, false, 3, 0},
        GoodLine{"(5.0) can0 20000080#0000000000000000", 0x80, true, false, false, true, 8, 0},
        GoodLine{"(6.0) can0 123#11.22.33", 0x123, false, false, false, false, 3, 0x11},
        GoodLine{"(7.0) can0 123#1122334455667788_C", 0x123, false, false, false, false, 8, 0x11}));

struct BadLine {
  const char* line;
  const char* message_part;
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const BadLine& c, std::ostream* os) {
  *os << c.line;
}

class CandumpBad : public ::testing::TestWithParam<BadLine> {};

TEST_P(CandumpBad, SaysWhatWasExpected) {
  Result<CandumpLine> r = parse_candump_line(GetParam().line);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(GetParam().message_part), std::string::npos)
      << r.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Lines, CandumpBad,
    ::testing::Values(BadLine{"", "expected '(seconds.micros)'"},
                      BadLine{"1436509052.249713 can0 123#00", "expected '(seconds.micros)'"},
                      BadLine{"(1436509052.249713 can0 123#00", "expected ')'"},
                      BadLine{"(abc) can0 123#00", "time: expected"},
                      BadLine{"(nan) can0 123#00", "time: expected"},
                      BadLine{"(inf) can0 123#00", "time: expected"},
                      BadLine{"(-1.5) can0 123#00", "time: expected"},
                      BadLine{"(1.0) can0", "interface name and a frame"},
                      BadLine{"(1.0) can0 12300", "frame: expected 'id#data'"},
                      BadLine{"(1.0) can0 1234#00", "3 (standard) or 8 (extended)"},
                      BadLine{"(1.0) can0 FFF#00", "above 0x7FF"},
                      BadLine{"(1.0) can0 123#0", "hex byte pairs"},
                      BadLine{"(1.0) can0 123#ZZ", "hex byte pairs"},
                      BadLine{"(1.0) can0 123#000000000000000000", "up to 8"},
                      BadLine{"(1.0) can0 123##", "flags digit"},
                      BadLine{"(1.0) can0 123#R9", "R0..R8"},
                      BadLine{"(1.0) can0 123#00_3", "length code"}));

TEST(CandumpLog, BadLinesAreCountedWithFileAndLineAndGoodOnesKept) {
  const CandumpLog log = parse_candump_text(
      "(1.0) can0 123#00\n(garbage\n(2.0) vcan1 456#0102\n\n(3.0) can0 12#00\n", "x.log");
  EXPECT_EQ(log.frames.size(), 2u);
  EXPECT_EQ(log.bad_lines, 2u);
  ASSERT_EQ(log.first_errors.size(), 2u);
  EXPECT_NE(log.first_errors[0].find("x.log:2:"), std::string::npos);
  EXPECT_NE(log.first_errors[1].find("x.log:5:"), std::string::npos);
  ASSERT_EQ(log.interfaces.size(), 2u);
  EXPECT_EQ(log.interfaces[1], "vcan1");
}

// The time used to be written into a 64-byte buffer: from 1e57 s on, the line lost its ')'
// and the frame, and no longer parsed back.
TEST(Candump, HugeTimesAreWrittenInFullAndParseBack) {
  CanFrame f;
  f.id = 0x123;
  f.len = 2;
  f.data[0] = 0xDE;
  f.data[1] = 0xAD;
  for (const double t : {1e20, 1e57, 1e300, std::numeric_limits<double>::max()}) {
    const std::string line = format_candump_line(t, "can0", f);
    Result<CandumpLine> r = parse_candump_line(line);
    ASSERT_TRUE(r.ok()) << r.error().message << " for t = " << t;
    EXPECT_EQ(r->time_s, t);  // a double this large is an integer: fixed notation is exact
    EXPECT_EQ(r->frame.id, 0x123u);
    ASSERT_EQ(r->frame.len, 2);
    EXPECT_EQ(r->frame.data[1], 0xAD);
  }
}

TEST(CandumpFuzz, MutatedLinesNeverCrash) {
  std::mt19937 rng(99);
  const std::string base = "(1436509052.249713) can0 12345678##3DEADBEEF00112233";
  int ok = 0;
  for (int i = 0; i < 5000; ++i) {
    std::string s = base;
    for (int e = 0; e < 3; ++e) s[rng() % s.size()] = "#()_.R 0F\xff"[rng() % 10];
    if (parse_candump_line(s).ok()) ++ok;
  }
  EXPECT_GT(ok, 0);
  EXPECT_LT(ok, 5000);
}

}  // namespace
}  // namespace berann
