// JsonReader by its messages: every failing read names the file, the JSON path and the reason.
#include <berann/core/json_reader.hpp>

#include <gtest/gtest.h>

#include <ostream>
#include <string>

namespace berann {
namespace {

enum class Gear { park, reverse, neutral, drive };
constexpr JsonName<Gear> kGears[] = {{"park", Gear::park},
                                     {"reverse", Gear::reverse},
                                     {"neutral", Gear::neutral},
                                     {"drive", Gear::drive}};

struct BadRead {
  const char* name;
  const char* json;
  void (*read)(const JsonValue& root);
  const char* message;  // exactly
};

void PrintTo(const BadRead& c, std::ostream* os) {
  *os << c.name;
}

class JsonReaderBad : public ::testing::TestWithParam<BadRead> {};

TEST_P(JsonReaderBad, NamesFilePathAndReason) {
  const BadRead& c = GetParam();
  JsonReader r("t.json");
  const nlohmann::json doc = r.parse(c.json);
  ASSERT_FALSE(r.failed()) << r.error().message;
  c.read(r.root(doc));
  ASSERT_TRUE(r.failed());
  EXPECT_EQ(r.error().message, c.message);
  EXPECT_FALSE(r.status().ok());
  EXPECT_EQ(r.status().error().message, c.message);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, JsonReaderBad,
    ::testing::Values(
        // Missing and wrong kinds.
        BadRead{"missing", "{}", [](const JsonValue& j) { (void)j["a"].number(); },
                "t.json: a: missing"},
        BadRead{"string_for_number", R"({"a": "1"})",
                [](const JsonValue& j) { (void)j["a"].number(); },
                "t.json: a: expected a number, found a string"},
        BadRead{"null_for_number", R"({"a": null})",
                [](const JsonValue& j) { (void)j["a"].number(); },
                "t.json: a: expected a number, found null"},
        BadRead{"number_for_string", R"({"a": 1})",
                [](const JsonValue& j) { (void)j["a"].string(); },
                "t.json: a: expected a string, found a number"},
        BadRead{"number_for_boolean", R"({"a": 0})",
                [](const JsonValue& j) { (void)j["a"].boolean(); },
                "t.json: a: expected a boolean, found a number"},
        BadRead{"top_level_array", "[]", [](const JsonValue& j) { (void)j.object(); },
                "t.json: expected an object, found an array"},
        BadRead{"member_of_a_number", R"({"a": 5})",
                [](const JsonValue& j) { (void)j["a"]["b"].number(); },
                "t.json: a: expected an object, found a number"},
        BadRead{"element_of_an_object", R"({"a": {}})",
                [](const JsonValue& j) { (void)j["a"][0].number(); },
                "t.json: a: expected an array, found an object"},
        BadRead{"members_of_an_array", R"({"a": []})",
                [](const JsonValue& j) { (void)j["a"].members(); },
                "t.json: a: expected an object, found an array"},
        // Integers: integral, in range of the target type and of the bounds.
        BadRead{"fraction_for_int", R"({"a": 1.5})",
                [](const JsonValue& j) { (void)j["a"].integer<int>(); },
                "t.json: a: expected an integer, found 1.5"},
        BadRead{"string_for_int", R"({"a": "7"})",
                [](const JsonValue& j) { (void)j["a"].integer<int>(); },
                "t.json: a: expected an integer, found a string"},
        BadRead{"huge_for_int", R"({"a": 1e30})",
                [](const JsonValue& j) { (void)j["a"].integer<int>(); },
                "t.json: a: must be in [-2147483648, 2147483647], found 1e+30"},
        BadRead{"above_int", R"({"a": 2147483648})",
                [](const JsonValue& j) { (void)j["a"].integer<int>(); },
                "t.json: a: must be in [-2147483648, 2147483647], found 2147483648"},
        BadRead{"above_uint8", R"({"a": 256})",
                [](const JsonValue& j) { (void)j["a"].integer<std::uint8_t>(); },
                "t.json: a: must be in [0, 255], found 256"},
        BadRead{"negative_for_uint8", R"({"a": -1})",
                [](const JsonValue& j) { (void)j["a"].integer<std::uint8_t>(); },
                "t.json: a: must be in [0, 255], found -1"},
        BadRead{"negative_for_size_t", R"({"a": -1})",
                [](const JsonValue& j) { (void)j["a"].integer<std::size_t>(); },
                "t.json: a: must be in [0, 18446744073709551615], found -1"},
        BadRead{"negative_float_for_size_t", R"({"a": -3.0})",
                [](const JsonValue& j) { (void)j["a"].integer<std::size_t>(); },
                "t.json: a: must be in [0, 18446744073709551615], found -3"},
        BadRead{"huge_for_size_t", R"({"a": 1.8446744073709552e19})",
                [](const JsonValue& j) { (void)j["a"].integer<std::size_t>(); },
                "t.json: a: must be in [0, 18446744073709551615], found 1.8446744073709552e+19"},
        BadRead{"above_int64", R"({"a": 9223372036854775808})",
                [](const JsonValue& j) { (void)j["a"].integer<std::int64_t>(); },
                "t.json: a: must be in [-9223372036854775808, 9223372036854775807], found "
                "9223372036854775808"},
        BadRead{"int_bounds", R"({"a": 120})",
                [](const JsonValue& j) { (void)j["a"].integer<int>(0, 90); },
                "t.json: a: must be in [0, 90], found 120"},
        BadRead{"size_t_bounds", R"({"a": 0})",
                [](const JsonValue& j) { (void)j["a"].integer<std::size_t>(1, 8); },
                "t.json: a: must be in [1, 8], found 0"},
        // Doubles: in [lo, hi], one-sided bounds said as such.
        BadRead{"number_bounds", R"({"a": 120})",
                [](const JsonValue& j) { (void)j["a"].number(0.0, 90.0); },
                "t.json: a: must be in [0, 90], found 120"},
        BadRead{"number_lower_bound", R"({"a": -5})",
                [](const JsonValue& j) { (void)j["a"].number(0.0); },
                "t.json: a: must be >= 0, found -5"},
        BadRead{"number_upper_bound", R"({"a": 0.25})",
                [](const JsonValue& j) { (void)j["a"].number(JsonValue::kLowest, 0.0001); },
                "t.json: a: must be <= 0.0001, found 0.25"},
        BadRead{"huge_number", R"({"a": -1.5e308})",
                [](const JsonValue& j) { (void)j["a"].number(-1e6, 1e6); },
                "t.json: a: must be in [-1000000, 1000000], found -1.5e+308"},
        // Arrays and tuples.
        BadRead{"vec3_of_two", R"({"v": [1, 2]})", [](const JsonValue& j) { (void)j["v"].vec3(); },
                "t.json: v: expected 3 values, found 2"},
        BadRead{"vec2_of_one", R"({"v": [1]})", [](const JsonValue& j) { (void)j["v"].vec2(); },
                "t.json: v: expected 2 values, found 1"},
        BadRead{"tuple_element", R"({"v": [1, "2", 3]})",
                [](const JsonValue& j) { (void)j["v"].numbers<3>(); },
                "t.json: v[1]: expected a number, found a string"},
        BadRead{"tuple_bounds", R"({"v": [1, 2, 3]})",
                [](const JsonValue& j) { (void)j["v"].numbers<3>(0.0, 2.0); },
                "t.json: v[2]: must be in [0, 2], found 3"},
        BadRead{"array_of_one_value", R"({"v": [1, 2]})",
                [](const JsonValue& j) { (void)j["v"].array(1); },
                "t.json: v: expected 1 value, found 2"},
        BadRead{"array_range", R"({"v": []})",
                [](const JsonValue& j) { (void)j["v"].array(2, 16); },
                "t.json: v: expected 2 to 16 values, found 0"},
        BadRead{"array_at_least", R"({"v": []})",
                [](const JsonValue& j) { (void)j["v"].array(1, JsonValue::kAnySize); },
                "t.json: v: expected at least 1 value, found 0"},
        BadRead{"string_for_array", R"({"v": "[1]"})",
                [](const JsonValue& j) { (void)j["v"].array(); },
                "t.json: v: expected an array, found a string"},
        // Enumerations.
        BadRead{"unknown_name", R"({"g": "parked"})",
                [](const JsonValue& j) { (void)j["g"].enumeration(kGears); },
                "t.json: g: expected one of park, reverse, neutral, drive, found \"parked\""},
        BadRead{"number_for_name", R"({"g": 2})",
                [](const JsonValue& j) { (void)j["g"].enumeration(kGears); },
                "t.json: g: expected one of park, reverse, neutral, drive, found a number"},
        BadRead{"missing_name", R"({})",
                [](const JsonValue& j) { (void)j["g"].enumeration(kGears); }, "t.json: g: missing"},
        BadRead{"long_name_clipped", R"({"g": "0123456789012345678901234567890123456789xyz"})",
                [](const JsonValue& j) { (void)j["g"].enumeration(kGears); },
                "t.json: g: expected one of park, reverse, neutral, drive, found "
                "\"0123456789012345678901234567890123456789...\""},
        BadRead{"quotes_escaped", R"({"g": "say \"hi\""})",
                [](const JsonValue& j) { (void)j["g"].enumeration(kGears); },
                R"(t.json: g: expected one of park, reverse, neutral, drive, found "say \"hi\"")"},
        // Optional members: absent is the fallback, present must be right.
        BadRead{"optional_of_wrong_kind", R"({"a": "x"})",
                [](const JsonValue& j) { (void)j["a"].optional_number(1.0); },
                "t.json: a: expected a number, found a string"},
        BadRead{"optional_out_of_bounds", R"({"a": 11})",
                [](const JsonValue& j) { (void)j["a"].optional_integer<int>(3, 0, 10); },
                "t.json: a: must be in [0, 10], found 11"},
        BadRead{"optional_string_of_wrong_kind", R"({"a": []})",
                [](const JsonValue& j) { (void)j["a"].optional_string("x"); },
                "t.json: a: expected a string, found an array"},
        // Paths: members, indices, keys that are not identifiers.
        BadRead{"nested_path", R"({"presets": [{"curve": [[0, 0], [1, "up"]]}]})",
                [](const JsonValue& j) { (void)j["presets"][0]["curve"][1].vec2(); },
                "t.json: presets[0].curve[1][1]: expected a number, found a string"},
        BadRead{"quoted_key", R"({"CityObjects": {"NL.Pand.1": {"type": 5}}})",
                [](const JsonValue& j) { (void)j["CityObjects"]["NL.Pand.1"]["type"].string(); },
                R"(t.json: CityObjects["NL.Pand.1"].type: expected a string, found a number)"},
        BadRead{"member_paths", R"({"signals": {"speed": {"scale": "2"}}})",
                [](const JsonValue& j) {
                  for (const JsonMember& m : j["signals"].members())
                    (void)m.value["scale"].number();
                },
                "t.json: signals.speed.scale: expected a number, found a string"},
        BadRead{"missing_element", R"({"v": [1]})",
                [](const JsonValue& j) { (void)j["v"][3].number(); }, "t.json: v[3]: missing"},
        BadRead{"own_reason", R"({"a": 1})",
                [](const JsonValue& j) { j["a"].fail("must be even"); }, "t.json: a: must be even"},
        BadRead{"own_expectation", R"({"a": [1]})",
                [](const JsonValue& j) { j["a"].expected("a CRS name or EPSG code"); },
                "t.json: a: expected a CRS name or EPSG code, found an array"},
        // Only the first error is kept.
        BadRead{"first_error_kept", R"({"b": true})",
                [](const JsonValue& j) {
                  (void)j["a"].number();
                  (void)j["b"].string();
                  j.fail("later");
                },
                "t.json: a: missing"}),
    [](const ::testing::TestParamInfo<BadRead>& p) { return std::string(p.param.name); });

