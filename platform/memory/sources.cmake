# The malloc heap between frames: glibc's settings, size and malloc_trim, or nothing without glibc.
include(CheckSymbolExists)
check_symbol_exists(mallinfo2 "malloc.h" BERANN_HAVE_MALLINFO2)
target_sources(berann_platform PRIVATE memory/heap_trim.cpp memory/huge_pages.cpp)
if(BERANN_HAVE_MALLINFO2)  # glibc 2.33 on: mallinfo2, malloc_trim, mallopt
  target_sources(berann_platform PRIVATE memory/heap_trim_glibc.cpp)
else()
  target_sources(berann_platform PRIVATE memory/heap_trim_none.cpp)
endif()
