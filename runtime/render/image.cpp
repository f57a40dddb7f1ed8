#include <berann/render/image.hpp>

#include <png.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>

namespace berann {
namespace {
struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;
}  // namespace

Status write_png(const std::string& path, const Image& image) {
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) return Error{"cannot create " + path};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    return Error{"libpng: out of memory writing " + path};
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return Error{"libpng: failed writing " + path};
  }
  png_init_io(png, f.get());
  png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(image.pixel(0, y)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return ok_status();
}

Result<Image> read_png(const std::string& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    return Error{"cannot read PNG " + path + ": " + img.message};
  img.format = PNG_FORMAT_RGBA;
  Image out;
  out.width = static_cast<int>(img.width);
  out.height = static_cast<int>(img.height);
  out.rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr)) {
    std::string msg = img.message;
    png_image_free(&img);
    return Error{"cannot decode PNG " + path + ": " + msg};
  }
  return out;
}

ImageDiff compare_images(const Image& expected, const Image& actual, int channel_tolerance) {
  ImageDiff d;
  if (expected.width != actual.width || expected.height != actual.height) {
    d.differing_pixels =
        std::size_t(std::max(expected.width * expected.height, actual.width * actual.height));
    d.differing_fraction = 1.0;
    d.max_channel_delta = 255;
    d.diff = actual;
    return d;
  }
  d.diff = actual;
  const std::size_t n = std::size_t(actual.width) * actual.height;
  for (std::size_t i = 0; i < n; ++i) {
    int delta = 0;
    for (int c = 0; c < 3; ++c)
      delta =
          std::max(delta, std::abs(int(expected.rgba[i * 4 + c]) - int(actual.rgba[i * 4 + c])));
    d.max_channel_delta = std::max(d.max_channel_delta, delta);
    std::uint8_t* px = &d.diff.rgba[i * 4];
    if (delta > channel_tolerance) {
      ++d.differing_pixels;
      px[0] = 255, px[1] = 0, px[2] = 0;
    } else {
      for (int c = 0; c < 3; ++c) px[c] = static_cast<std::uint8_t>(px[c] / 3);
    }
    px[3] = 255;
  }
  d.differing_fraction = n ? double(d.differing_pixels) / double(n) : 0.0;
  return d;
}

}  // namespace berann
