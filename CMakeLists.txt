cmake_minimum_required(VERSION 3.25)
project(berann VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(BERANN_WITH_EGL "Build the EGL display/context adapters (surfaceless, pbuffer)" ON)
option(BERANN_WITH_BAKE "Build berann-bake and its library (OSM, CityGML, CityJSON, DEM)" ON)
option(BERANN_WITH_GPIOD "Build the libgpiod GPIO adapter" ON)
option(BERANN_WITH_WAYLAND "Build the Wayland window (xdg-shell, wayland-egl)" ON)
option(BERANN_WITH_KMS "Build the KMS/GBM display (libdrm, libgbm, EGL on GBM)" ON)
option(BERANN_WITH_FFMPEG "berann-nav --video through FFmpeg's libraries" ON)
option(BERANN_WITH_TESTS "Build the tests" ON)
option(BERANN_WITH_WERROR "Treat warnings as errors on Berann targets" ON)
option(BERANN_SANITIZE
       "Build with AddressSanitizer + UndefinedBehaviorSanitizer; undefined behaviour aborts" OFF)
option(BERANN_DEBUG_INFO
       "Debug info (-g) where the build type has it; OFF compiles about a third faster (CI)" ON)

# One INTERFACE target carries the warning policy for every target we own.
add_library(berann_options INTERFACE)
target_compile_options(berann_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wcast-align -Wunused -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(BERANN_WITH_WERROR)
  # GCC 12's -Wmaybe-uninitialized gives false positives at -O3 (Release) on fixed-size
  # matrix code; it stays a warning.
  target_compile_options(berann_options INTERFACE -Werror -Wno-error=maybe-uninitialized)
endif()
if(NOT BERANN_DEBUG_INFO AND NOT BERANN_SANITIZE)
  # After the build type's -g, so it wins; the code is the same (debug info changes no codegen).
  target_compile_options(berann_options INTERFACE -g0)
endif()
if(BERANN_SANITIZE)
  # float-cast-overflow is not part of GCC's -fsanitize=undefined: a parsed double converted to
  # an integer out of range is one of the defect classes it must catch. No recovery, so a
  # finding fails its test. Every executable gets the sanitizers' defaults compiled in
  # (tools/sanitizers/sanitizer_defaults.cpp), so ctest and a tool run by hand behave alike.
  set(BERANN_SANITIZE_FLAGS -fsanitize=address,undefined,float-cast-overflow
      -fno-sanitize-recover=all -fno-omit-frame-pointer)
  # -O1 -g1 (line tables: reports still name file and line): a sanitized compile at -O2 -g
  # costs ~1.8x the CPU time (docs/stability.md, CI time), which the CI pass cannot afford.
  target_compile_options(berann_options INTERFACE ${BERANN_SANITIZE_FLAGS} -O1 -g1)
  target_link_options(berann_options INTERFACE ${BERANN_SANITIZE_FLAGS})
  target_sources(berann_options INTERFACE
    "$<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:${PROJECT_SOURCE_DIR}/tools/sanitizers/sanitizer_defaults.cpp>")
  target_compile_definitions(berann_options INTERFACE
    "$<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:BERANN_LSAN_SUPPRESSIONS=\"${PROJECT_SOURCE_DIR}/tools/sanitizers/lsan.supp\">")
endif()

option(BERANN_FUZZ "Build the libFuzzer harnesses (clang only; tools/fuzz.sh)" OFF)
if(BERANN_FUZZ)
  # Coverage for libFuzzer and ASan + UBSan on every Berann target; the harnesses link
  # -fsanitize=fuzzer themselves (tests/fuzz/tests.cmake).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BERANN_FUZZ needs clang (CXX=clang++-14); this is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  target_compile_options(berann_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(berann_options INTERFACE -fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
include(GNUInstallDirs)

add_subdirectory(shaders)
add_subdirectory(runtime)
add_subdirectory(platform)
add_subdirectory(tools)
include(cmake/BerannInstall.cmake)
if(BERANN_WITH_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