TEST(JsonReader, GoodReadsReturnTheirValues) {
  JsonReader r("t.json");
  const nlohmann::json doc = r.parse(R"({
    "n": 2.5, "i": -7, "f": 3.0, "u8": 255, "big": 18446744073709551615, "min": -9223372036854775808,
    "s": "text", "b": true, "v": [1, 2, 3], "g": "neutral", "o": {"x": 1, "y": 2}})");
  ASSERT_FALSE(r.failed()) << r.error().message;
  const JsonValue j = r.root(doc);
  EXPECT_EQ(j["n"].number(0.0, 2.5), 2.5);
  EXPECT_EQ(j["i"].integer<int>(), -7);
  EXPECT_EQ(j["f"].integer<int>(), 3) << "an integral number written with a fraction";
  EXPECT_EQ(j["u8"].integer<std::uint8_t>(), 255);
  EXPECT_EQ(j["big"].integer<std::uint64_t>(), 18446744073709551615u);
  EXPECT_EQ(j["min"].integer<std::int64_t>(), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(j["s"].string(), "text");
  EXPECT_TRUE(j["b"].boolean());
  EXPECT_EQ(j["v"].vec3(), glm::dvec3(1, 2, 3));
  EXPECT_EQ(j["v"].array(), 3u);
  EXPECT_EQ(j["g"].enumeration(kGears), Gear::neutral);
  EXPECT_EQ(j["absent"].optional_number(4.5), 4.5);
  EXPECT_EQ(j["absent"].optional_integer<int>(-1), -1);
  EXPECT_EQ(j["absent"].optional_string("x"), "x");
  EXPECT_FALSE(j["absent"].optional_boolean(false));
  EXPECT_EQ(j["i"].optional_integer<int>(0), -7);
  EXPECT_FALSE(j["absent"].present());
  EXPECT_EQ(j["absent"]["deeper"].path(), "absent.deeper");
  const std::vector<JsonMember> members = j["o"].members();
  ASSERT_EQ(members.size(), 2u);
  EXPECT_EQ(members[1].key, "y");
  EXPECT_EQ(members[1].value.path(), "o.y");
  EXPECT_EQ(j["o"].size(), 2u);
  EXPECT_EQ(j["s"].size(), 0u);
  EXPECT_EQ(j["v"][2].message("three"), "t.json: v[2]: three");
  EXPECT_FALSE(r.failed()) << r.error().message;
  EXPECT_TRUE(r.status().ok());
}

