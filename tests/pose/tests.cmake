berann_add_test(berann_pose_test
  SOURCES pose/pose_filter_test.cpp pose/route_matcher_test.cpp pose/drive_replay_test.cpp
          pose/pose_session_test.cpp pose/layering_test.cpp pose/gnss_only_test.cpp
  LIBS berann_core berann_sim
  LABELS cpu)
# The pose tests are a pose-only consumer (berann_core + berann_sim): they link without GLES,
# EGL, Draco and libpng, and carry none of their code.
add_test(NAME link.pose_only_consumer_needs_no_gles_draco_png
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/link_check.sh
                 $<TARGET_FILE:berann_pose_test> "GLES|EGL|draco|png"
                 " gl[A-Z][A-Za-z]+$|draco::|png_")
set_tests_properties(link.pose_only_consumer_needs_no_gles_draco_png PROPERTIES LABELS cpu)
