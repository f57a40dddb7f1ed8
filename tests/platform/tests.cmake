berann_add_test(berann_platform_test
  SOURCES platform/socketcan_test.cpp platform/serial_test.cpp platform/gpio_test.cpp
          platform/gpsd_test.cpp platform/kms_test.cpp platform/heap_trim_test.cpp
          platform/huge_pages_test.cpp
  LIBS berann_platform
  LABELS cpu)
berann_add_test(berann_platform_hwtest
  SOURCES platform/platform_hwtest.cpp
  LIBS berann_platform
  LABELS hw)