TEST(JsonReader, FailedReadsReturnNeutralValuesInsideTheBounds) {
  JsonReader r("t.json");
  const nlohmann::json doc = r.parse(R"({"s": "x"})");
  const JsonValue j = r.root(doc);
  EXPECT_EQ(j["s"].number(), 0.0);
  EXPECT_EQ(j["s"].number(5.0, 9.0), 5.0);
  EXPECT_EQ(j["s"].integer<int>(-9, -2), -2);
  EXPECT_EQ(j["s"].integer<std::size_t>(3, 7), 3u);
  EXPECT_EQ(j["s"].vec3(), glm::dvec3(0.0));
  EXPECT_EQ(j["s"].array(), 0u);
  EXPECT_FALSE(j["s"].enumeration(kGears).has_value());
  EXPECT_FALSE(j["s"].boolean());
  EXPECT_EQ(j["none"].string(), "");
  EXPECT_TRUE(r.failed());
}

TEST(JsonReader, TextThatIsNotJsonIsATopLevelError) {
  struct Case {
    const char* text;
    const char* message;  // exactly, or a prefix when it ends in "..."
  };
  const Case cases[] = {
      {"{", "t.json: not valid JSON (parse error at line 1, column 2: ..."},
      {"", "t.json: not valid JSON (parse error at line 1, column 1: ..."},
      {"{\"a\": 1}\n{", "t.json: not valid JSON (parse error at line 2, column 1: ..."},
      {"[1e999]", "t.json: not valid JSON (number overflow parsing '1e999')"},
      {"[NaN]", "t.json: not valid JSON (parse error at line 1, column 2: ..."},
  };
  for (const Case& c : cases) {
    JsonReader r("t.json");
    const nlohmann::json doc = r.parse(c.text);
    EXPECT_TRUE(doc.is_discarded()) << c.text;
    ASSERT_TRUE(r.failed()) << c.text;
    const std::string expected = c.message;
    if (expected.ends_with("...")) {
      EXPECT_EQ(r.error().message.substr(0, expected.size() - 3),
                expected.substr(0, expected.size() - 3));
    } else {
      EXPECT_EQ(r.error().message, expected);
    }
  }
}

