// berann-nav --video: the replay's frames encoded to a video file through FFmpeg's libraries
// (libavformat picks the container from the file name, libavcodec encodes, libswscale turns
// RGBA into the encoder's pixel format). Each frame is stamped with its own time on the
// drive's clock, in milliseconds from the first, so the video plays at the drive's real rate
// whatever the render rate was. Opening checks what can be checked before any frame: the
// encoder exists, the size suits it, the file can be written. Errors name the file and the
// FFmpeg call with its decoded error. Built without FFmpeg (BERANN_WITH_FFMPEG=OFF), open()
// fails with one line saying so (nav_video_none.cpp).
//
// FFmpeg and the ~130 libraries it pulls in cost berann-nav some 60 ms of dynamic loading
// before main() on every start, and only --video needs them: the writer is a module of its
// own, berann-nav-video.so, loaded by open() on first use (nav_video_module.cpp) from beside
// the executable (the build tree) or from the install's lib/berann/. A missing or mismatched
// module is an error naming the file and what dlopen said.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>
#include <berann/render/image.hpp>

namespace berann::nav {

struct VideoOptions {
  std::string path;                 // out.mp4, out.mkv, ...; empty: no video
  std::string encoder = "libx264";  // an FFmpeg encoder name (ffmpeg -encoders)
  int crf = 23;                     // libx264/libx265 constant quality (lower: better, larger)
};

struct VideoCounts {
  std::uint64_t frames = 0;          // frames encoded
  std::uint64_t frames_dropped = 0;  // a frame in the same millisecond as the one before
  std::uint64_t bytes = 0;           // the file's size once finished
};

class VideoWriter {
 public:
  // Opens `options.path` for frames of `size` at a nominal `fps` (the last frame's duration
  // and the encoder's rate control; the time stamps are the frames' own).
  static Result<std::unique_ptr<VideoWriter>> open(const VideoOptions& options, glm::ivec2 size,
                                                   double fps);
  virtual ~VideoWriter() = default;
  // The frame drawn at `t_s` on the drive's clock (seconds; increasing).
  virtual Status add_frame(const Image& frame, double t_s) = 0;
  // Flushes the encoder and writes the container's index. Called once; a writer destroyed
  // without it leaves an unfinished file.
  virtual Status finish() = 0;
  virtual const VideoCounts& counts() const = 0;
};

// What berann-nav-video.so exports, as the C symbol kVideoModuleSymbol: the writer's
// factory. `abi` is kVideoModuleAbi of the build that made it; a module from another build
// is refused rather than called.
struct VideoModule {
  int abi = 0;
  Result<std::unique_ptr<VideoWriter>> (*open)(const VideoOptions&, glm::ivec2, double) = nullptr;
};
inline constexpr int kVideoModuleAbi = 1;
inline constexpr const char* kVideoModuleFile = "berann-nav-video.so";
inline constexpr const char* kVideoModuleSymbol = "berann_nav_video_module";

}  // namespace berann::nav
