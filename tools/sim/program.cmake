# berann-sim: drive synthesis. The synthesis itself is a small library (berann_sim) that the
# pose tests and the berann-bench "pose" suite link as well.
add_library(berann_sim STATIC sim/drive_synth.cpp)
target_include_directories(berann_sim PUBLIC ${CMAKE_CURRENT_LIST_DIR}/..)
target_link_libraries(berann_sim PUBLIC berann_core PRIVATE berann_options)

add_executable(berann-sim sim/berann_sim.cpp)
target_link_libraries(berann-sim PRIVATE berann_options berann_sim CLI11::CLI11)
