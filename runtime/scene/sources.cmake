target_sources(${BERANN_MODULE_TARGET} PRIVATE
  scene/mesh.cpp
)
target_sources(${BERANN_MODULE_TARGET} PRIVATE
  scene/procedural_city.cpp
  scene/height_field.cpp
)
target_sources(${BERANN_MODULE_TARGET} PRIVATE
  scene/scene_pack.cpp
  scene/pack_index.cpp
  scene/scene_text.cpp
)
