# OSM stage: libosmium import and the tag rules.
find_package(ZLIB REQUIRED)
find_package(BZip2 REQUIRED)
find_package(EXPAT REQUIRED)
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/osm_tags.cpp
  ${CMAKE_CURRENT_LIST_DIR}/osm_import.cpp
  ${CMAKE_CURRENT_LIST_DIR}/osm_extracts.cpp
  ${CMAKE_CURRENT_LIST_DIR}/coastline.cpp
)
target_link_libraries(berann_bake PRIVATE ZLIB::ZLIB BZip2::BZip2 EXPAT::EXPAT Threads::Threads)
# libosmium 2.19's builder trips GCC 12's -Wstringop-overread at -O2 (a false positive inside
# osmium/builder/osm_object_builder.hpp, inlined into our handler).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/osm_import.cpp
  ${CMAKE_CURRENT_LIST_DIR}/osm_extracts.cpp PROPERTIES
  COMPILE_OPTIONS -Wno-stringop-overread)
