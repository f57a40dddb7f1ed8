# The command-line tools as a user runs them (smoke tests of the README's commands).
set(BERANN_TOOL_TEST_OUT ${CMAKE_BINARY_DIR}/test-out/tools)
add_test(NAME tools.nav_renders_frames
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/nav_smoke.sh $<TARGET_FILE:berann-nav>
                 ${BERANN_TOOL_TEST_OUT}/nav ${PROJECT_SOURCE_DIR})
add_test(NAME tools.nav_bad_input_is_one_clear_line
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/nav_errors.sh $<TARGET_FILE:berann-nav>
                 ${BERANN_TOOL_TEST_OUT}/nav_errors ${PROJECT_SOURCE_DIR})
add_test(NAME tools.bench_lists_and_runs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/bench_smoke.sh $<TARGET_FILE:berann-bench>
                 ${BERANN_TOOL_TEST_OUT}/bench)
set_tests_properties(tools.nav_renders_frames tools.nav_bad_input_is_one_clear_line PROPERTIES LABELS gl)
set_tests_properties(tools.bench_lists_and_runs PROPERTIES LABELS "gl;bench" TIMEOUT 600)
add_test(NAME tools.nav_video_has_the_drive_time
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/nav_video.sh $<TARGET_FILE:berann-nav>
                 ${BERANN_TOOL_TEST_OUT}/nav_video ${PROJECT_SOURCE_DIR})
set_tests_properties(tools.nav_video_has_the_drive_time PROPERTIES LABELS gl TIMEOUT 60 SKIP_RETURN_CODE 77)
# A real compositor: weston's headless backend, started and stopped by the script (exit 77,
# skipped, where weston is absent).
add_test(NAME tools.nav_wayland_window_is_paced_and_shows_the_frame
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/nav_wayland.sh $<TARGET_FILE:berann-nav>
                 ${BERANN_TOOL_TEST_OUT}/nav_wayland ${PROJECT_SOURCE_DIR})
set_tests_properties(tools.nav_wayland_window_is_paced_and_shows_the_frame PROPERTIES
                     LABELS gl TIMEOUT 60 SKIP_RETURN_CODE 77)
add_test(NAME tools.format_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/format_check.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(tools.format_check PROPERTIES LABELS cpu)
# Live input end to end: a pty carries NMEA and a socketpair CAN frames (the feeder plays the
# receiver and the bus) into berann-nav --gnss --can-fd, which must track and follow them.
add_executable(live_drive_feeder tools/live_drive_feeder.cpp)
target_link_libraries(live_drive_feeder PRIVATE berann_options berann_sim)
add_test(NAME tools.nav_live_tracks_gnss_and_can
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/nav_live.sh $<TARGET_FILE:berann-nav>
                 $<TARGET_FILE:live_drive_feeder> ${BERANN_TOOL_TEST_OUT}/nav_live
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(tools.nav_live_tracks_gnss_and_can PROPERTIES LABELS gl TIMEOUT 60)
if(BERANN_SANITIZE)
  set_tests_properties(tools.nav_renders_frames tools.nav_bad_input_is_one_clear_line
                       tools.bench_lists_and_runs tools.nav_live_tracks_gnss_and_can
                       tools.nav_video_has_the_drive_time
                       tools.nav_wayland_window_is_paced_and_shows_the_frame
                       PROPERTIES ENVIRONMENT "${BERANN_GL_SANITIZE_ENV}")
endif()
# A bake split into 4 tile jobs on a real Slurm job array merges into the single-process bake's
# pack: the script starts a private single-node cluster (tools/slurm/single_node.sh: munged,
# slurmctld, slurmd as root) and stops it (exit 77, skipped, where Slurm/munge are absent or
# this is not root). Not in the sanitizer pass (tools/test.sh), which covers the jobs through
# berann_bake_test's BakeJobs tests.
if(TARGET berann-bake)
  add_test(NAME tools.bake_slurm_array_equals_single_bake
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/bake_slurm.sh $<TARGET_FILE:berann-bake>
                   ${BERANN_TOOL_TEST_OUT}/bake_slurm ${PROJECT_SOURCE_DIR})
  set_tests_properties(tools.bake_slurm_array_equals_single_bake PROPERTIES
                       LABELS cpu TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
