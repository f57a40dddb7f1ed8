// What the city model harnesses share: the input written as a file, its extent read, then the
// buildings imported with the given importer (CityJSON or CityGML).
#pragma once

#include <string>

#include "bake/citymodel/city_model_import.hpp"
#include "fuzz_support.hpp"

namespace berann::fuzz {

using CityModelImporter = Result<std::vector<bake::Building>> (*)(const std::string&,
                                                                  const LocalFrame&,
                                                                  bake::ImportReport&,
                                                                  const bake::CityModelOptions&);

inline int run_city_model(const std::uint8_t* data, std::size_t size, const std::string& file_name,
                          const std::string& crs_if_missing, const GeoPoint& origin,
                          CityModelImporter import) {
  const std::string path = scratch_file(file_name, as_text(data, size));
  bake::CityModelOptions options;
  options.crs_if_missing = crs_if_missing;
  if (!bake::city_model_extent(path, options).ok()) return 0;
  bake::ImportReport report;
  (void)import(path, LocalFrame(origin), report, options);
  return 0;
}

}  // namespace berann::fuzz
