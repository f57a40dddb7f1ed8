#include <berann/core/file_io.hpp>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace berann {
namespace {
Error file_error(const char* what, const std::string& path) {
  return Error{std::string(what) + " " + path + ": " + std::strerror(errno)};
}
}  // namespace

Result<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return file_error("cannot open", path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return file_error("cannot read", path);
  return text;
}

Result<std::vector<std::uint8_t>> read_binary_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return file_error("cannot open", path);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) return file_error("cannot read", path);
  return bytes;
}

Status write_binary_file(const std::string& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return file_error("cannot create", path);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) return file_error("cannot write", path);
  return ok_status();
}

Status write_text_file(const std::string& path, const std::string& text) {
  return write_binary_file(path, text.data(), text.size());
}

Status make_directories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) return Error{"cannot create directory " + path + ": " + ec.message()};
  return ok_status();
}

}  // namespace berann
