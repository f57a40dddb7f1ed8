/// @file
/// UTF-8 text to Unicode codepoints: for the glyph atlas (bake) and label layout (view).
/// Invalid or truncated sequences become U+FFFD, one per bad byte; never fails.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace berann {

inline constexpr std::uint32_t kReplacementCodepoint = 0xFFFD;

std::vector<std::uint32_t> decode_utf8(std::string_view text);

}  // namespace berann
