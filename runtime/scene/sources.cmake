target_sources(berann_runtime PRIVATE
  scene/mesh.cpp
)
target_sources(berann_runtime PRIVATE
  scene/procedural_city.cpp
)
target_sources(berann_runtime PRIVATE
  scene/scene_pack.cpp
)
