berann_add_test(berann_render_test
  SOURCES render/camera_test.cpp render/image_test.cpp render/draw_list_test.cpp
  LIBS berann_render berann_view
  LABELS cpu)
berann_add_test(berann_render_gltest
  SOURCES render/gl_fixture.cpp render/shader_gltest.cpp render/agreement_gltest.cpp
          render/golden_gltest.cpp render/egl_gltest.cpp render/feature_style_gltest.cpp
          render/imposter_gltest.cpp
  LIBS berann_runtime berann_runtime_internals berann_platform berann_shaders ${GLESV2_LIBRARY}
  LABELS gl)
target_compile_definitions(berann_render_gltest PRIVATE
  BERANN_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/render/golden"
  BERANN_TEST_OUT_DIR="${CMAKE_BINARY_DIR}/test-out")
