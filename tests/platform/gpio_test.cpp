// The GPIO mapping without a chip: raw edges -> debounced role events.
#include "gpio/gpio_inputs.hpp"

#include <gtest/gtest.h>

#include <array>

namespace berann {
namespace {

GpioConfig config() {
  GpioConfig c;
  c.lines = {{GpioLine::day_night, 3, false}, {GpioLine::reverse, 5, true}, {GpioLine::view_button, 7, false}};
  c.debounce_s = 0.03;
  return c;
}

TEST(GpioEdgeMapper, DebouncedEdgesBecomeRoleEvents) {
  GpioEdgeMapper m(config());
  std::array<GpioEvent, 4> out{};
  m.edge(7, 1.000, true);   // button press with contact bounce
  m.edge(7, 1.004, false);
  m.edge(7, 1.008, true);
  m.edge(5, 1.010, true);   // reverse engaged
  m.edge(9, 1.010, true);   // a line we do not map: ignored
  EXPECT_EQ(m.poll(1.02, out), 0u);
  ASSERT_EQ(m.poll(1.05, out), 2u);
  EXPECT_EQ(out[0].line, GpioLine::reverse);
  EXPECT_TRUE(out[0].active);
  EXPECT_EQ(out[1].line, GpioLine::view_button);
  EXPECT_TRUE(out[1].active);
  EXPECT_DOUBLE_EQ(out[1].t_s, 1.05);
  EXPECT_EQ(m.poll(2.0, out), 0u);  // nothing new
}

TEST(GpioInputs, ANonexistentChipIsAnErrorNamingIt) {
  GpioConfig c = config();
  c.chip = "gpiochip-berann-none";
  Result<std::unique_ptr<GpioInputs>> g = GpioInputs::open(c);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.error().message.find("gpiochip-berann-none"), std::string::npos) << g.error().message;
}

}  // namespace
}  // namespace berann
