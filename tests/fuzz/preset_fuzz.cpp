// Panorama preset files: parsed, and a good set interpolated across its range.
#include <berann/panorama/preset.hpp>
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  Result<panorama::PresetSet> set =
      panorama::parse_preset_set(std::string(fuzz::as_text(data, size)), "fuzz_presets.json");
  if (!set.ok()) return 0;
  for (double a = -10.0; a <= 100.0; a += 7.5) (void)panorama::interpolate(*set, Degrees(a));
  return 0;
}
