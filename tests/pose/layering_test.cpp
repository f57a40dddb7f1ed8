// The pose and input modules stay platform-free: no socket, termios, gpiod, EGL or bake
// library header under runtime/input, runtime/pose or the route reader.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/test_data.hpp"

namespace berann {
namespace {

TEST(Layering, RuntimePoseAndInputIncludeNoPlatformHeader) {
  const char* forbidden[] = {"linux/can", "sys/socket.h", "net/if.h", "termios.h",
                             "gpiod.h",   "EGL/",         "wayland",  "gbm.h",
                             "osmium",    "citygml",      "proj.h",   "draco/compression/encode"};
  const std::filesystem::path root = std::filesystem::path(test::source_dir()) / "runtime";
  int files = 0;
  for (const char* dir : {"input", "pose", "geo"}) {
    for (const auto& entry : std::filesystem::directory_iterator(root / dir)) {
      std::ifstream in(entry.path());
      std::stringstream text;
      text << in.rdbuf();
      std::string line;
      while (std::getline(text, line)) {
        if (line.rfind("#include", 0) != 0) continue;
        for (const char* f : forbidden)
          EXPECT_EQ(line.find(f), std::string::npos) << entry.path() << ": " << line;
      }
      ++files;
    }
  }
  EXPECT_GT(files, 20);
}

}  // namespace
}  // namespace berann
