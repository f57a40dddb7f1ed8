// The FFmpeg VideoWriter (nav_video.hpp), built as the module berann-nav-video.so: libavformat
// muxer, libavcodec encoder, libswscale RGBA -> encoder format. Time base 1/1000 s: a frame's pts
// is its drive time in ms.
#include "nav_video.hpp"

#include <cmath>
#include <filesystem>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

namespace berann::nav {
namespace {

constexpr AVRational kMillis{1, 1000};

std::string av_error(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

struct FormatContextFree {
  void operator()(AVFormatContext* f) const {
    if (f && f->pb && !(f->oformat->flags & AVFMT_NOFILE)) avio_closep(&f->pb);
    avformat_free_context(f);
  }
};
struct CodecContextFree {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameFree {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketFree {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwsFree {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};

class FfmpegVideoWriter final : public VideoWriter {
 public:
  static Result<std::unique_ptr<VideoWriter>> open(const VideoOptions& o, glm::ivec2 size,
                                                   double fps);
  ~FfmpegVideoWriter() override = default;
  Status add_frame(const Image& frame, double t_s) override;
  Status finish() override;
  const VideoCounts& counts() const override { return counts_; }

 private:
  FfmpegVideoWriter() = default;
  Error fail(const char* call, int code) const {
    return Error{path_ + ": " + call + ": " + av_error(code)};
  }
  // Sends `frame` (null: flush) and writes every packet the encoder has ready.
  Status encode(const AVFrame* frame);

  std::string path_;
  glm::ivec2 size_{0};
  std::int64_t nominal_ms_ = 33;
  std::unique_ptr<AVFormatContext, FormatContextFree> format_;
  std::unique_ptr<AVCodecContext, CodecContextFree> codec_;
  std::unique_ptr<AVFrame, FrameFree> frame_;
  std::unique_ptr<AVPacket, PacketFree> packet_;
  std::unique_ptr<SwsContext, SwsFree> sws_;
  AVStream* stream_ = nullptr;
  double t0_s_ = NAN;
  std::int64_t last_pts_ = -1;
  bool finished_ = false;
  VideoCounts counts_;
};

Result<std::unique_ptr<VideoWriter>> FfmpegVideoWriter::open(const VideoOptions& o, glm::ivec2 size,
                                                             double fps) {
  av_log_set_level(AV_LOG_ERROR);  // FFmpeg's own lines only for errors
  const AVCodec* codec = avcodec_find_encoder_by_name(o.encoder.c_str());
  if (!codec || codec->type != AVMEDIA_TYPE_VIDEO)
    return Error{"--video-encoder " + o.encoder + ": no such video encoder in this FFmpeg (" +
                 LIBAVCODEC_IDENT + "; ffmpeg -encoders lists them)"};
  const AVOutputFormat* container = av_guess_format(nullptr, o.path.c_str(), nullptr);
  if (!container)
    return Error{"--video " + o.path + ": no container for this file name (try .mp4 or .mkv)"};
  if (size.x % 2 != 0 || size.y % 2 != 0)
    return Error{"--video " + o.path + ": the frame size " + std::to_string(size.x) + "x" +
                 std::to_string(size.y) + " must be even (4:2:0 video)"};

  std::unique_ptr<FfmpegVideoWriter> w(new FfmpegVideoWriter);
  w->path_ = o.path;
  w->size_ = size;
  w->nominal_ms_ = std::max<std::int64_t>(1, std::llround(1000.0 / fps));
  AVFormatContext* format = nullptr;
  if (int rc = avformat_alloc_output_context2(&format, container, nullptr, o.path.c_str()); rc < 0)
    return w->fail("avformat_alloc_output_context2", rc);
  w->format_.reset(format);
  w->codec_.reset(avcodec_alloc_context3(codec));
  w->frame_.reset(av_frame_alloc());
  w->packet_.reset(av_packet_alloc());
  w->stream_ = avformat_new_stream(format, nullptr);
  if (!w->codec_ || !w->frame_ || !w->packet_ || !w->stream_)
    return w->fail("av_*_alloc", AVERROR(ENOMEM));

  AVCodecContext* c = w->codec_.get();
  c->width = size.x;
  c->height = size.y;
  c->time_base = kMillis;
  c->framerate = av_d2q(fps, 1000);
  c->gop_size = std::max(1, int(std::lround(fps * 2.0)));  // a key frame every 2 s
  c->pix_fmt = AV_PIX_FMT_YUV420P;
  if (codec->pix_fmts) {  // the encoder's own first choice where it cannot do 4:2:0
    bool has_420 = false;
    for (const AVPixelFormat* f = codec->pix_fmts; *f != AV_PIX_FMT_NONE; ++f)
      has_420 = has_420 || *f == AV_PIX_FMT_YUV420P;
    if (!has_420) c->pix_fmt = codec->pix_fmts[0];
  }
  if (container->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  // libx264/libx265 only: fast presets (a replay is encoded while it renders) and a quality.
  if (codec->priv_class) {
    av_opt_set(c->priv_data, "preset", "veryfast", 0);
    av_opt_set_int(c->priv_data, "crf", o.crf, 0);
  }
  if (int rc = avcodec_open2(c, codec, nullptr); rc < 0) return w->fail("avcodec_open2", rc);
  if (int rc = avcodec_parameters_from_context(w->stream_->codecpar, c); rc < 0)
    return w->fail("avcodec_parameters_from_context", rc);
  w->stream_->time_base = kMillis;

  w->frame_->format = c->pix_fmt;
  w->frame_->width = size.x;
  w->frame_->height = size.y;
  if (int rc = av_frame_get_buffer(w->frame_.get(), 0); rc < 0)
    return w->fail("av_frame_get_buffer", rc);
  w->sws_.reset(sws_getContext(size.x, size.y, AV_PIX_FMT_RGBA, size.x, size.y, c->pix_fmt,
                               SWS_BILINEAR, nullptr, nullptr, nullptr));
  if (!w->sws_)
    return Error{o.path + ": sws_getContext: no RGBA conversion to the encoder's format"};

  if (!(container->flags & AVFMT_NOFILE)) {
    if (int rc = avio_open(&format->pb, o.path.c_str(), AVIO_FLAG_WRITE); rc < 0)
      return Error{"--video " + o.path + ": cannot write: " + av_error(rc)};
  }
  if (int rc = avformat_write_header(format, nullptr); rc < 0)
    return w->fail("avformat_write_header", rc);
  return std::unique_ptr<VideoWriter>(std::move(w));
}

Status FfmpegVideoWriter::add_frame(const Image& image, double t_s) {
  if (image.width != size_.x || image.height != size_.y)
    return Error{path_ + ": frame of " + std::to_string(image.width) + "x" +
                 std::to_string(image.height) + ", the video is " + std::to_string(size_.x) + "x" +
                 std::to_string(size_.y)};
  if (std::isnan(t0_s_)) t0_s_ = t_s;
  const std::int64_t pts = std::llround((t_s - t0_s_) * 1000.0);
  if (pts <= last_pts_) {  // the same millisecond (or a clock step back): one frame per tick
    ++counts_.frames_dropped;
    return Ok{};
  }
  if (int rc = av_frame_make_writable(frame_.get()); rc < 0)
    return fail("av_frame_make_writable", rc);
  const std::uint8_t* src[1] = {image.rgba.data()};
  const int src_stride[1] = {image.width * 4};
  sws_scale(sws_.get(), src, src_stride, 0, image.height, frame_->data, frame_->linesize);
  frame_->pts = pts;
  last_pts_ = pts;
  ++counts_.frames;
  return encode(frame_.get());
}

Status FfmpegVideoWriter::encode(const AVFrame* frame) {
  if (int rc = avcodec_send_frame(codec_.get(), frame); rc < 0)
    return fail("avcodec_send_frame", rc);
  for (;;) {
    const int rc = avcodec_receive_packet(codec_.get(), packet_.get());
    if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return Ok{};
    if (rc < 0) return fail("avcodec_receive_packet", rc);
    // Each frame lasts until the next; the encoder does not know that, so the last one gets
    // the nominal period (the muxer derives the others from the time stamps).
    if (packet_->duration <= 0) packet_->duration = nominal_ms_;
    av_packet_rescale_ts(packet_.get(), kMillis, stream_->time_base);
    packet_->stream_index = stream_->index;
    if (int w = av_interleaved_write_frame(format_.get(), packet_.get()); w < 0)
      return fail("av_interleaved_write_frame", w);
  }
}

Status FfmpegVideoWriter::finish() {
  if (finished_) return Ok{};
  finished_ = true;
  if (auto st = encode(nullptr); !st.ok()) return st;
  if (int rc = av_write_trailer(format_.get()); rc < 0) return fail("av_write_trailer", rc);
  if (format_->pb) avio_flush(format_->pb);
  std::error_code ec;
  counts_.bytes = std::filesystem::file_size(path_, ec);
  return Ok{};
}

}  // namespace
}  // namespace berann::nav

// The module's one export (nav_video.hpp): berann-nav's VideoWriter::open calls it.
extern "C" __attribute__((visibility("default")))
const berann::nav::VideoModule berann_nav_video_module{berann::nav::kVideoModuleAbi,
                                                       &berann::nav::FfmpegVideoWriter::open};
