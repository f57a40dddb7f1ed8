// Reading entries out of a .zip archive (minizip): SRTM tiles ship as N43E007.hgt.zip, city
// models as zipped folders. Whole entries into memory; no writing, no encryption, no zip64
// streaming beyond what minizip does itself.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <berann/core/result.hpp>

namespace berann::bake {

struct ZipEntry {
  std::string name;              // path inside the archive, '/' separated
  std::uint64_t size_bytes = 0;  // uncompressed
};

// Every entry (folders included, as minizip lists them). Errors name the archive.
Result<std::vector<ZipEntry>> list_zip_entries(const std::string& zip_path);

// The first entry whose name satisfies `match`, uncompressed; its name goes to `entry_name`
// when given. "no entry matching <what> in <zip>" when there is none. An entry whose directory
// record claims more than `max_bytes` is an error before anything is allocated (a corrupt or
// hostile archive must not ask for gigabytes); one whose data is shorter than claimed or
// fails its CRC is an error too.
Result<std::vector<std::uint8_t>> read_zip_entry(
    const std::string& zip_path, const std::function<bool(const std::string&)>& match,
    const std::string& what, std::uint64_t max_bytes, std::string* entry_name = nullptr);

}  // namespace berann::bake
