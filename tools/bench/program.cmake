add_executable(berann-bench
  bench/bench_main.cpp
  bench/bench_output.cpp
  bench/render_fixture.cpp
  bench/bench_render.cpp
  bench/bench_pose.cpp
)
# berann_sim (tools/sim/program.cmake): the pose suite simulates its drives.
target_link_libraries(berann-bench PRIVATE berann_options berann_runtime berann_platform berann_sim CLI11::CLI11)
target_compile_definitions(berann-bench PRIVATE BERANN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
