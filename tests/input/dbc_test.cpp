#include <berann/input/dbc.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <random>

namespace berann {
namespace {

constexpr const char* kDbc = R"(VERSION ""
NS_ :
  CM_
BS_:
BU_: ECU
CM_ "a comment that
spans lines; BO_ 1 FAKE: 8 X inside it";
BO_ 256 SPEEDS: 8 ECU
 SG_ SPEED : 7|16@0+ (0.01,0) [0|250] "kph" ECU
 SG_ YAW : 16|12@1- (0.1,0) [-204.8|204.7] "deg/s" ECU
 SG_ GEAR : 60|3@1+ (1,0) [0|7] "" ECU

BO_ 2147484672 EXT: 8 ECU
 SG_ MODE M : 0|8@1+ (1,0) [0|255] "" ECU
 SG_ A m1 : 8|16@1+ (1,0) [0|65535] "" ECU
 SG_ B m2 : 8|16@1- (0.5,-10) [0|0] "" ECU

CM_ SG_ 256 SPEED "speed";
BA_DEF_ SG_ "GenSigStartValue" INT 0 10000;
VAL_ 256 GEAR 0 "P" 1 "R" 2 "N" 3 "D" ;
VAL_ 256 SPEED 65535 "invalid"
)";

TEST(Dbc, ParsesMessagesSignalsMuxAndValues) {
  Result<DbcDatabase> db = DbcDatabase::parse(kDbc, "t.dbc");
  ASSERT_TRUE(db.ok()) << db.error().message;
  EXPECT_TRUE(db->warnings().empty()) << db->warnings().front();
  ASSERT_EQ(db->messages().size(), 2u);
  const DbcMessage* m = db->message(256, false);
  ASSERT_NE(m, nullptr);
  const DbcSignal* speed = m->signal("SPEED");
  ASSERT_NE(speed, nullptr);
  EXPECT_FALSE(speed->little_endian);
  EXPECT_EQ(speed->unit, "kph");
  const DbcSignal* gear = m->signal("GEAR");
  ASSERT_NE(gear, nullptr);
  ASSERT_NE(gear->value_name(3), nullptr);
  EXPECT_EQ(*gear->value_name(3), "D");
  EXPECT_EQ(gear->value_name(7), nullptr);
  const DbcMessage* ext = db->message(1024, true);
  ASSERT_NE(ext, nullptr);
  EXPECT_EQ(ext->multiplexer, 0);
  EXPECT_EQ(ext->signal("B")->mux_value, 2);
}

TEST(Dbc, DecodesMotorolaIntelSignedAndMultiplexed) {
  Result<DbcDatabase> db = DbcDatabase::parse(kDbc, "t.dbc");
  ASSERT_TRUE(db.ok());
  const DbcMessage& m = *db->message(256, false);
  // SPEED big-endian 0x1388 = 5000 -> 50.00 kph; YAW little-endian 12 bit signed 0xF9C = -100.
  const std::uint8_t data[8] = {0x13, 0x88, 0x9C, 0x0F, 0, 0, 0, 0x30};
  EXPECT_NEAR(*decode_signal(m, *m.signal("SPEED"), data, 8), 50.0, 1e-9);
  EXPECT_NEAR(*decode_signal(m, *m.signal("YAW"), data, 8), -10.0, 1e-9);
  EXPECT_NEAR(*decode_signal(m, *m.signal("GEAR"), data, 8), 3.0, 1e-9);
  EXPECT_FALSE(decode_signal(m, *m.signal("SPEED"), data, 1).has_value());  // too short
  const DbcMessage& ext = *db->message(1024, true);
  const std::uint8_t mux1[8] = {1, 0x34, 0x12};
  EXPECT_NEAR(*decode_signal(ext, *ext.signal("A"), mux1, 8), 0x1234, 1e-9);
  EXPECT_FALSE(decode_signal(ext, *ext.signal("B"), mux1, 8).has_value());  // other group
}

TEST(Dbc, ExtendedMultiplexingIsSkippedCleanly) {
  // MODE (M) selects a group; in group 1, SUB (m1M) selects again. SG_MUL_VAL_ says so.
  const char* dbc = R"(BO_ 512 EXT: 8 X
 SG_ MODE M : 0|8@1+ (1,0) [0|255] "" X
 SG_ PLAIN : 56|8@1+ (1,0) [0|255] "" X
 SG_ SUB m1M : 8|8@1+ (1,0) [0|255] "" X
 SG_ DEEP m2 : 16|16@1+ (1,0) [0|65535] "" X
 SG_ FLAT m1 : 32|8@1+ (1,0) [0|255] "" X
SG_MUL_VAL_ 512 DEEP SUB 2-2;

BO_ 513 SIMPLE: 8 X
 SG_ MODE M : 0|8@1+ (1,0) [0|255] "" X
 SG_ ONE m1 : 8|8@1+ (1,0) [0|255] "" X
)";
  Result<DbcDatabase> db = DbcDatabase::parse(dbc, "ext.dbc");
  ASSERT_TRUE(db.ok()) << db.error().message;
  EXPECT_TRUE(db->warnings().empty()) << db->warnings().front();
  const DbcMessage& ext = *db->message(512, false);
  EXPECT_TRUE(ext.extended_multiplexing);
  EXPECT_TRUE(ext.signal("SUB")->mux_is_multiplexer);
  // MODE = 2, SUB = 3: DEEP (m2 under SUB) is not selected, but judged against MODE it would
  // be. Its message's multiplexed signals are skipped, the rest decode.
  const std::uint8_t mode2[8] = {2, 3, 0x34, 0x12, 9, 0, 0, 77};
  EXPECT_FALSE(decode_signal(ext, *ext.signal("DEEP"), mode2, 8).has_value());
  EXPECT_FALSE(decode_signal(ext, *ext.signal("FLAT"), mode2, 8).has_value());
  EXPECT_FALSE(decode_signal(ext, *ext.signal("SUB"), mode2, 8).has_value());
  EXPECT_NEAR(*decode_signal(ext, *ext.signal("PLAIN"), mode2, 8), 77.0, 1e-9);  // not multiplexed
  EXPECT_NEAR(*decode_signal(ext, *ext.signal("MODE"), mode2, 8), 2.0, 1e-9);
  // A message with one multiplexer still decodes its groups.
  const DbcMessage& simple = *db->message(513, false);
  EXPECT_FALSE(simple.extended_multiplexing);
  const std::uint8_t one[8] = {1, 42};
  EXPECT_NEAR(*decode_signal(simple, *simple.signal("ONE"), one, 8), 42.0, 1e-9);
}

