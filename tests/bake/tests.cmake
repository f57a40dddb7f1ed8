# Bake tests: pure CPU; the Monaco/SRTM ones skip when ../shared/data is absent.
find_package(ZLIB REQUIRED)
find_package(BZip2 REQUIRED)
find_package(EXPAT REQUIRED)
berann_add_test(berann_bake_test
  SOURCES bake/triangulate_test.cpp bake/shapes_test.cpp bake/tessellation_test.cpp
          bake/osm_tags_test.cpp bake/corridor_loa_test.cpp bake/glyph_atlas_test.cpp
          bake/synth_city_test.cpp bake/city_model_bake_test.cpp bake/bake_jobs_test.cpp
          bake/osm_extracts_test.cpp bake/plan_strips_test.cpp citymodel/delft_variants.cpp
  LIBS berann_bake
  LABELS cpu)
berann_add_test(berann_bake_monaco_test
  SOURCES bake/osm_monaco_test.cpp
  LIBS berann_bake ZLIB::ZLIB BZip2::BZip2 EXPAT::EXPAT Threads::Threads
  LABELS cpu)
