// The house rules of runtime/ (DESIGN §1), read from the sources themselves: no platform or
// bake-library header anywhere under runtime/, GLES only in render, public headers
// (runtime/include/berann/) free of GL and of private headers, and module dependencies one way.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "support/test_data.hpp"

namespace berann {
namespace {

namespace fs = std::filesystem;

struct SourceFile {
  fs::path path;
  std::string module;  // core, geo, input, ...
  bool is_public = false;
  std::vector<std::string> includes;  // the text between the delimiters
};

std::vector<SourceFile> runtime_sources() {
  const fs::path root = fs::path(test::source_dir()) / "runtime";
  std::vector<SourceFile> out;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".cpp" && ext != ".hpp") continue;
    SourceFile f;
    f.path = entry.path();
    const fs::path rel = fs::relative(entry.path(), root);
    auto it = rel.begin();
    f.is_public = *it == "include";
    if (f.is_public) std::advance(it, 2);  // include/berann/<module>/...
    f.module = it->string();
    std::ifstream in(entry.path());
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("#include", 0) != 0) continue;
      const auto open = line.find_first_of("<\"");
      const auto close = line.find_first_of(">\"", open + 1);
      if (open != std::string::npos && close != std::string::npos)
        f.includes.push_back(line.substr(open + 1, close - open - 1));
    }
    out.push_back(std::move(f));
  }
  return out;
}

TEST(Layering, NoPlatformOrBakeHeaderAnywhereInRuntime) {
  const char* forbidden[] = {"linux/can", "sys/socket.h", "net/if.h", "termios.h",
                             "gpiod.h",   "EGL/",         "wayland",  "gbm.h",
                             "xf86drm",   "osmium",       "citygml",  "proj.h",
                             "CGAL",      "clipper",      "ft2build", "draco/compression/encode"};
  const auto files = runtime_sources();
  for (const SourceFile& f : files)
    for (const std::string& inc : f.includes)
      for (const char* bad : forbidden)
        EXPECT_EQ(inc.find(bad), std::string::npos) << f.path << " includes " << inc;
  EXPECT_GT(files.size(), 70u);
}

TEST(Layering, GlesOnlyInRenderAndNeverInPublicHeaders) {
  for (const SourceFile& f : runtime_sources()) {
    for (const std::string& inc : f.includes) {
      const bool gl = inc.rfind("GLES", 0) == 0 || inc.rfind("GL/", 0) == 0;
      if (!gl) continue;
      EXPECT_EQ(f.module, "render") << f.path << " includes " << inc;
      EXPECT_FALSE(f.is_public) << f.path << " is a public header and includes " << inc;
    }
  }
}

TEST(Layering, PublicHeadersIncludeOnlyPublicHeaders) {
  for (const SourceFile& f : runtime_sources()) {
    if (!f.is_public) continue;
    for (const std::string& inc : f.includes) {
      const bool project = inc.find('/') != std::string::npos &&
                           inc.find(".hpp") != std::string::npos && inc.rfind("glm/", 0) != 0 &&
                           inc.rfind("nlohmann/", 0) != 0;
      if (!project) continue;
      EXPECT_EQ(inc.rfind("berann/", 0), 0u) << f.path << " includes " << inc;
    }
  }
}

TEST(Layering, ModulesDependOneWay) {
  // Each module and the modules it may include; nothing may include a module below it.
  const std::map<std::string, std::set<std::string>> allowed = {
      {"core", {"core"}},
      {"geo", {"core", "geo"}},
      {"input", {"core", "geo", "input"}},
      {"pose", {"core", "geo", "input", "pose"}},
      {"panorama", {"core", "panorama"}},
      {"scene", {"core", "geo", "scene"}},
      {"render", {"core", "geo", "panorama", "scene", "render"}},
      {"view", {"core", "geo", "input", "pose", "panorama", "scene", "render", "view"}},
  };
  int checked = 0;
  for (const SourceFile& f : runtime_sources()) {
    const auto rule = allowed.find(f.module);
    ASSERT_NE(rule, allowed.end()) << f.path << ": module " << f.module << " has no rule here";
    for (const std::string& inc : f.includes) {
      std::string target;
      if (inc.rfind("berann/", 0) == 0) {
        target = inc.substr(7, inc.find('/', 7) - 7);
      } else if (allowed.count(inc.substr(0, inc.find('/'))) &&
                 inc.find('/') != std::string::npos) {
        target = inc.substr(0, inc.find('/'));  // a private header beside the sources
        EXPECT_EQ(target, f.module) << f.path << " includes another module's private " << inc;
      } else {
        continue;
      }
      EXPECT_TRUE(rule->second.count(target)) << f.path << " (" << f.module << ") includes " << inc;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

}  // namespace
}  // namespace berann