TEST(Dbc, SixtyFourBitSignalsClampInTheIntegerDomain) {
  Result<DbcDatabase> db = DbcDatabase::parse(R"(BO_ 1 WIDE: 8 X
 SG_ U : 0|64@1+ (1,0) [0|0] "" X
 SG_ S : 0|64@1- (1,0) [0|0] "" X
)",
                                              "wide.dbc");
  ASSERT_TRUE(db.ok()) << db.error().message;
  const DbcMessage& m = *db->message(1, false);
  std::uint8_t data[8] = {};
  EXPECT_FALSE(encode_signal(*m.signal("U"), 1e30, data, 8));  // clamped
  EXPECT_EQ(*extract_raw(*m.signal("U"), data, 8), ~0ull);
  EXPECT_FALSE(encode_signal(*m.signal("U"), -5.0, data, 8));
  EXPECT_EQ(*extract_raw(*m.signal("U"), data, 8), 0ull);
  EXPECT_FALSE(encode_signal(*m.signal("S"), -1e30, data, 8));
  EXPECT_EQ(raw_to_integer(*m.signal("S"), *extract_raw(*m.signal("S"), data, 8)), INT64_MIN);
  EXPECT_FALSE(encode_signal(*m.signal("S"), 1e30, data, 8));
  EXPECT_EQ(raw_to_integer(*m.signal("S"), *extract_raw(*m.signal("S"), data, 8)), INT64_MAX);
  EXPECT_TRUE(encode_signal(*m.signal("S"), -123456.0, data, 8));
  EXPECT_NEAR(*decode_signal(m, *m.signal("S"), data, 8), -123456.0, 1e-9);
  EXPECT_FALSE(encode_signal(*m.signal("S"), std::nan(""), data, 8));
}

