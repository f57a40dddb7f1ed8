// Route files: GPX and GeoJSON (both parsers see every input); a route that parses is written
// as GPX and must read back with as many points.
#include <cstdlib>

#include <berann/geo/route_file.hpp>
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  const std::string_view text = fuzz::as_text(data, size);
  for (const Result<Route>& r :
       {parse_gpx(text, "fuzz.gpx"), parse_geojson(text, "fuzz.geojson")}) {
    if (!r.ok()) continue;
    const Result<Route> back = parse_gpx(route_to_gpx(*r), "fuzz_back.gpx");
    if (!back.ok() || back->points.size() != r->points.size()) std::abort();
  }
  return 0;
}
