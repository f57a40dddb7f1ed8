// VideoWriter without FFmpeg (BERANN_WITH_FFMPEG=OFF): --video is one clear error.
#include "nav_video.hpp"

namespace berann::nav {

Result<std::unique_ptr<VideoWriter>> VideoWriter::open(const VideoOptions& options, glm::ivec2,
                                                       double) {
  return Error{"--video " + options.path +
               ": this berann-nav was built without FFmpeg (BERANN_WITH_FFMPEG=OFF)"};
}

}  // namespace berann::nav
