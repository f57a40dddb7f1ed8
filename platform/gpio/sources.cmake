# GPIO lines through libgpiod v1.6, or a do-nothing twin when BERANN_WITH_GPIOD is OFF.
target_sources(berann_platform PRIVATE gpio/gpio_edge_mapper.cpp)
if(BERANN_WITH_GPIOD)
  pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
  target_sources(berann_platform PRIVATE gpio/gpio_inputs.cpp)
  target_link_libraries(berann_platform PRIVATE PkgConfig::GPIOD)
else()
  target_sources(berann_platform PRIVATE gpio/gpio_inputs_none.cpp)
endif()
