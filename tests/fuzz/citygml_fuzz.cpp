// CityGML through the bake importer (libcitygml; its extent, then the buildings).
#include "city_model_fuzz.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  return berann::fuzz::run_city_model(data, size, "model.gml", "EPSG:28992", {52.08, 4.31, 0.0},
                                      &berann::bake::import_citygml);
}
