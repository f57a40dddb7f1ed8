add_executable(berann-bench
  bench/bench_main.cpp
  bench/bench_output.cpp
  bench/render_fixture.cpp
  bench/bench_render.cpp
  bench/bench_pose.cpp
)
# berann_sim (tools/sim/program.cmake): the pose and view suites simulate their drives.
target_link_libraries(berann-bench PRIVATE berann_options berann_runtime berann_platform berann_sim CLI11::CLI11)
target_compile_definitions(berann-bench PRIVATE BERANN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The view suite bakes its scenes in-process (berann_bake) from ../shared/data.
if(TARGET berann_bake)
  target_sources(berann-bench PRIVATE
    bench/bench_carto.cpp
    bench/bench_labels.cpp
    bench/bench_view.cpp
    bench/bench_view_bound.cpp
    bench/bench_view_scenes.cpp
    bench/bench_view_speed.cpp
    bench/bench_soak.cpp
    bench/bench_pacing.cpp
    bench/bench_scale.cpp
    bench/bench_bake.cpp
  )
  target_link_libraries(berann-bench PRIVATE berann_bake)
  target_compile_definitions(berann-bench PRIVATE BERANN_BENCH_WITH_VIEW=1
    BERANN_BENCH_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
endif()
