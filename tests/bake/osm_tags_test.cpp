#include <gtest/gtest.h>

#include <map>

#include "bake/osm/osm_tags.hpp"

namespace berann::bake::osm {
namespace {

TagLookup tags_of(const std::map<std::string, std::string>& m) {
  return [&m](const char* key) -> const char* {
    const auto it = m.find(key);
    return it == m.end() ? nullptr : it->second.c_str();
  };
}

TEST(OsmTags, ParseLength) {
  struct Case {
    const char* text;
    std::optional<double> metres;
  };
  const Case cases[] = {{"12", 12.0},           {"12.5 m", 12.5},     {"12,5", 12.5},
                        {"40'", 12.192},        {"10 ft", 3.048},     {"4m", 4.0},
                        {"tall", std::nullopt}, {"-3", std::nullopt}, {"12 storeys", std::nullopt}};
  for (const Case& c : cases) {
    const auto v = parse_length_m(c.text);
    ASSERT_EQ(v.has_value(), c.metres.has_value()) << c.text;
    if (v) {
      EXPECT_NEAR(*v, *c.metres, 1e-9) << c.text;
    }
  }
}

TEST(OsmTags, BuildingHeightRule) {
  struct Case {
    std::map<std::string, std::string> tags;
    double height_m;
    double min_height_m;
    HeightSource source;
  };
  const std::vector<Case> cases = {
      {{{"building", "yes"}, {"height", "21"}, {"building:levels", "3"}},
       21.0,
       0.0,
       HeightSource::tagged_height},
      {{{"building", "yes"}, {"building:levels", "4"}}, 12.0, 0.0, HeightSource::levels},
      {{{"building", "yes"}, {"building:levels", "4"}, {"roof:levels", "1"}},
       15.0,
       0.0,
       HeightSource::levels},
      {{{"building", "yes"}, {"building:levels", "4"}, {"roof:height", "2.5"}},
       14.5,
       0.0,
       HeightSource::levels},
      {{{"building", "yes"}, {"height", "bad"}, {"building:levels", "2"}},
       6.0,
       0.0,
       HeightSource::levels},
      {{{"building", "garage"}}, 3.0, 0.0, HeightSource::default_value},
      {{{"building", "house"}}, 6.0, 0.0, HeightSource::default_value},
      {{{"building", "yes"}}, 9.0, 0.0, HeightSource::default_value},
      {{{"building:part", "yes"}, {"height", "30"}, {"min_height", "10"}},
       30.0,
       10.0,
       HeightSource::tagged_height},
      {{{"building:part", "yes"}, {"building:levels", "6"}, {"building:min_level", "2"}},
       18.0,
       6.0,
       HeightSource::levels},
  };
  for (const Case& c : cases) {
    const HeightRule r = building_height(tags_of(c.tags));
    EXPECT_NEAR(r.height_m, c.height_m, 1e-9) << c.tags.begin()->second << " " << c.tags.size();
    EXPECT_NEAR(r.min_height_m, c.min_height_m, 1e-9);
    EXPECT_EQ(r.source, c.source);
  }
  const std::map<std::string, std::string> bad{{"building", "yes"}, {"height", "bad"}};
  EXPECT_EQ(building_height(tags_of(bad)).problem, "height=bad is not a length");
}

TEST(OsmTags, Classes) {
  const std::map<std::string, std::string> link{{"highway", "primary_link"}};
  EXPECT_EQ(street_class(tags_of(link)), StreetClass::primary);
  const std::map<std::string, std::string> proposed{{"highway", "proposed"}};
  EXPECT_FALSE(street_class(tags_of(proposed)).has_value());
  const std::map<std::string, std::string> tram{{"railway", "tram"}};
  EXPECT_EQ(street_class(tags_of(tram)), StreetClass::rail);
  const std::map<std::string, std::string> lanes{{"highway", "secondary"}, {"lanes", "2"}};
  EXPECT_NEAR(street_width_m(StreetClass::secondary, tags_of(lanes)), 6.5, 1e-9);
  std::string kind;
  const std::map<std::string, std::string> wood{{"natural", "wood"}, {"leaf_type", "mixed"}};
  EXPECT_TRUE(is_green_area(tags_of(wood), &kind));
  EXPECT_EQ(kind, "wood");
  const std::map<std::string, std::string> pond{{"natural", "water"}, {"water", "pond"}};
  EXPECT_TRUE(is_water_area(tags_of(pond), &kind));
  EXPECT_EQ(kind, "pond");
  const std::map<std::string, std::string> church{{"building", "church"}};
  EXPECT_TRUE(is_landmark(tags_of(church), 10.0));
  const std::map<std::string, std::string> tall{{"building", "yes"}};
  EXPECT_TRUE(is_landmark(tags_of(tall), 75.0));
  EXPECT_FALSE(is_landmark(tags_of(tall), 20.0));
}

}  // namespace
}  // namespace berann::bake::osm
