# Labels stage: the SDF glyph atlas (FreeType, DejaVu Sans, libpng).
find_package(Freetype REQUIRED)
pkg_check_modules(BAKE_PNG REQUIRED IMPORTED_TARGET libpng)
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/glyph_atlas.cpp
)
target_link_libraries(berann_bake PRIVATE Freetype::Freetype PkgConfig::BAKE_PNG)
