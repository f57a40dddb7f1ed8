# berann_bake: offline data preparation (OSM, CityGML, CityJSON, DEM, triangulation, Draco
# encoding). Never linked by berann-nav. Each stage folder lists its sources in sources.cmake.
file(GLOB BERANN_BAKE_STAGES ${CMAKE_CURRENT_LIST_DIR}/*/sources.cmake)
if(BERANN_WITH_BAKE AND BERANN_BAKE_STAGES)
  add_library(berann_bake STATIC ${CMAKE_CURRENT_LIST_DIR}/bake_pipeline.cpp)
  target_include_directories(berann_bake PUBLIC ${CMAKE_CURRENT_LIST_DIR}/..)
  target_link_libraries(berann_bake PUBLIC berann_runtime PRIVATE berann_options)
  target_compile_definitions(berann_bake PRIVATE BERANN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  list(SORT BERANN_BAKE_STAGES)
  foreach(stage ${BERANN_BAKE_STAGES})
    include(${stage})
  endforeach()

  add_executable(berann-bake ${CMAKE_CURRENT_LIST_DIR}/bake_main.cpp)
  target_link_libraries(berann-bake PRIVATE berann_bake berann_options CLI11::CLI11)
endif()
