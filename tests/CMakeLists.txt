# Tests grouped by what they need: *_test (pure CPU), *_gltest (EGL surfaceless GLES),
# hardware tests skip unless BERANN_REQUIRE_HW=1. Each folder lists its tests in tests.cmake.
find_package(GTest REQUIRED)
include(GoogleTest)

# Where the real data lives (tests skip with a message when it is absent).
set(BERANN_SHARED_DATA ${PROJECT_SOURCE_DIR}/../shared/data CACHE PATH "Real test data folder")

# Under -DBERANN_SANITIZE=ON the gl tests run without LeakSanitizer: Mesa llvmpipe's
# JIT-compiled code leaks 112 bytes in 2 calloc'd objects per process, and LSan attributes
# their frames to the JIT's anonymous mapping, so no suppression in tools/sanitizers/lsan.supp
# can name them. ASan's memory errors and UBSan stay on; the cpu tests keep leak checking.
set(BERANN_GL_SANITIZE_ENV "ASAN_OPTIONS=detect_leaks=0")

# berann_add_test(name SOURCES ... LIBS ... [LABELS ...])
function(berann_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE berann_options GTest::gtest GTest::gtest_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    BERANN_SHARED_DATA="${BERANN_SHARED_DATA}"
    BERANN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(env "")
  if(BERANN_SANITIZE AND "gl" IN_LIST T_LABELS)
    set(env ${BERANN_GL_SANITIZE_ENV})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "${env}")
  if("cpu" IN_LIST T_LABELS)
    set_property(GLOBAL APPEND PROPERTY BERANN_CPU_TEST_TARGETS ${name})
  endif()
endfunction()

file(GLOB BERANN_TEST_GROUPS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
list(SORT BERANN_TEST_GROUPS)
# Developers may build a subset: -DBERANN_TEST_ONLY="panorama;render".
set(BERANN_TEST_ONLY "" CACHE STRING "Test groups (folders) to build; empty = all")
foreach(group ${BERANN_TEST_GROUPS})
  get_filename_component(group_dir ${group} DIRECTORY)
  if(BERANN_TEST_ONLY AND NOT group_dir IN_LIST BERANN_TEST_ONLY)
    continue()
  endif()
  include(${group})
endforeach()

# What `ctest -L cpu` needs, and nothing else: `cmake --build B --target berann_cpu_tests`
# (the sanitizer pass of tools/test.sh builds only these).
get_property(BERANN_CPU_TEST_TARGETS GLOBAL PROPERTY BERANN_CPU_TEST_TARGETS)
add_custom_target(berann_cpu_tests DEPENDS ${BERANN_CPU_TEST_TARGETS})
