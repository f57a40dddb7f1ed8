/// @file
/// RGBA8 images in memory (top-left origin) and PNG files (libpng). For frames, goldens and
/// diff images; not a general image library.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <berann/core/result.hpp>

namespace berann {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  ///< width * height * 4, row 0 at the top
  const std::uint8_t* pixel(int x, int y) const { return &rgba[(std::size_t(y) * width + x) * 4]; }
};

Status write_png(const std::string& path, const Image& image);
Result<Image> read_png(const std::string& path);

/// Per-pixel comparison for golden tests: a pixel differs when any channel differs by more
/// than channel_tolerance. Writes a diff image (differing pixels red over a dimmed copy).
struct ImageDiff {
  std::size_t differing_pixels = 0;
  double differing_fraction = 0.0;
  int max_channel_delta = 0;
  Image diff;
};
ImageDiff compare_images(const Image& expected, const Image& actual, int channel_tolerance);

}  // namespace berann