TEST(JsonReader, DeepNestingIsReportedWithoutRecursion) {
  constexpr int kDepth = 100000;
  const std::string deep = std::string(kDepth, '[') + std::string(kDepth, ']');
  {
    JsonReader r("deep.json");
    const nlohmann::json doc = r.parse(R"({"a": )" + deep + "}");
    ASSERT_FALSE(r.failed()) << r.error().message;
    const JsonValue j = r.root(doc);
    (void)j["a"].number();
    (void)j["a"].enumeration(kGears);
    EXPECT_EQ(j["a"].size(), 1u);
    ASSERT_TRUE(r.failed());
    EXPECT_EQ(r.error().message, "deep.json: a: expected a number, found an array");
  }
  {
    JsonReader r("deep.json");
    const nlohmann::json doc = r.parse(std::string(kDepth, '[') + "\"x\"");  // never closed
    ASSERT_TRUE(r.failed());
    EXPECT_EQ(r.error().message.find("deep.json: not valid JSON (parse error"), 0u);
  }
}

TEST(JsonReader, ItemErrorsAreHandedBackAndDoNotFailTheDocument) {
  JsonReader r("route.geojson");
  const nlohmann::json doc = r.parse(R"({"points": [[7.4, 43.7], [7.4, 91], "x", [7.5, 43.8]]})");
  const JsonValue points = r.root(doc)["points"];
  std::vector<std::string> bad;
  std::size_t good = 0;
  for (std::size_t i = 0; i < points.array(); ++i) {
    r.begin_item();
    const JsonValue p = points[i];
    if (p.array(2) == 2) {
      (void)p[0].number(-180.0, 180.0);
      (void)p[1].number(-90.0, 90.0);
    }
    (void)p[1].number();  // a second error in the item is not kept
    if (std::optional<Error> e = r.end_item()) {
      bad.push_back(e->message);
    } else {
      ++good;
    }
  }
  EXPECT_EQ(good, 2u);
  ASSERT_EQ(bad.size(), 2u);
  EXPECT_EQ(bad[0], "route.geojson: points[1][1]: must be in [-90, 90], found 91");
  EXPECT_EQ(bad[1], "route.geojson: points[2]: expected an array, found a string");
  EXPECT_FALSE(r.failed());
  EXPECT_TRUE(r.status().ok());
}

TEST(JsonReader, NumbersAndStringsAsMessagesShowThem) {
  EXPECT_EQ(JsonReader::number_text(0.0), "0");
  EXPECT_EQ(JsonReader::number_text(2.6), "2.6");
  EXPECT_EQ(JsonReader::number_text(-5.0), "-5");
  EXPECT_EQ(JsonReader::number_text(1e6), "1000000");
  EXPECT_EQ(JsonReader::number_text(0.0001), "0.0001");
  EXPECT_EQ(JsonReader::number_text(1e30), "1e+30");
  EXPECT_EQ(JsonReader::number_text(1e-12), "1e-12");
  EXPECT_EQ(JsonReader::quoted("a\nb"), "\"a?b\"");
  // Clipping never splits a UTF-8 character: 39 ASCII bytes, then a two-byte character.
  EXPECT_EQ(JsonReader::quoted(std::string(39, 'a') + "\xC3\xA9" + "tail"),
            "\"" + std::string(39, 'a') + "...\"");
}

}  // namespace
}  // namespace berann
