#include <berann/view/day_night.hpp>

#include <cmath>

#include <gtest/gtest.h>

#include <berann/render/palette.hpp>

namespace berann {
namespace {

constexpr GeoPoint kMonaco{43.7384, 7.4246, 0.0};
constexpr double kJune21 = 1782000000.0;  // 2026-06-21T00:00:00Z

double utc(int days_after_june_21, double hours) {
  return kJune21 + 86400.0 * days_after_june_21 + 3600.0 * hours;
}

TEST(SunElevation, NoonAndMidnightAtTheSolsticesMatchTheDeclination) {
  // Solar noon at Monaco's longitude is ~11:30 UTC; the elevation there is 90 - lat + decl.
  double best = -90.0;
  for (double h = 10.5; h <= 12.5; h += 1.0 / 60.0)
    best = std::max(best, sun_elevation(utc(0, h), kMonaco.lat_deg, kMonaco.lon_deg).value);
  EXPECT_NEAR(best, 90.0 - kMonaco.lat_deg + 23.436, 0.1);
  double lowest = 90.0;
  for (double h = 22.5; h <= 24.5; h += 1.0 / 60.0)
    lowest = std::min(lowest, sun_elevation(utc(0, h), kMonaco.lat_deg, kMonaco.lon_deg).value);
  EXPECT_NEAR(lowest, -(90.0 - kMonaco.lat_deg - 23.436), 0.1);
  // Half a year later the declination has the other sign.
  double winter = -90.0;
  for (double h = 10.5; h <= 12.5; h += 1.0 / 60.0)
    winter = std::max(winter, sun_elevation(utc(183, h), kMonaco.lat_deg, kMonaco.lon_deg).value);
  EXPECT_NEAR(winter, 90.0 - kMonaco.lat_deg - 23.436, 0.15);
  EXPECT_TRUE(std::isnan(sun_elevation(std::nan(""), 0.0, 0.0).value));
}

TEST(DayNight, FadesOverFadeSecondsAndNeverJumpsInOneFrame) {
  DayNightConfig c;
  c.fade_s = 2.0;
  DayNight dn(c);
  EXPECT_EQ(dn.update(0.0, std::nullopt), 0.0);  // nothing known: day
  EXPECT_EQ(dn.source(), DayNightSource::none);
  dn.set_light_sensor(true);
  double last = 0.0;
  for (int i = 1; i <= 60; ++i) {  // 30 fps
    const double b = dn.update(i / 30.0, std::nullopt);
    EXPECT_LE(b - last, 1.0 / 60.0 + 1e-12) << "frame " << i;
    EXPECT_GE(b, last);
    last = b;
  }
  EXPECT_NEAR(last, 1.0, 1e-12);
  EXPECT_EQ(dn.source(), DayNightSource::light_sensor);
  EXPECT_EQ(dn.switches(), 1u);
  // The host's setting wins over the sensor; time running backwards holds the blend.
  dn.set_override(false);
  EXPECT_NEAR(dn.update(2.5, std::nullopt), 0.75, 1e-12);
  EXPECT_NEAR(dn.update(1.0, std::nullopt), 0.75, 1e-12);
  EXPECT_NEAR(dn.update(std::nan(""), std::nullopt), 0.75, 1e-12);
  EXPECT_EQ(dn.source(), DayNightSource::override_);
}

TEST(DayNight, TheSunDecidesWithHysteresisAndAFirstFrameStartsAtItsTarget) {
  DayNight dn;
  dn.set_utc(utc(0, 23.0));                 // deep night in Monaco
  EXPECT_EQ(dn.update(0.0, kMonaco), 1.0);  // switched on at night: dark from the first frame
  EXPECT_EQ(dn.source(), DayNightSource::sun);
  // Without a place (a procedural scene) the sun is unknown: day.
  DayNight nowhere;
  nowhere.set_utc(utc(0, 23.0));
  EXPECT_EQ(nowhere.update(0.0, std::nullopt), 0.0);
  // Dawn: the sun crosses -4 deg (still night) and -2 deg (day) minutes apart.
  DayNight dawn;
  double t = 0.0;
  bool was_night = true;
  int changes = 0;
  for (double h = 3.0; h <= 6.0; h += 10.0 / 3600.0, t += 10.0) {
    dawn.set_utc(utc(0, h));
    dawn.update(t, kMonaco);
    const double e = sun_elevation(utc(0, h), kMonaco.lat_deg, kMonaco.lon_deg).value;
    if (e < -4.0) {
      EXPECT_TRUE(dawn.night()) << e;
    }
    if (e > -2.0) {
      EXPECT_FALSE(dawn.night()) << e;
    }
    changes += dawn.night() != was_night;
    was_night = dawn.night();
  }
  EXPECT_EQ(changes, 1);
}

TEST(Palette, MixBlendsDayToNightAndClamps) {
  const Palette d = Palette::day(), n = Palette::night();
  const std::size_t street = std::size_t(FeatureClass::street);
  EXPECT_EQ(mix(d, n, 0.0).class_rgba[street], d.class_rgba[street]);
  EXPECT_EQ(mix(d, n, 1.0).class_rgba[street], n.class_rgba[street]);
  EXPECT_EQ(mix(d, n, 7.0).sky_top, n.sky_top);
  EXPECT_EQ(mix(d, n, std::nan("")).sky_top, d.sky_top);
  const glm::vec4 half = mix(d, n, 0.5).class_rgba[street];
  EXPECT_NEAR(half.r, 0.5f * (d.class_rgba[street].r + n.class_rgba[street].r), 1e-6f);
  // Night is darker than day for the surfaces that fill a frame.
  for (FeatureClass c : {FeatureClass::ground, FeatureClass::building, FeatureClass::street})
    EXPECT_LT(n.class_rgba[std::size_t(c)].g, d.class_rgba[std::size_t(c)].g);
}

}  // namespace
}  // namespace berann
