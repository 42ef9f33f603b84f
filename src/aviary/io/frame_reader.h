// Synchronized multi-view frames from a Recording: the frame source of every image stage.
// Frames stream from the videos one at a time (no whole-video buffers); cameras are
// synchronized by frame index, and when every camera has a timestamp file the reader checks
// at open that this is right (see MultiViewReader).
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "aviary/io/recording.h"
#include "aviary/util/ids.h"

namespace aviary {

// Reads frame k of every camera together. Example:
//   MultiViewReader reader(recording, {"cam0", "cam1"});
//   reader.Seek(frame_t(100));
//   std::vector<cv::Mat> views;
//   frame_t frame;
//   while (reader.Read(views, &frame)) { ... views[i] is camera i's BGR image ... }
//
// Synchronization is by frame index: frame k of one camera was taken with frame k of every
// other. When every camera has timestamps, the constructor checks that the cameras'
// timestamps of each frame index agree with the first camera's within half a frame period
// (1 / recording.fps(), or the first camera's median timestamp step when the rate is
// unknown); a recording with a dropped or duplicated frame fails there, with an InputError
// naming the camera, the frame and both times, instead of yielding views taken at different
// moments. Cameras without timestamps are taken on trust.
//
// Seeking: intra-only codecs (FFV1, the simulator's; MJPEG; raw and lossless image codecs)
// are seeked with CAP_PROP_POS_FRAMES, which is exact for them because every frame decodes
// on its own; the position the decoder reports afterwards is verified. Other codecs (H.264,
// MPEG-4 part 2, ...) are decoded forward from the start (or from the current position when
// the target is ahead), because FFmpeg's seek lands on a key frame found by timestamp,
// which is inexact with B-frames or irregular timestamps. That is slow for far seeks in long
// H.264 videos; convert such recordings to FFV1 (`ffmpeg -i in.mp4 -c:v ffv1 out.mkv`).
class MultiViewReader {
 public:
  // Opens the videos of `cameras` (names in the recording; frames come back in this order),
  // or of every camera of the recording in its order when `cameras` is empty. Throws
  // InputError for an unknown camera name, a video that cannot be opened, or timestamps
  // that disagree (above). The reader starts at frame 0.
  explicit MultiViewReader(const Recording& recording, std::vector<std::string> cameras = {});
  ~MultiViewReader();
  MultiViewReader(MultiViewReader&&) noexcept;
  MultiViewReader& operator=(MultiViewReader&&) noexcept;

  const std::vector<std::string>& camera_names() const { return names_; }
  std::size_t camera_count() const { return names_.size(); }
  // Frames every camera has: valid indices are 0 .. frame_count() - 1.
  long frame_count() const { return frame_count_; }
  // The index the next Read() returns.
  frame_t next_frame() const { return next_; }

  // Positions the reader so that the next Read() returns `frame`. InputError when `frame`
  // is outside 0 .. frame_count() (frame_count() itself is allowed: the end).
  void Seek(frame_t frame);

  // Reads the next frame of every camera into `frames` (resized to camera_count(); each a
  // BGR CV_8UC3 image of its camera's size) and its index into `*frame` when given. Returns
  // false at the end (next_frame() == frame_count()). A video that ends early or yields an
  // image of the wrong size is an InputError naming the camera and frame. The images'
  // buffers are reused by the next Read() when their size allows: clone() one to keep it.
  bool Read(std::vector<cv::Mat>& frames, frame_t* frame = nullptr);

 private:
  struct View;
  std::vector<std::string> names_;
  std::vector<std::unique_ptr<View>> views_;
  long frame_count_ = 0;
  frame_t next_{0};
};

// Checks the timestamps of `recording`'s cameras against each other (see MultiViewReader);
// does nothing unless every camera has timestamps. Exposed for `recording info` and tests.
void CheckTimestampsAgree(const Recording& recording);

}  // namespace aviary
