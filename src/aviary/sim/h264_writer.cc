#include "aviary/sim/h264_writer.h"

#include <cmath>
#include <cstdint>
#include <mutex>
#include <string>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/frame.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include "aviary/util/error.h"

namespace aviary {
namespace {

std::string AvError(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, text, sizeof(text));
  return text;
}

}  // namespace

struct H264Writer::State {
  std::filesystem::path path;
  int width = 0, height = 0;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  SwsContext* convert = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  std::int64_t next_pts = 0;
  bool header_written = false, closed = false;

  ~State() {
    av_packet_free(&packet);
    av_frame_free(&frame);
    sws_freeContext(convert);
    avcodec_free_context(&codec);
    if (format != nullptr) {
      if (format->pb != nullptr) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }

  [[noreturn]] void Fail(const std::string& what, int code) const {
    throw InternalError(fmt::format("{}: {} ({})", path.string(), what, AvError(code)));
  }

  // Sends `input` (nullptr: flush) and writes every packet the encoder gives back.
  void Encode(const AVFrame* input) {
    int status = avcodec_send_frame(codec, input);
    if (status < 0) Fail("the H.264 encoder refused a frame", status);
    while (true) {
      status = avcodec_receive_packet(codec, packet);
      if (status == AVERROR(EAGAIN) || status == AVERROR_EOF) return;
      if (status < 0) Fail("the H.264 encoder failed", status);
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      status = av_interleaved_write_frame(format, packet);  // takes the packet's data
      if (status < 0) Fail("cannot write a video packet", status);
    }
  }
};

H264Writer::H264Writer(const std::filesystem::path& path, int width, int height, double fps)
    : state_(std::make_unique<State>()) {
  // libx264 reports through FFmpeg's log, at INFO a dozen lines per file: errors only (what
  // the console showed with OpenCV's writer).
  static std::once_flag quiet;
  std::call_once(quiet, [] { av_log_set_level(AV_LOG_ERROR); });
  State& s = *state_;
  s.path = path;
  s.width = width;
  s.height = height;
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0) {
    ThrowInput("{}: H.264 frames need an even width and height (4:2:0), not {}x{}; use ffv1",
               path.string(), width, height);
  }
  if (!(fps > 0) || !std::isfinite(fps)) ThrowInput("{}: fps {} is invalid", path.string(), fps);
  const AVCodec* x264 = avcodec_find_encoder_by_name("libx264");
  if (x264 == nullptr) {
    ThrowInput(
        "video codec h264 is not available in this FFmpeg build (no libx264 encoder); "
        "use ffv1");
  }
  int status = avformat_alloc_output_context2(&s.format, nullptr, "mp4", path.c_str());
  if (status < 0 || s.format == nullptr) s.Fail("cannot set up an MP4 file", status);
  s.stream = avformat_new_stream(s.format, nullptr);
  s.codec = avcodec_alloc_context3(x264);
  s.frame = av_frame_alloc();
  s.packet = av_packet_alloc();
  if (s.stream == nullptr || s.codec == nullptr || s.frame == nullptr || s.packet == nullptr) {
    s.Fail("out of memory", AVERROR(ENOMEM));
  }
  const AVRational rate = av_d2q(fps, 100000);
  s.codec->width = width;
  s.codec->height = height;
  s.codec->pix_fmt = AV_PIX_FMT_YUV420P;
  s.codec->time_base = av_inv_q(rate);
  s.codec->framerate = rate;
  s.codec->thread_count = 1;  // nothing left to timing; a render encodes its views in parallel
  if ((s.format->oformat->flags & AVFMT_GLOBALHEADER) != 0) {
    s.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  }
  status = av_opt_set(s.codec->priv_data, "crf", "23", 0);
  if (status < 0) s.Fail("libx264 refused crf 23", status);
  // No MB-tree: libx264's MB-tree pass over its lookahead reads memory it never wrote (the
  // same frames encoded with glibc's malloc filling fresh memory with 0, 165 or 77 gave three
  // different files; with mbtree=0, one file for ten fill values). Without it, rate control is
  // plain CRF with qcomp; B-frames and their adaptive placement stay. Measured on 5 s of the
  // demo's training scene (480x300, 8 views): files 1.66x larger, PSNR against the lossless
  // render 34.7 dB instead of 34.2.
  status = av_opt_set(s.codec->priv_data, "x264-params", "mbtree=0", 0);
  if (status < 0) s.Fail("libx264 refused mbtree=0", status);
  status = avcodec_open2(s.codec, x264, nullptr);
  if (status < 0) s.Fail("cannot open the libx264 encoder", status);
  status = avcodec_parameters_from_context(s.stream->codecpar, s.codec);
  if (status < 0) s.Fail("cannot set the stream's parameters", status);
  s.stream->time_base = s.codec->time_base;
  s.stream->avg_frame_rate = rate;
  status = avio_open(&s.format->pb, path.c_str(), AVIO_FLAG_WRITE);
  if (status < 0) ThrowInput("cannot open {} for writing: {}", path.string(), AvError(status));
  status = avformat_write_header(s.format, nullptr);
  if (status < 0) s.Fail("cannot write the MP4 header", status);
  s.header_written = true;
  s.convert = sws_getContext(width, height, AV_PIX_FMT_BGR24, width, height, AV_PIX_FMT_YUV420P,
                             SWS_BICUBIC, nullptr, nullptr, nullptr);
  if (s.convert == nullptr) s.Fail("cannot set up the BGR to YUV conversion", AVERROR(EINVAL));
  s.frame->format = AV_PIX_FMT_YUV420P;
  s.frame->width = width;
  s.frame->height = height;
  status = av_frame_get_buffer(s.frame, 0);
  if (status < 0) s.Fail("cannot allocate a frame", status);
}

H264Writer::~H264Writer() {
  if (state_ && state_->header_written && !state_->closed) {
    try {
      Close();
    } catch (const std::exception& e) {
      spdlog::warn("{}", e.what());
    }
  }
}

void H264Writer::Write(const cv::Mat& bgr) {
  State& s = *state_;
  if (s.closed) throw InternalError(fmt::format("{}: written after Close()", s.path.string()));
  if (bgr.type() != CV_8UC3 || bgr.cols != s.width || bgr.rows != s.height) {
    ThrowInput("{}: a {}x{} frame of type {} for a {}x{} BGR video", s.path.string(), bgr.cols,
               bgr.rows, bgr.type(), s.width, s.height);
  }
  // The encoder may still hold the previous frame's buffer: write into a fresh one if so.
  const int status = av_frame_make_writable(s.frame);
  if (status < 0) s.Fail("cannot get a writable frame", status);
  const std::uint8_t* source[1] = {bgr.data};
  const int source_step[1] = {static_cast<int>(bgr.step[0])};
  sws_scale(s.convert, source, source_step, 0, s.height, s.frame->data, s.frame->linesize);
  s.frame->pts = s.next_pts++;
  s.Encode(s.frame);
}

void H264Writer::Close() {
  State& s = *state_;
  if (s.closed) return;
  s.closed = true;
  s.Encode(nullptr);
  const int status = av_write_trailer(s.format);
  if (status < 0) s.Fail("cannot finish the MP4 file", status);
  avio_closep(&s.format->pb);
}

}  // namespace aviary
