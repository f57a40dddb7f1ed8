target_sources(berann_runtime PRIVATE
  input/nmea.cpp
  input/gnss_fix.cpp
  input/candump.cpp
  input/dbc.cpp
  input/vehicle_profile.cpp
)
