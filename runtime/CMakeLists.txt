# berann_runtime: the platform-free core. Each module lists its sources in its own
# sources.cmake (explicit lists, no globbing). No EGL/Wayland/GBM/SocketCAN/gpiod/termios here.
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(draco REQUIRED)
find_library(GEOGRAPHICLIB_LIBRARY GeographicLib REQUIRED)
find_library(GLESV2_LIBRARY GLESv2 REQUIRED)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)

add_library(berann_runtime STATIC)
target_include_directories(berann_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(berann_runtime
  PUBLIC glm::glm nlohmann_json::nlohmann_json
  PRIVATE berann_options berann_shaders ${GEOGRAPHICLIB_LIBRARY} ${GLESV2_LIBRARY}
          PkgConfig::PNG draco::draco)
target_compile_definitions(berann_runtime PUBLIC GLM_FORCE_CXX17 GLM_ENABLE_EXPERIMENTAL)

file(GLOB BERANN_RUNTIME_MODULES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*/sources.cmake)
list(SORT BERANN_RUNTIME_MODULES)
foreach(module ${BERANN_RUNTIME_MODULES})
  include(${module})
endforeach()
