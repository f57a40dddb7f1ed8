target_sources(${BERANN_MODULE_TARGET} PRIVATE
  core/log.cpp
  core/file_io.cpp
  core/json_reader.cpp
  core/stats.cpp
  core/utf8.cpp
)
