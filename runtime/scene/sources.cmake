target_sources(berann_runtime PRIVATE
  scene/mesh.cpp
)
