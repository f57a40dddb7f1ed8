# The platform-free core, as libraries split by what they link (no EGL/Wayland/GBM/SocketCAN/
# gpiod/termios anywhere here; GLES only in berann_render):
#   berann_core      core/ geo/ input/ pose/ panorama/   glm, nlohmann-json, GeographicLib
#   berann_scene     scene/                              + Draco (decoder)
#   berann_render    render/                             + GLES 3.0, libpng, embedded shaders
#   berann_view      view/   the navigation view a host embeds (follow camera, view-angle
#                            policy, relevance, route overlay, picking, frame metrics)
#   berann_runtime   all of them (what the tools link)
# Public headers live under include/berann/<module>/ and are included as <berann/...>; headers
# beside the sources (runtime/<module>/*.hpp) are private to their library. Each module lists
# its sources in its own sources.cmake (explicit lists, no globbing).
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(draco REQUIRED)
find_library(GEOGRAPHICLIB_LIBRARY GeographicLib REQUIRED)
find_library(GLESV2_LIBRARY GLESv2 REQUIRED)
find_package(PNG REQUIRED)

# berann_add_runtime_library(name modules... PUBLIC_LIBS ... PRIVATE_LIBS ...)
function(berann_add_runtime_library name)
  cmake_parse_arguments(L "" "" "MODULES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(${name} STATIC)
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # berann_options and berann_shaders are build-time only: an installed static library carries
  # its private link dependencies, and neither of those is one.
  target_link_libraries(${name} PUBLIC ${L_PUBLIC_LIBS}
    PRIVATE $<BUILD_INTERFACE:berann_options> ${L_PRIVATE_LIBS})
  foreach(module ${L_MODULES})
    set(BERANN_MODULE_TARGET ${name})
    include(${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake)
  endforeach()
endfunction()

berann_add_runtime_library(berann_core
  MODULES core geo input pose panorama
  PUBLIC_LIBS glm::glm nlohmann_json::nlohmann_json
  PRIVATE_LIBS ${GEOGRAPHICLIB_LIBRARY})
target_compile_definitions(berann_core PUBLIC GLM_FORCE_CXX17 GLM_ENABLE_EXPERIMENTAL)

berann_add_runtime_library(berann_scene
  MODULES scene
  PUBLIC_LIBS berann_core
  PRIVATE_LIBS draco::draco)

berann_add_runtime_library(berann_render
  MODULES render
  PUBLIC_LIBS berann_core berann_scene
  PRIVATE_LIBS $<BUILD_INTERFACE:berann_shaders> ${GLESV2_LIBRARY} PNG::PNG)

berann_add_runtime_library(berann_view
  MODULES view
  PUBLIC_LIBS berann_core berann_scene berann_render
  PRIVATE_LIBS Threads::Threads)

add_library(berann_runtime INTERFACE)
target_link_libraries(berann_runtime INTERFACE berann_core berann_scene berann_render berann_view)

# White-box tests only: the private headers beside the sources (GL layouts, programs).
add_library(berann_runtime_internals INTERFACE)
target_include_directories(berann_runtime_internals INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
