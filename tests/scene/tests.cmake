# Scene pack tests: written by the bake's pack writer, read by the runtime loader (CPU only).
berann_add_test(berann_scene_test
  SOURCES scene/scene_pack_test.cpp scene/scene_tile_test.cpp
  LIBS berann_bake
  LABELS cpu)
berann_add_test(berann_scene_gltest
  SOURCES scene/scene_render_gltest.cpp render/gl_fixture.cpp
  LIBS berann_bake berann_platform berann_shaders ${GLESV2_LIBRARY}
  LABELS gl)
