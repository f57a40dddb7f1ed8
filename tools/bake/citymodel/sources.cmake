# City model importers: CityJSON (nlohmann-json), CityGML (libcitygml), reprojection (PROJ),
# face triangulation (the GLU tessellator).
find_package(PROJ REQUIRED CONFIG)
pkg_check_modules(GLU REQUIRED IMPORTED_TARGET glu)
# Debian 12's libcitygml-dev ships a CMake config and a .pc that demand libgdal-dev and
# libxerces-c-dev (for libcitygml's own reprojection and parsing, which need no headers of
# ours). Link the library itself; the loader resolves its dependencies.
find_library(BERANN_CITYGML_LIBRARY NAMES citygml REQUIRED)
find_path(BERANN_CITYGML_INCLUDE citygml/citygml.h REQUIRED)
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/building_assembly.cpp
  ${CMAKE_CURRENT_LIST_DIR}/city_model_import.cpp
  ${CMAKE_CURRENT_LIST_DIR}/citygml_import.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cityjson_import.cpp
  ${CMAKE_CURRENT_LIST_DIR}/crs_transform.cpp
  ${CMAKE_CURRENT_LIST_DIR}/face_triangulator.cpp
)
target_include_directories(berann_bake SYSTEM PRIVATE ${BERANN_CITYGML_INCLUDE})
target_link_libraries(berann_bake PRIVATE PROJ::proj ${BERANN_CITYGML_LIBRARY} PkgConfig::GLU)
find_package(EXPAT REQUIRED)
target_link_libraries(berann_bake PRIVATE EXPAT::EXPAT)
