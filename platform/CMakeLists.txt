# berann_platform: adapters from file descriptors, sockets, chips and displays to the
# runtime's small interfaces. Each adapter folder lists its sources in sources.cmake.
add_library(berann_platform STATIC)
target_include_directories(berann_platform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(berann_platform PUBLIC berann_runtime PRIVATE berann_options)

file(GLOB BERANN_PLATFORM_MODULES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*/sources.cmake)
list(SORT BERANN_PLATFORM_MODULES)
foreach(module ${BERANN_PLATFORM_MODULES})
  include(${module})
endforeach()
