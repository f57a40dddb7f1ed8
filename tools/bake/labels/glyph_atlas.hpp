// The SDF glyph atlas for street labels: every codepoint the labels use (plus printable
// ASCII), rendered by FreeType's SDF renderer from DejaVu Sans, packed in shelves into one
// single-channel PNG (128 = the glyph edge, spread_px pixels of distance either side), with
// metrics for the renderer. Not text layout along the polyline (the renderer places labels
// with the CPU deformation).
#pragma once

#include <string>
#include <vector>

#include <berann/core/result.hpp>
#include <berann/core/utf8.hpp>  // decode_utf8
#include <berann/scene/scene.hpp>

namespace berann::bake {

inline constexpr const char* kDefaultFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

// Writes dir/image_name and returns its description (image_file = image_name): printable ASCII,
// U+FFFD (the replacement glyph), and every character of the labels and of `names` (the
// landmark names the runtime draws above them) that the font has.
Result<GlyphAtlas> write_glyph_atlas(const std::vector<SceneLabel>& labels,
                                     const std::vector<std::string>& names, const std::string& dir,
                                     const std::string& image_name,
                                     const std::string& font_path = kDefaultFontPath,
                                     int pixel_size = 32);

}  // namespace berann::bake
