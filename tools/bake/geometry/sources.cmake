# Geometry stage: triangulation (CGAL), extrusion, street ribbons, corridor clipping (Clipper),
# bend-aware tessellation.
find_package(CGAL REQUIRED)
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET polyclipping)
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/polygon_math.cpp
  ${CMAKE_CURRENT_LIST_DIR}/triangulate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/extrude.cpp
  ${CMAKE_CURRENT_LIST_DIR}/clipper_paths.cpp
  ${CMAKE_CURRENT_LIST_DIR}/corridor.cpp
  ${CMAKE_CURRENT_LIST_DIR}/tessellation.cpp
)
target_link_libraries(berann_bake PRIVATE CGAL::CGAL PkgConfig::POLYCLIPPING)
