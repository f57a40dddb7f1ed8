berann_add_test(berann_core_test
  SOURCES core/result_test.cpp core/local_frame_test.cpp core/height_field_test.cpp
  LIBS berann_runtime
  LABELS cpu)
