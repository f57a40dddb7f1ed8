target_sources(${BERANN_MODULE_TARGET} PRIVATE
  input/nmea.cpp
  input/gnss_fix.cpp
  input/gpsd_json.cpp
  input/candump.cpp
  input/dbc.cpp
  input/vehicle_profile.cpp
)
