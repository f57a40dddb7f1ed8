# DEM stage: SRTM .hgt / .hgt.zip (minizip) -> void-filled TerrainGrid -> terrain Mesh.
pkg_check_modules(MINIZIP REQUIRED IMPORTED_TARGET minizip)
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/srtm.cpp
  ${CMAKE_CURRENT_LIST_DIR}/terrain_grid.cpp
  ${CMAKE_CURRENT_LIST_DIR}/zip_archive.cpp
)
target_link_libraries(berann_bake PRIVATE PkgConfig::MINIZIP)
