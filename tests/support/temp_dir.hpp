// A temporary folder for the files a test writes (drive folders, tiny city models, broken
// files); unique per process and per instance, removed with everything in it when the
// TempDir goes out of scope. Not thread-safe to share one instance across threads.
#pragma once

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>

namespace berann::test {

class TempDir {
 public:
  // `tag` only makes the folder name readable in a failure message.
  explicit TempDir(const std::string& tag = "tmp") {
    static std::atomic<int> counter{0};
    root_ =
        std::filesystem::temp_directory_path() /
        ("berann-test-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
    std::filesystem::create_directories(root_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  // The folder itself.
  std::string root() const { return root_.string(); }

  // The path of `name` inside the folder (not created).
  std::string path(const std::string& name) const { return (root_ / name).string(); }

  // Writes `bytes` to `name` in the folder and returns its path.
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string p = path(name);
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }

 private:
  std::filesystem::path root_;
};

}  // namespace berann::test
