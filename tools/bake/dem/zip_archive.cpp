#include "bake/dem/zip_archive.hpp"

#include <algorithm>
#include <memory>

#include <unzip.h>

namespace berann::bake {
namespace {

struct UnzCloser {
  void operator()(void* f) const { unzClose(f); }
};
using UnzPtr = std::unique_ptr<void, UnzCloser>;

Result<UnzPtr> open_zip(const std::string& zip_path) {
  UnzPtr zip(unzOpen64(zip_path.c_str()));
  if (!zip) return Error{"cannot open " + zip_path + " as a zip archive (missing or not a zip)"};
  return zip;
}

Result<ZipEntry> current_entry(void* zip, const std::string& zip_path) {
  unz_file_info64 info{};
  char name[1024] = {};
  if (unzGetCurrentFileInfo64(zip, &info, name, sizeof(name), nullptr, 0, nullptr, 0) != UNZ_OK)
    return Error{zip_path + ": corrupt zip directory"};
  return ZipEntry{name, info.uncompressed_size};
}

// Calls fn(entry) for each entry while fn returns true.
template <typename Fn>
Status for_each_entry(void* zip, const std::string& zip_path, const Fn& fn) {
  for (int rc = unzGoToFirstFile(zip); rc == UNZ_OK; rc = unzGoToNextFile(zip)) {
    Result<ZipEntry> entry = current_entry(zip, zip_path);
    if (!entry) return entry.error();
    if (!fn(*entry)) return ok_status();
  }
  return ok_status();
}

}  // namespace

Result<std::vector<ZipEntry>> list_zip_entries(const std::string& zip_path) {
  Result<UnzPtr> zip = open_zip(zip_path);
  if (!zip) return zip.error();
  std::vector<ZipEntry> entries;
  Status st = for_each_entry(zip->get(), zip_path, [&](const ZipEntry& e) {
    entries.push_back(e);
    return true;
  });
  if (!st) return st.error();
  return entries;
}

Result<std::vector<std::uint8_t>> read_zip_entry(
    const std::string& zip_path, const std::function<bool(const std::string&)>& match,
    const std::string& what, std::uint64_t max_bytes, std::string* entry_name) {
  Result<UnzPtr> zip = open_zip(zip_path);
  if (!zip) return zip.error();
  bool found = false;
  ZipEntry chosen;
  Status st = for_each_entry(zip->get(), zip_path, [&](const ZipEntry& e) {
    if (!match(e.name)) return true;
    found = true;
    chosen = e;
    return false;  // stay on this entry
  });
  if (!st) return st.error();
  if (!found) return Error{"no entry matching " + what + " in " + zip_path};
  if (chosen.size_bytes > max_bytes)
    return Error{zip_path + ": entry " + chosen.name + " claims " +
                 std::to_string(chosen.size_bytes) + " bytes uncompressed, more than the " +
                 std::to_string(max_bytes) + " expected of " + what};
  if (unzOpenCurrentFile(zip->get()) != UNZ_OK)
    return Error{zip_path + ": cannot open entry " + chosen.name};
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(chosen.size_bytes));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const unsigned chunk =
        static_cast<unsigned>(std::min<std::size_t>(bytes.size() - done, 1u << 20));
    const int n = unzReadCurrentFile(zip->get(), bytes.data() + done, chunk);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  const int close_rc = unzCloseCurrentFile(zip->get());  // checks the CRC
  if (done != bytes.size() || close_rc != UNZ_OK)
    return Error{zip_path + ": entry " + chosen.name + " is truncated or fails its CRC check"};
  if (entry_name != nullptr) *entry_name = chosen.name;
  return bytes;
}

}  // namespace berann::bake
