// A synthesised drive for tests: sim::synthesize_drive, its failure a test failure.
#pragma once

#include <utility>

#include <gtest/gtest.h>

#include "sim/drive_synth.hpp"

namespace berann::test {

inline sim::SimDrive simulate(const sim::SimConfig& c, const Route& route = sim::city_route()) {
  Result<sim::SimDrive> d = sim::synthesize_drive(route, c);
  EXPECT_TRUE(d.ok()) << (d.ok() ? "" : d.error().message);
  return std::move(*d);
}

}  // namespace berann::test
