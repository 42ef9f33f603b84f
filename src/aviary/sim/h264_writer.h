// H.264 video files (.mp4, libx264) written through FFmpeg's libraries so that the same frames
// always give the same bytes.
//
// Why not OpenCV's VideoWriter: its files for the same rendered frames differed from run to
// run (2 to 4 of a render's 8 views, docs/sim.md), and so did every simulated figure, the
// demo's trained model included. The cause is libx264's MB-tree rate control, which reads
// memory it never wrote: encoding the same frames with glibc's malloc filling fresh memory with
// 0, 165, 77 or 3 gave four different files (what fresh memory holds in a render depends on
// what ran before on that thread), and with MB-tree off one file. OpenCV 4.6 offers no way to
// set encoder options (OPENCV_FFMPEG_WRITER_OPTIONS does not reach the codec: measured,
// `crf;40` left the file unchanged). Otherwise the settings are OpenCV's: libx264's defaults
// (preset medium, CRF 23, B-frames, its GOP), YUV 4:2:0 from BGR by swscale's bicubic
// conversion; one encoder thread (a render already encodes its views in parallel).
#pragma once

#include <filesystem>
#include <memory>

#include <opencv2/core/mat.hpp>

namespace aviary {

class H264Writer {
 public:
  // Opens `path` for writing frames of `width` x `height` (both even: 4:2:0 halves them) at
  // `fps`. InputError when the sizes or fps are invalid, libx264 is missing ("not available")
  // or the file cannot be created.
  H264Writer(const std::filesystem::path& path, int width, int height, double fps);
  ~H264Writer();  // closes the file if Close() was not called (errors then only logged)
  H264Writer(const H264Writer&) = delete;
  H264Writer& operator=(const H264Writer&) = delete;

  // One BGR frame (CV_8UC3, the opened size). InputError on a wrong type or size.
  void Write(const cv::Mat& bgr);
  // Flushes the encoder and writes the file's index. Throws on an encoder or write failure.
  void Close();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace aviary
