/// @file
/// Whole-file reads and writes with errors that name the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <berann/core/result.hpp>

namespace berann {

Result<std::string> read_text_file(const std::string& path);
Result<std::vector<std::uint8_t>> read_binary_file(const std::string& path);
Status write_binary_file(const std::string& path, const void* data, std::size_t size);
Status write_text_file(const std::string& path, const std::string& text);
Status make_directories(const std::string& path);

}  // namespace berann
