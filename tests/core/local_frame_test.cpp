#include <berann/geo/local_frame.hpp>

#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

namespace berann {
namespace {

TEST(LocalFrame, RoundTripsAndMeasuresMetres) {
  LocalFrame frame(GeoPoint{43.7384, 7.4246, 0.0});  // Monaco
  EXPECT_NEAR(glm::length(frame.to_enu(frame.origin())), 0.0, 1e-6);
  // 0.001 deg of latitude is about 111.1 m north.
  glm::dvec3 north = frame.to_enu(GeoPoint{43.7394, 7.4246, 0.0});
  EXPECT_NEAR(north.y, 111.1, 0.3);
  EXPECT_NEAR(north.x, 0.0, 1e-3);
  GeoPoint back = frame.to_geo(glm::dvec3(1234.5, -987.6, 12.0));
  glm::dvec3 again = frame.to_enu(back);
  EXPECT_NEAR(again.x, 1234.5, 1e-6);
  EXPECT_NEAR(again.y, -987.6, 1e-6);
  EXPECT_NEAR(again.z, 12.0, 1e-6);
}

TEST(LocalFrame, ValidateRejectsOutOfRange) {
  EXPECT_FALSE(validate(GeoPoint{91.0, 0.0, 0.0}).ok());
  EXPECT_EQ(validate(GeoPoint{91.0, 0.0, 0.0}).error().message.find("latitude"), 0u);
  EXPECT_FALSE(validate(GeoPoint{0.0, 181.0, 0.0}).ok());
  EXPECT_FALSE(validate(GeoPoint{std::nan(""), 0.0, 0.0}).ok());
  EXPECT_TRUE(validate(GeoPoint{43.7, 7.4, 0.0}).ok());
}

}  // namespace
}  // namespace berann
