# Scene stage: the CityModel -> feature table, labels, meshes per layer and tile.
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/feature_builder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scene_builder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/tile_meshes.cpp
)
