# Command-line programs. Each program folder lists its target in program.cmake.
find_package(CLI11 REQUIRED)
file(GLOB BERANN_TOOL_PROGRAMS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*/program.cmake)
list(SORT BERANN_TOOL_PROGRAMS)
foreach(program ${BERANN_TOOL_PROGRAMS})
  include(${program})
endforeach()
