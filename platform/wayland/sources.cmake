# A Wayland window (xdg-shell toplevel, EGL on wayland-egl). The xdg-shell glue is generated
# by wayland-scanner from wayland-protocols at build time, into its own small C library (not
# under Berann's warning flags: it is not our code).
if(BERANN_WITH_WAYLAND AND BERANN_WITH_EGL)
  pkg_check_modules(WAYLAND REQUIRED IMPORTED_TARGET wayland-client wayland-egl)
  pkg_get_variable(WAYLAND_PROTOCOLS_DIR wayland-protocols pkgdatadir)
  find_program(WAYLAND_SCANNER wayland-scanner REQUIRED)
  set(xdg_shell_xml ${WAYLAND_PROTOCOLS_DIR}/stable/xdg-shell/xdg-shell.xml)
  if(NOT EXISTS ${xdg_shell_xml})
    message(FATAL_ERROR "xdg-shell.xml not found in ${WAYLAND_PROTOCOLS_DIR} (Debian wayland-protocols)")
  endif()
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/wayland-generated)
  add_custom_command(
    OUTPUT ${gen}/xdg-shell-client-protocol.h ${gen}/xdg-shell-protocol.c
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
    COMMAND ${WAYLAND_SCANNER} client-header ${xdg_shell_xml} ${gen}/xdg-shell-client-protocol.h
    COMMAND ${WAYLAND_SCANNER} private-code ${xdg_shell_xml} ${gen}/xdg-shell-protocol.c
    DEPENDS ${xdg_shell_xml}
    COMMENT "wayland-scanner: xdg-shell"
    VERBATIM)
  add_library(berann_xdg_shell STATIC ${gen}/xdg-shell-protocol.c ${gen}/xdg-shell-client-protocol.h)
  target_include_directories(berann_xdg_shell PUBLIC ${gen})
  target_link_libraries(berann_xdg_shell PUBLIC PkgConfig::WAYLAND)
  target_sources(berann_platform PRIVATE wayland/wayland_window.cpp)
  target_link_libraries(berann_platform PRIVATE berann_xdg_shell)
else()
  target_sources(berann_platform PRIVATE wayland/wayland_window_none.cpp)
endif()
