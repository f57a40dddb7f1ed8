// CityJSON through the bake importer (its extent, then the buildings).
#include "city_model_fuzz.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  return berann::fuzz::run_city_model(data, size, "model.city.json", "EPSG:7415", {52.0, 4.36, 0.0},
                                      &berann::bake::import_cityjson);
}
