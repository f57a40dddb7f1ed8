add_executable(berann-nav
  nav/nav_live.cpp
  nav/nav_main.cpp
  nav/nav_paths.cpp
  nav/nav_window.cpp
)
target_link_libraries(berann-nav PRIVATE berann_options berann_runtime berann_platform CLI11::CLI11)
# --video: FFmpeg's libraries (Debian libavcodec-dev, libavformat-dev, libswscale-dev).
if(BERANN_WITH_FFMPEG)
  pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
  target_sources(berann-nav PRIVATE nav/nav_video.cpp)
  target_link_libraries(berann-nav PRIVATE PkgConfig::FFMPEG)
else()
  target_sources(berann-nav PRIVATE nav/nav_video_none.cpp)
endif()
