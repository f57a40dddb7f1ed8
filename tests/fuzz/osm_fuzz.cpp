// OSM XML through the bake importer (libosmium's XML reader, then the tag rules).
#include "bake/osm/osm_import.hpp"
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  const std::string path = fuzz::scratch_file("map.osm", fuzz::as_text(data, size));
  bake::ImportReport report;
  (void)bake::import_osm(path, LocalFrame(GeoPoint{43.73, 7.42, 0.0}), report);
  return 0;
}
