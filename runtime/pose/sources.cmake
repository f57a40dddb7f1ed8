target_sources(${BERANN_MODULE_TARGET} PRIVATE
  pose/input_sources.cpp
  pose/pose_filter.cpp
  pose/route_matcher.cpp
  pose/speed_series.cpp
  pose/gnss_lag.cpp
  pose/pose_session.cpp
  pose/drive_replay.cpp
  pose/input_pump.cpp
)
