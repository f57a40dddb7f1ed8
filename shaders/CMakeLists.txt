# Embeds every shader of this folder into a generated header (berann_shaders target), with
# `#include "x.glsl"` resolved at build time, so a deployed runtime is one binary.
set(BERANN_SHADER_SOURCES
  attributes.glsl
  bend.glsl
  landmark_scale.glsl
  geometry.vert
  zones.glsl
  facet.glsl
  geometry_main.glsl
  geometry.frag
  geometry_zoned.frag
  composite.vert
  composite.frag
  depth_read.frag
  label.vert
  label.frag
  imposter.frag
  imposter_atlas.vert
  imposter_atlas.frag
)
list(TRANSFORM BERANN_SHADER_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE shader_paths)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated/berann_shaders.hpp)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          "-DSHADERS=${BERANN_SHADER_SOURCES}" -DOUTPUT=${generated}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${shader_paths} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding shaders"
  VERBATIM)
add_custom_target(berann_shaders_gen DEPENDS ${generated})
add_library(berann_shaders INTERFACE)
add_dependencies(berann_shaders berann_shaders_gen)
target_include_directories(berann_shaders INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/generated)
