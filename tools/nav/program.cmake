add_executable(berann-nav
  nav/nav_live.cpp
  nav/nav_main.cpp
  nav/nav_paths.cpp
)
target_link_libraries(berann-nav PRIVATE berann_options berann_runtime berann_platform CLI11::CLI11)
