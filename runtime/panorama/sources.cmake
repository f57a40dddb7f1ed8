target_sources(${BERANN_MODULE_TARGET} PRIVATE
  panorama/bspline.cpp
  panorama/arc_length_curve.cpp
  panorama/preset.cpp
  panorama/deformation.cpp
  panorama/deformation_inverse.cpp
  panorama/curve_lut.cpp
)
