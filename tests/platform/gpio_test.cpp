// The GPIO mapping without a chip: raw edges -> debounced role events.
#include "gpio/gpio_inputs.hpp"

#include <gtest/gtest.h>

#include <array>

namespace berann {
namespace {

GpioConfig config() {
  GpioConfig c;
  c.lines = {{GpioLine::day_night, 3, false},
             {GpioLine::reverse, 5, true},
             {GpioLine::view_button, 7, false}};
  c.debounce_s = 0.03;
  return c;
}

TEST(GpioEdgeMapper, DebouncedEdgesBecomeRoleEvents) {
  GpioEdgeMapper m(config());
  std::array<GpioEvent, 4> out{};
  m.edge(7, 1.000, true);  // button press with contact bounce
  m.edge(7, 1.004, false);
  m.edge(7, 1.008, true);
  m.edge(5, 1.010, true);  // reverse engaged
  m.edge(9, 1.010, true);  // a line we do not map: ignored
  EXPECT_EQ(m.poll(1.02, out), 0u);
  ASSERT_EQ(m.poll(1.05, out), 2u);
  EXPECT_EQ(out[0].line, GpioLine::reverse);
  EXPECT_TRUE(out[0].active);
  EXPECT_EQ(out[1].line, GpioLine::view_button);
  EXPECT_TRUE(out[1].active);
  EXPECT_DOUBLE_EQ(out[1].t_s, 1.05);
  EXPECT_EQ(m.poll(2.0, out), 0u);  // nothing new
}

TEST(GpioEdgeMapper, EdgesAreTimedByTheKernelStampWhenItIsOnTheSteadyClock) {
  struct Case {
    double event_s, now_s, expected_s;
  };
  for (const Case& c :
       {Case{100.00, 100.05, 100.00},                          // read 50 ms late: the edge time
        Case{100.0, 100.0, 100.0}, Case{1.7e9, 100.0, 100.0},  // CLOCK_REALTIME (old kernels)
        Case{10.0, 100.0, 100.0},                              // older than a minute: not ours
        Case{100.5, 100.0, 100.0}}) {                          // in the future: not ours
    EXPECT_DOUBLE_EQ(gpio_edge_time_s(c.event_s, c.now_s), c.expected_s)
        << c.event_s << " read at " << c.now_s;
  }
  // A press that bounced before a late read still settles from its real edge.
  GpioConfig config;
  config.lines = {{GpioLine::view_button, 4, false}};
  config.debounce_s = 0.03;
  GpioEdgeMapper m(config);
  m.edge(4, gpio_edge_time_s(10.000, 10.040), true);  // read 40 ms after the edge
  std::array<GpioEvent, 4> out{};
  ASSERT_EQ(m.poll(10.040, out), 1u);  // settled 30 ms after the edge, already
  EXPECT_TRUE(out[0].active);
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
