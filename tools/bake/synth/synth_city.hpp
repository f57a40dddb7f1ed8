// The deterministic synthetic city of the shipped default scene, written as real input files
// so it goes through the same importers as real data: an OSM XML file (a street grid of
// secondary and residential streets, a curved primary arterial, a river with riverbanks and
// bridges, parks with a pond (a multipolygon with a hole) and a wood, landmarks, a few
// thousand buildings with building:levels or height), a route GPX along the arterial, and an
// SRTM3 .hgt tile with hills. Same options, same bytes (own PRNG, no std distributions).
// Not a city simulator: no addresses, no land use beyond the above.
#pragma once

#include <cstdint>
#include <string>

#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include "bake/bake_pipeline.hpp"

namespace berann::bake {

// The most buildings a synthetic city holds: it is written from memory (~1.6 GB resident at a
// million buildings), so more is refused with a message rather than left to the OOM killer.
inline constexpr std::size_t kMaxSynthBuildings = 2'000'000;

// The half extent of a city sized for `buildings` (1300 m up to 3000, growing with the square
// root beyond).
double synth_half_size_m(std::size_t buildings);

struct SynthOptions {
  std::uint32_t seed = 1;
  std::size_t target_buildings = 3000;
  GeoPoint center{43.55, 6.55, 0.0};  // inside SRTM tile N43E006
  // 0: sized for target_buildings (1300 m up to 3000 buildings, growing with the square root
  // beyond, so a larger target gets a larger city instead of the same one).
  double half_size_m = 0.0;
};

struct SynthFiles {
  std::string osm_path;    // city.osm
  std::string route_path;  // route.gpx
  std::string dem_path;    // N43E006.hgt
  std::size_t buildings = 0;
  std::size_t streets = 0;
  double half_size_m = 0.0;  // the city's half extent
};

Result<SynthFiles> write_synth_city(const std::string& dir, const SynthOptions& options = {});

// The inputs that bake the default scene from the written files: OSM, DEM and route with a
// 2 km corridor, so the whole city is kept (as routes/default/bake_default_scene.sh does).
// out_dir, presets and labels are the caller's.
BakeInputs synth_city_bake_inputs(const SynthFiles& files);

// The synthetic terrain height (m) at an ENU point of the city's frame (what the .hgt holds).
double synth_terrain_height_m(double x_m, double y_m);

}  // namespace berann::bake
