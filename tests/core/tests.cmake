berann_add_test(berann_core_test
  SOURCES core/result_test.cpp core/angle_test.cpp core/json_reader_test.cpp core/local_frame_test.cpp
          core/height_field_test.cpp
  LIBS berann_core berann_scene
  LABELS cpu)