struct Layout {
  int start, length;
  bool little, is_signed;
  double factor, offset, value;
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const Layout& c, std::ostream* os) {
  *os << "start " << c.start << " length " << c.length << (c.little ? " intel" : " motorola")
      << (c.is_signed ? " signed" : "");
}

class DbcRoundTrip : public ::testing::TestWithParam<Layout> {};

TEST_P(DbcRoundTrip, EncodeThenDecodeGivesTheValueBack) {
  const Layout& l = GetParam();
  DbcSignal s;
  s.start_bit = l.start;
  s.length = l.length;
  s.little_endian = l.little;
  s.is_signed = l.is_signed;
  s.factor = l.factor;
  s.offset = l.offset;
  DbcMessage m;
  std::uint8_t data[8];
  for (std::uint8_t fill : {std::uint8_t{0x00}, std::uint8_t{0xFF}}) {
    std::fill(std::begin(data), std::end(data), fill);
    ASSERT_TRUE(encode_signal(s, l.value, data, 8));
    EXPECT_NEAR(*decode_signal(m, s, data, 8), l.value, std::fabs(l.factor) * 0.5 + 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, DbcRoundTrip,
    ::testing::Values(
        Layout{7, 16, false, false, 0.01, 0, 123.45},
        Layout{8, 15, false, false, 0.01, 0, 88.8},  // Honda wheel speed
        Layout{39, 16, false, true, -0.1, 0, -321.5}, Layout{0, 64, true, false, 1, 0, 12345678.0},
        Layout{3, 1, true, false, 1, 0, 1}, Layout{12, 12, true, true, 0.0625, 0, -100.5},
        Layout{35, 12, false, true, 0.625, 0, -60.0}, Layout{27, 4, false, false, 1, 0, 15},
        Layout{20, 10, true, false, 0.5, -100, 25.5}, Layout{63, 8, false, false, 1, 0, 200}));

TEST(Dbc, EncodeReportsClamping) {
  DbcSignal s;
  s.start_bit = 0;
  s.length = 8;
  s.factor = 1.0;
  std::uint8_t data[8] = {};
  EXPECT_FALSE(encode_signal(s, 300.0, data, 8));
  EXPECT_EQ(data[0], 255);
  EXPECT_FALSE(encode_signal(s, std::nan(""), data, 8));
}

struct BadDbc {
  const char* text;
  const char* message_part;
};

// What gtest prints for a case (instead of its bytes).
void PrintTo(const BadDbc& c, std::ostream* os) {
  *os << c.text;
}

class DbcBad : public ::testing::TestWithParam<BadDbc> {};

TEST_P(DbcBad, WarnsWithFileLineAndReason) {
  const std::string text =
      std::string("BO_ 1 OK: 8 X\n SG_ S : 0|8@1+ (1,0) [0|1] \"\" X\n") + GetParam().text;
  Result<DbcDatabase> db = DbcDatabase::parse(text, "bad.dbc");
  ASSERT_TRUE(db.ok());
  ASSERT_EQ(db->warnings().size(), 1u);
  EXPECT_NE(db->warnings()[0].find("bad.dbc:3:"), std::string::npos) << db->warnings()[0];
  EXPECT_NE(db->warnings()[0].find(GetParam().message_part), std::string::npos)
      << db->warnings()[0];
  EXPECT_NE(db->message(1, false), nullptr);  // the good data around it stays
}

INSTANTIATE_TEST_SUITE_P(
    Lines, DbcBad,
    ::testing::Values(BadDbc{" SG_ T : 0|8@2+ (1,0) [0|1] \"\" X", "byte order 0 or 1"},
                      BadDbc{" SG_ T : 0|0@1+ (1,0) [0|1] \"\" X", "length of 1..64"},
                      BadDbc{" SG_ T : 0|8@1+ 1,0 [0|1] \"\" X", "(factor,offset)"},
                      BadDbc{" SG_ T : 0|8@1+ (1,0) 0|1 \"\" X", "[min|max]"},
                      BadDbc{" SG_ T : 0|8@1+ (1,0) [0|1] X", "quoted unit"},
                      BadDbc{" SG_ T Q : 0|8@1+ (1,0) [0|1] \"\" X", "multiplexer indicator"},
                      BadDbc{" SG_ T : 0|8@1+ (0,0) [0|1] \"\" X", "non-zero factor"},
                      BadDbc{"BO_ x OK2: 8 X", "BO_: expected"},
                      BadDbc{"BO_ 1 DUP: 8 X", "already defined"},
                      BadDbc{"VAL_ 1 NOPE 0 \"a\";", "no BO_/SG_ defines"},
                      BadDbc{"VAL_ 1 S 0 a;", "pairs of an integer and a quoted name"},
                      // Numbers that used to wrap at 2^32 onto another id or bit:
                      BadDbc{"BO_ 4294967297 WRAP: 8 X", "BO_: the message id is above 4294967295"},
                      BadDbc{"VAL_ 4294967297 S 0 \"a\";", "VAL_: the message id is above"},
                      BadDbc{"SIG_VALTYPE_ 4294967297 S : 1;", "SIG_VALTYPE_: the message id"},
                      BadDbc{" SG_ T : 4294967301|8@1+ (1,0) [0|1] \"\" X", "start bit of 0..511"},
                      BadDbc{" SG_ T : 0|4294967304@1+ (1,0) [0|1] \"\" X", "length of 1..64"},
                      BadDbc{" SG_ T m4294967297 : 8|8@1+ (1,0) [0|1] \"\" X",
                             "multiplexer indicator"}));

// A comment whose quote never closes: 600 KB used to take 18 s (the open statement's quotes
// were recounted on every line) and swallowed every statement after it.
TEST(Dbc, UnclosedQuoteIsLinearAndTheStatementsAfterItAreRead) {
  std::string text = "BO_ 1 A: 8 X\n SG_ S : 0|8@1+ (1,0) [0|1] \"\" X\nCM_ \"never closed\n";
  for (int i = 0; i < 60000; ++i) text += "lorem ipsum\n";
  text += "BO_ 2 B: 8 X\n SG_ T : 0|8@1+ (1,0) [0|1] \"km/h\" X\nCM_ BO_ 2 \"on one line\";\n";
  const auto t0 = std::chrono::steady_clock::now();
  Result<DbcDatabase> db = DbcDatabase::parse(text, "open.dbc");
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(db.ok()) << db.error().message;
  ASSERT_EQ(db->warnings().size(), 1u);
  EXPECT_EQ(db->warnings()[0],
            "open.dbc:3: a quoted string opens here and never closes; the statement is skipped "
            "and the lines after it are read on their own");
  const DbcMessage* b = db->message(2, false);
  ASSERT_NE(b, nullptr);
  ASSERT_NE(b->signal("T"), nullptr);
  EXPECT_EQ(b->signal("T")->unit, "km/h");
  EXPECT_LT(elapsed_s, 3.0);  // linear: ~10 ms; quadratic: tens of seconds
}

TEST(DbcFuzz, MutatedFilesNeverCrashAndKeepWhatTheyCan) {
  std::mt19937 rng(2024);
  const std::string base = kDbc;
  int parsed = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string s = base;
    for (int e = 0; e < 4; ++e) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0:
          s[at] = "|@()[]\":;\n -+0M"[rng() % 15];
          break;
        case 1:
          s.erase(at, 1 + rng() % 8);
          break;
        default:
          s.insert(at, 1, "\"\n:|"[rng() % 4]);
          break;
      }
    }
    Result<DbcDatabase> db = DbcDatabase::parse(s, "fuzz.dbc");
    if (!db.ok()) continue;
    ++parsed;
    EXPECT_LE(db->messages().size(), 2u);
    // Decoding whatever survived stays within the payload.
    const std::uint8_t data[8] = {0xFF, 0, 0xFF, 0, 0xFF, 0, 0xFF, 0};
    for (const DbcMessage& m : db->messages())
      for (const DbcSignal& sig : m.signals) (void)decode_signal(m, sig, data, 8);
  }
  EXPECT_GT(parsed, 100);
}

TEST(Dbc, NoMessageIsAnError) {
  Result<DbcDatabase> db = DbcDatabase::parse("VERSION \"\"\n", "empty.dbc");
  ASSERT_FALSE(db.ok());
  EXPECT_NE(db.error().message.find("empty.dbc: no BO_"), std::string::npos);
}

}  // namespace
}  // namespace berann
