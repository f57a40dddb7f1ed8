berann_add_test(berann_panorama_test
  SOURCES panorama/curve_test.cpp panorama/deformation_test.cpp panorama/preset_test.cpp
  LIBS berann_core
  LABELS cpu)
