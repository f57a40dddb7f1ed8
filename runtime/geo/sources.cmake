target_sources(${BERANN_MODULE_TARGET} PRIVATE
  geo/local_frame.cpp
  geo/route_file.cpp
)
