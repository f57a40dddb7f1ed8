# The navigation view: CPU parts (camera, policy, relevance, route overlay geometry).
berann_add_test(berann_view_test
  SOURCES view/route_overlay_test.cpp view/follow_camera_test.cpp view/view_policy_test.cpp
          view/relevance_test.cpp view/day_night_test.cpp
  LIBS berann_view
  LABELS cpu)
# Tile streaming's policy and budgets on a small written pack (no GL).
berann_add_test(berann_tile_streamer_test
  SOURCES view/tile_streamer_test.cpp
  LIBS berann_view berann_bake
  LABELS cpu)
# The view on real scenes (EGL surfaceless): picking, route, vehicle, metrics; tile streaming.
berann_add_test(berann_view_gltest
  SOURCES view/view_gltest.cpp view/tile_streaming_gltest.cpp render/gl_fixture.cpp
          citymodel/delft_variants.cpp
  LIBS berann_view berann_bake berann_platform
  LABELS gl)
