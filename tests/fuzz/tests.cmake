# Fuzz harnesses, one per parser (docs/stability.md). Every build: berann_fuzz_replay, one
# binary with every harness under its own name, and a cpu ctest per harness, fuzz_replay.<t>,
# that runs it on its committed inputs (fuzz/regressions/<t>/: small seeds and every finding's
# reproducer). With -DBERANN_FUZZ=ON (clang; tools/fuzz.sh) also fuzz_<t>, the libFuzzer binary.
set(BERANN_FUZZ_TARGETS nmea candump dbc vehicle_profile preset route view_style scene pack_index)
set(BERANN_FUZZ_LIBS berann_core berann_scene berann_view)
set(BERANN_FUZZ_BAKE_TARGETS cityjson citygml osm)
if(TARGET berann_bake)
  list(APPEND BERANN_FUZZ_TARGETS ${BERANN_FUZZ_BAKE_TARGETS})
  list(APPEND BERANN_FUZZ_LIBS berann_bake)
endif()

set(replay_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_replay)
set(replay_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.cpp)
set(table "")
foreach(t ${BERANN_FUZZ_TARGETS})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${t}_fuzz.cpp)
  if(BERANN_FUZZ)
    # Each libFuzzer binary links only the library its parser lives in.
    if(t IN_LIST BERANN_FUZZ_BAKE_TARGETS)
      set(libs berann_bake)
    elseif(t STREQUAL "view_style")
      set(libs berann_view)
    elseif(t STREQUAL "scene" OR t STREQUAL "pack_index")
      set(libs berann_scene)
    else()
      set(libs berann_core)
    endif()
    add_executable(fuzz_${t} ${src})
    target_link_libraries(fuzz_${t} PRIVATE berann_options ${libs})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endif()
  # The harness again under its own name, for the replay binary.
  file(CONFIGURE OUTPUT ${replay_dir}/${t}_replay.cpp
       CONTENT "#define BERANN_FUZZ_NAME berann_fuzz_${t}\n#include \"${src}\"\n")
  list(APPEND replay_sources ${replay_dir}/${t}_replay.cpp)
  string(APPEND table "BERANN_FUZZ_TARGET(${t})\n")
  add_test(NAME fuzz_replay.${t}
           COMMAND berann_fuzz_replay ${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${t})
  set_tests_properties(fuzz_replay.${t} PROPERTIES LABELS cpu)
endforeach()
file(CONFIGURE OUTPUT ${replay_dir}/replay_targets.inc CONTENT "${table}")
add_executable(berann_fuzz_replay ${replay_sources})
target_include_directories(berann_fuzz_replay PRIVATE ${replay_dir} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
target_link_libraries(berann_fuzz_replay PRIVATE berann_options ${BERANN_FUZZ_LIBS})
set_property(GLOBAL APPEND PROPERTY BERANN_CPU_TEST_TARGETS berann_fuzz_replay)
