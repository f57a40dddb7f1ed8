// VideoWriter::open with FFmpeg in a module of its own (nav_video.hpp): berann-nav-video.so is
// loaded on the first --video, never before, so a run without --video does not load FFmpeg.
// Looked for beside the executable (the build tree), then in ../lib/berann/ from it (an
// install), then in the install's libdir as configured; RTLD_NODELETE keeps the writer's code
// mapped for as long as a writer may live.
#include <dlfcn.h>

#include <filesystem>
#include <vector>

#include "nav_video.hpp"

#ifndef BERANN_NAV_VIDEO_MODULE_DIR
#error "BERANN_NAV_VIDEO_MODULE_DIR: the installed module's folder (program.cmake)"
#endif

namespace berann::nav {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> module_candidates() {
  std::vector<fs::path> out;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    out.push_back(exe.parent_path() / kVideoModuleFile);
    out.push_back(exe.parent_path().parent_path() / "lib" / "berann" / kVideoModuleFile);
  }
  out.push_back(fs::path(BERANN_NAV_VIDEO_MODULE_DIR) / kVideoModuleFile);
  return out;
}

Result<const VideoModule*> load_module() {
  std::string tried;
  for (const fs::path& file : module_candidates()) {
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      tried += (tried.empty() ? "" : ", ") + file.string();
      continue;
    }
    void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (!handle) return Error{file.string() + ": " + ::dlerror()};
    const auto* module = static_cast<const VideoModule*>(::dlsym(handle, kVideoModuleSymbol));
    if (!module) return Error{file.string() + ": no " + std::string(kVideoModuleSymbol) + " in it"};
    if (module->abi != kVideoModuleAbi || !module->open)
      return Error{file.string() + ": a module of another build (interface " +
                   std::to_string(module->abi) + ", this berann-nav's " +
                   std::to_string(kVideoModuleAbi) + ")"};
    return module;
  }
  return Error{std::string("the FFmpeg module ") + kVideoModuleFile +
               " is not installed (looked in " + tried + ")"};
}

}  // namespace

Result<std::unique_ptr<VideoWriter>> VideoWriter::open(const VideoOptions& options, glm::ivec2 size,
                                                       double fps) {
  static const Result<const VideoModule*> module = load_module();  // once, on first use
  if (!module) return Error{"--video " + options.path + ": " + module.error().message};
  return (*module)->open(options, size, fps);
}

}  // namespace berann::nav
