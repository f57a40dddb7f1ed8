target_sources(berann_runtime PRIVATE
  core/log.cpp
  core/file_io.cpp
  core/stats.cpp
)
