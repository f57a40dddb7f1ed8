berann_add_test(berann_input_test
  SOURCES input/nmea_test.cpp input/gpsd_logs_test.cpp input/candump_test.cpp
          input/dbc_test.cpp input/vehicle_profile_test.cpp input/real_can_test.cpp
          input/route_file_test.cpp input/gpsd_json_test.cpp
  LIBS berann_core
  LABELS cpu)
