target_sources(berann_runtime PRIVATE
  panorama/bspline.cpp
  panorama/arc_length_curve.cpp
  panorama/preset.cpp
  panorama/deformation.cpp
  panorama/curve_lut.cpp
)
