# `cmake --install`: the runtime libraries, their public headers (runtime/include/berann, and
# nothing else), the tools, the shipped presets and styles, a CMake package (find_package(Berann)
# gives Berann::core, ::scene, ::render, ::view and ::runtime, all of them) and a pkg-config
# file (berann.pc). The libraries are static: the package re-finds what they link privately
# (Draco, GeographicLib, GLESv2, libpng) so a consumer links with the one target it names.
# docs/embedding.md builds an app against the installed tree; tests/install checks it does.
include(CMakePackageConfigHelpers)

set(BERANN_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/Berann)
set(BERANN_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/berann)

set(berann_libraries berann_core berann_scene berann_render berann_view)
foreach(lib ${berann_libraries} berann_runtime)
  string(REPLACE "berann_" "" export_name ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${export_name})
endforeach()
install(TARGETS ${berann_libraries} berann_runtime EXPORT BerannTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/runtime/include/berann
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(EXPORT BerannTargets NAMESPACE Berann:: DESTINATION ${BERANN_INSTALL_CMAKEDIR})

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/BerannConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/BerannConfig.cmake
  INSTALL_DESTINATION ${BERANN_INSTALL_CMAKEDIR}
  PATH_VARS BERANN_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/BerannConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/BerannConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/BerannConfigVersion.cmake
        DESTINATION ${BERANN_INSTALL_CMAKEDIR})

# Relocatable: the prefix is found from where berann.pc lies (cmake --install --prefix P).
file(RELATIVE_PATH BERANN_PC_TO_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
configure_file(${CMAKE_CURRENT_LIST_DIR}/berann.pc.in ${CMAKE_CURRENT_BINARY_DIR}/berann.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/berann.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

foreach(tool berann-nav berann-bench berann-bake berann-sim)
  if(TARGET ${tool})
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
if(TARGET berann-nav-video)  # berann-nav --video's FFmpeg module (tools/nav/program.cmake)
  install(TARGETS berann-nav-video LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/berann)
endif()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/routes/presets ${PROJECT_SOURCE_DIR}/routes/styles
        DESTINATION ${BERANN_INSTALL_DATADIR})
