#include "bake/labels/glyph_atlas.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <set>

#include <ft2build.h>
#include FT_FREETYPE_H
#include <png.h>

namespace berann::bake {

namespace {

struct FtLibrary {
  FT_Library lib = nullptr;
  FT_Face face = nullptr;
  ~FtLibrary() {
    if (face != nullptr) FT_Done_Face(face);
    if (lib != nullptr) FT_Done_FreeType(lib);
  }
};

Status write_gray_png(const std::string& path, int width, int height,
                      const std::vector<std::uint8_t>& pixels) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return Error{path + ": cannot open for writing"};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    return Error{path + ": libpng failed to write the atlas"};
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    png_write_row(png, const_cast<png_bytep>(pixels.data() + static_cast<std::size_t>(y) * width));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
  return ok_status();
}

}  // namespace

Result<GlyphAtlas> write_glyph_atlas(const std::vector<SceneLabel>& labels,
                                     const std::vector<std::string>& names, const std::string& dir,
                                     const std::string& image_name, const std::string& font_path,
                                     int pixel_size) {
  std::set<std::uint32_t> codepoints;
  for (std::uint32_t c = 32; c < 127; ++c) codepoints.insert(c);
  codepoints.insert(0xFFFDu);
  for (const SceneLabel& l : labels) {
    for (std::uint32_t c : decode_utf8(l.text)) codepoints.insert(c);
  }
  for (const std::string& name : names) {
    for (std::uint32_t c : decode_utf8(name)) codepoints.insert(c);
  }
  FtLibrary ft;
  if (FT_Init_FreeType(&ft.lib) != 0) return Error{"FT_Init_FreeType failed"};
  if (FT_New_Face(ft.lib, font_path.c_str(), 0, &ft.face) != 0) {
    return Error{font_path + ": FreeType cannot open the font (fonts-dejavu-core installed?)"};
  }
  FT_Set_Pixel_Sizes(ft.face, 0, static_cast<FT_UInt>(pixel_size));

  GlyphAtlas atlas;
  atlas.image_file = image_name;
  atlas.pixel_size = pixel_size;
  atlas.spread_px = 8.0f;  // FreeType's default SDF spread
  atlas.width = 1024;
  struct Bitmap {
    GlyphInfo info;
    std::vector<std::uint8_t> pixels;
  };
  std::vector<Bitmap> bitmaps;
  for (std::uint32_t cp : codepoints) {
    const FT_UInt index = FT_Get_Char_Index(ft.face, cp);
    if (index == 0 && cp != 32) continue;  // not in the font
    if (FT_Load_Glyph(ft.face, index, FT_LOAD_DEFAULT) != 0) continue;
    FT_GlyphSlot slot = ft.face->glyph;
    Bitmap b;
    b.info.codepoint = cp;
    b.info.advance = static_cast<float>(slot->advance.x) / 64.0f;
    if (slot->outline.n_points > 0 && FT_Render_Glyph(slot, FT_RENDER_MODE_SDF) == 0) {
      const FT_Bitmap& bm = slot->bitmap;
      b.info.width = static_cast<int>(bm.width);
      b.info.height = static_cast<int>(bm.rows);
      b.info.bearing_x = static_cast<float>(slot->bitmap_left);
      b.info.bearing_y = static_cast<float>(slot->bitmap_top);
      b.pixels.resize(static_cast<std::size_t>(bm.width) * bm.rows);
      for (unsigned y = 0; y < bm.rows; ++y) {
        std::copy_n(bm.buffer + static_cast<std::ptrdiff_t>(y) * bm.pitch, bm.width,
                    b.pixels.begin() + static_cast<std::ptrdiff_t>(y) * bm.width);
      }
    }
    bitmaps.push_back(std::move(b));
  }
  // Shelf packing, tallest first.
  std::vector<Bitmap*> order;
  for (Bitmap& b : bitmaps) order.push_back(&b);
  std::sort(order.begin(), order.end(),
            [](const Bitmap* a, const Bitmap* b) { return a->info.height > b->info.height; });
  int x = 1, y = 1, shelf = 0;
  for (Bitmap* b : order) {
    if (x + b->info.width + 1 > atlas.width) {
      x = 1;
      y += shelf + 1;
      shelf = 0;
    }
    b->info.x = x;
    b->info.y = y;
    x += b->info.width + 1;
    shelf = std::max(shelf, b->info.height);
  }
  atlas.height = y + shelf + 1;
  std::vector<std::uint8_t> image(static_cast<std::size_t>(atlas.width) * atlas.height, 0);
  for (const Bitmap& b : bitmaps) {
    for (int row = 0; row < b.info.height; ++row) {
      std::copy_n(
          b.pixels.begin() + static_cast<std::ptrdiff_t>(row) * b.info.width, b.info.width,
          image.begin() + static_cast<std::ptrdiff_t>(b.info.y + row) * atlas.width + b.info.x);
    }
    atlas.glyphs.push_back(b.info);
  }
  std::sort(atlas.glyphs.begin(), atlas.glyphs.end(),
            [](const GlyphInfo& a, const GlyphInfo& b) { return a.codepoint < b.codepoint; });
  if (Status s = write_gray_png(dir + "/" + image_name, atlas.width, atlas.height, image);
      !s.ok()) {
    return s.error();
  }
  return atlas;
}

}  // namespace berann::bake
