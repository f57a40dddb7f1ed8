# The navigation view: CPU parts (camera, policy, relevance, route overlay geometry).
berann_add_test(berann_view_test
  SOURCES view/route_overlay_test.cpp view/follow_camera_test.cpp view/view_policy_test.cpp
          view/relevance_test.cpp view/day_night_test.cpp view/zone_cells_test.cpp
          view/map_style_test.cpp view/street_labels_test.cpp
          view/landmark_scaling_test.cpp view/phone_test.cpp
  LIBS berann_view berann_runtime_internals
  LABELS cpu)
# Tile streaming's policy and budgets on a small written pack (no GL).
berann_add_test(berann_tile_streamer_test
  SOURCES view/tile_streamer_test.cpp
  LIBS berann_view berann_bake
  LABELS cpu)
# The view on real scenes (EGL surfaceless): picking, route, vehicle, metrics; tile streaming.
berann_add_test(berann_view_gltest
  SOURCES view/view_gltest.cpp view/labels_gltest.cpp view/carto_golden_gltest.cpp
          view/tile_streaming_gltest.cpp render/gl_fixture.cpp citymodel/delft_variants.cpp
  LIBS berann_view berann_bake berann_platform
  LABELS gl)
target_compile_definitions(berann_view_gltest PRIVATE
  BERANN_VIEW_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/view/golden"
  BERANN_TEST_OUT_DIR="${CMAKE_BINARY_DIR}/test-out")
# The fault catalogue (docs/stability.md): each fault injected while frames are drawn.
berann_add_test(berann_fault_gltest
  SOURCES view/fault_gltest.cpp render/gl_fixture.cpp
  LIBS berann_view berann_bake berann_platform berann_sim berann_runtime_internals
       ${GLESV2_LIBRARY}
  LABELS gl)
# A steady-state frame allocates nothing: a counting global operator new in its own binary.
berann_add_test(berann_frame_alloc_gltest
  SOURCES view/frame_alloc_gltest.cpp render/gl_fixture.cpp
  LIBS berann_view berann_bake berann_platform berann_sim
  LABELS gl)
# The phone profile on a context created as GLES 3.0: shaders and calls 3.0 only, portrait
# frames, touch-sized picking, frames skipped while nothing changes.
berann_add_test(berann_phone_gltest
  SOURCES view/phone_gltest.cpp
  LIBS berann_view berann_bake berann_platform berann_shaders berann_runtime_internals
       ${EGL_LIBRARY} ${GLESV2_LIBRARY}
  LABELS gl)
