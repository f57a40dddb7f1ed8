# A bare KMS display (libdrm, libgbm, EGL on GBM). The connector and mode choice and the
# device listing are plain code, built always.
target_sources(berann_platform PRIVATE kms/kms_choice.cpp)
if(BERANN_WITH_KMS AND BERANN_WITH_EGL)
  pkg_check_modules(KMS REQUIRED IMPORTED_TARGET libdrm gbm)
  target_sources(berann_platform PRIVATE kms/kms_display.cpp)
  target_link_libraries(berann_platform PRIVATE PkgConfig::KMS)
else()
  target_sources(berann_platform PRIVATE kms/kms_display_none.cpp)
endif()
