target_sources(berann_runtime PRIVATE
  geo/local_frame.cpp
  geo/route_file.cpp
)
