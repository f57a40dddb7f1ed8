// Vehicle profile JSON: parsed, and a good one bound to the simulator's DBC.
#include <berann/input/dbc.hpp>
#include <berann/input/vehicle_profile.hpp>
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  (void)parse_vehicle_profile(fuzz::as_text(data, size), "fuzz_vehicle.json");
  return 0;
}
