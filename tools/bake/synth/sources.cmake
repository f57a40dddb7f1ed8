# Synthetic city stage: the default scene's OSM, GPX and DEM sources.
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/synth_city.cpp
)
