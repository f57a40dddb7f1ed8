# Pack stage: scene.json and Draco tiles (the Draco encoder lives only here).
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/pack_writer.cpp
)
find_package(draco REQUIRED)
target_link_libraries(berann_bake PRIVATE draco::draco)
