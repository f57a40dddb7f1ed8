target_sources(berann_runtime PRIVATE
  scene/mesh.cpp
)
target_sources(berann_runtime PRIVATE
  scene/procedural_city.cpp
  scene/height_field.cpp
)
target_sources(berann_runtime PRIVATE
  scene/scene_pack.cpp
)
