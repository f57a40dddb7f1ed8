add_executable(berann-nav
  nav/nav_live.cpp
  nav/nav_main.cpp
  nav/nav_options.cpp
  nav/nav_paths.cpp
  nav/nav_startup.cpp
  nav/nav_window.cpp
)
target_link_libraries(berann-nav PRIVATE berann_options berann_runtime berann_platform CLI11::CLI11)
# --video: FFmpeg's libraries (Debian libavcodec-dev, libavformat-dev, libswscale-dev), in a
# module of their own that berann-nav loads only for --video (nav_video.hpp): linked into the
# executable they cost every start ~60 ms of dynamic loading before main().
if(BERANN_WITH_FFMPEG)
  pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
  add_library(berann-nav-video MODULE nav/nav_video.cpp)
  set_target_properties(berann-nav-video PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(berann-nav-video PRIVATE berann_options berann_core PkgConfig::FFMPEG)
  target_sources(berann-nav PRIVATE nav/nav_video_module.cpp)
  target_compile_definitions(berann-nav PRIVATE
    BERANN_NAV_VIDEO_MODULE_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/berann")
  target_link_libraries(berann-nav PRIVATE ${CMAKE_DL_LIBS})
  add_dependencies(berann-nav berann-nav-video)  # whoever builds berann-nav can --video
else()
  target_sources(berann-nav PRIVATE nav/nav_video_none.cpp)
endif()
