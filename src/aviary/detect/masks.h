// Instance masks (one detected bird in one view and frame) and their file, `detections.rle`:
// a line-oriented text file of run-length masks (layout in docs/formats.md, "Detections").
// Text was chosen over binary because the masks are small (a bird is a few hundred pixels, a
// few dozen runs), so the file stays compact enough, and a text file can be inspected, diffed
// and its errors reported by line. Frames are written and read one at a time: memory does not
// grow with the recording's length.
#pragma once

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "aviary/util/atomic_file.h"
#include "aviary/util/ids.h"

namespace aviary {

// Pixels [col_begin, col_end) of one image row.
struct MaskRun {
  int row = 0;
  int col_begin = 0;
  int col_end = 0;  // exclusive
  bool operator==(const MaskRun&) const = default;
};

struct InstanceMask {
  // kShadow: pixels background subtraction took for a shadow (MotionDetectorOptions::
  // shadow_masks): a shadow, or a camouflaged bird. kHeld: a motion mask of a bird that
  // landed, held while its pixels stay the same (held_masks.h).
  enum Source { kMotion, kCnn, kShadow, kHeld };
  camera_t camera;  // index of the view in the file's camera list
  frame_t frame;
  Source source = kMotion;
  float score = 1;  // confidence in [0, 1]; 1 for background subtraction
  // Grid spacing of a subsampled mask (DESIGN §4 detect: the pixel cap): every kept pixel
  // stands for the step x step block whose top-left corner it is. 1 = every pixel kept.
  int step = 1;
  std::vector<MaskRun> runs;  // sorted by (row, col_begin), not overlapping, not empty

  int area() const;        // pixels kept (runs' lengths summed)
  cv::Rect bbox() const;   // of the kept pixels; empty for an empty mask
  // The same with every kept pixel of a subsampled mask as its step x step block (not
  // clipped to any image): area() * step², and bbox() grown by step - 1 right and down.
  long expanded_area() const { return static_cast<long>(area()) * step * step; }
  cv::Rect expanded_bbox() const;
  bool operator==(const InstanceMask&) const = default;
};

const char* ToString(InstanceMask::Source source);
// Every source, in enum order (their names: ToString).
inline constexpr InstanceMask::Source kMaskSources[] = {InstanceMask::kMotion, InstanceMask::kCnn,
                                                        InstanceMask::kShadow, InstanceMask::kHeld};
// The source named `name` (ToString's), or nullopt.
std::optional<InstanceMask::Source> ParseMaskSource(std::string_view name);

// How elongated a mask is: sqrt(largest / smallest eigenvalue) of the covariance of its pixels'
// positions, each pixel (or step x step block of a subsampled mask) a uniform square, so a
// disc gives 1, a filled w x h rectangle max(w, h) / min(w, h), a one-pixel line its length
// (the square's own variance, 1/12, keeps it finite). 1 for an empty mask.
double MaskElongation(const InstanceMask& mask);

// Sets to 1 the pixels of the CV_8UC1 `canvas` that `mask` covers (each kept pixel of a
// subsampled mask as its step x step block), `origin` being the image coordinates of the
// canvas's top-left pixel; what falls outside the canvas is clipped.
void PaintMask(const InstanceMask& mask, cv::Point origin, cv::Mat* canvas);

// Appends the runs of the non-zero pixels of CV_8UC1 `binary`, shifted by `offset`, to
// `runs` (row-major, so sorted when `runs` ends above offset.y). Empty stretches are skipped
// eight bytes at a time: the detector's masks cover a few percent of a frame.
void AppendRuns(const cv::Mat& binary, cv::Point offset, std::vector<MaskRun>* runs);

// The mean absolute difference (grey levels, the three channels averaged) between the BGR
// images `now` and `then` over the mask's kept pixels; `then` may be a crop of the image whose
// top-left pixel is at `origin` in image coordinates. Pixels outside either image are skipped;
// 0 when none is left. The stale-mask tests of reused CNN masks and of held masks.
double MeanChangeUnder(const InstanceMask& mask, const cv::Mat& now, const cv::Mat& then,
                       cv::Point origin = {0, 0});

// One view's masks: every shadow mask (source kShadow) that comes within `gap` pixels
// (chessboard distance, blocks of subsampled masks included) of a motion mask is merged into
// it, transitively (a shadow touching two motion masks joins the three), so that a bird and
// the part of it, or of its shadow, that MOG2 labelled shadow are one mask again, as they are
// without shadow detection. A merged mask keeps the first motion member's place and fields,
// on the grid of its coarsest member (the others are subsampled onto it, as CapMaskPixels
// would). Shadow masks that touch no motion mask and every other mask are left as they are.
// Returns the number of shadow masks merged.
int JoinShadowMasks(std::vector<InstanceMask>* masks, int gap);
// The gap the 3D stage joins with: the detector's 3x3 opening of the shadow pixels leaves up
// to 2 pixels between a shadow mask and the motion mask it belongs to (docs/detect.md).
inline constexpr int kShadowJoinGap = 2;

struct DetectionCamera {
  std::string name;  // no white space
  int width = 0;
  int height = 0;
  bool operator==(const DetectionCamera&) const = default;
};

// The masks of every view at one frame.
struct DetectionFrame {
  frame_t frame;
  std::vector<std::vector<InstanceMask>> views;  // one list per camera, in the file's order
};

// Writes detections.rle through AtomicFile: the file appears only after Commit().
class DetectionsWriter {
 public:
  // InputError when a camera name is empty or holds white space, or a size is not positive.
  DetectionsWriter(const std::filesystem::path& path, std::vector<DetectionCamera> cameras);
  // Appends one frame. Frames must be strictly increasing; every mask must belong to its
  // view, have sorted non-empty runs inside its camera's image and a score in [0, 1]
  // (AVIARY_CHECK: a detector producing anything else is a bug).
  void Write(const DetectionFrame& frame);
  // Writes the trailer (frame count) and renames the file into place.
  void Commit();
  long frames() const { return frames_; }

 private:
  std::vector<DetectionCamera> cameras_;
  AtomicFile file_;
  long frames_ = 0;
  long long last_frame_ = -1;
};

// Streams a detections.rle file. Every error (bad header, a malformed or out-of-image mask,
// frames out of order, a missing trailer = a truncated file) is an InputError naming the file,
// the line and the frame.
class DetectionsReader {
 public:
  explicit DetectionsReader(const std::filesystem::path& path);
  const std::vector<DetectionCamera>& cameras() const { return cameras_; }
  const std::filesystem::path& path() const { return path_; }
  // The next frame; false after the last (once the trailer was read and checked).
  bool Read(DetectionFrame* frame);

 private:
  bool NextLine();  // false at the end of the file
  [[noreturn]] void Fail(const std::string& what) const;

  std::filesystem::path path_;
  std::ifstream in_;
  std::string line_;
  long line_number_ = 0;
  bool pending_ = false;  // line_ holds a line not yet consumed
  bool done_ = false;
  long frames_ = 0;
  long long current_frame_ = -1;
  std::vector<DetectionCamera> cameras_;
};

// Reads a whole file (tests, small files).
std::vector<DetectionFrame> ReadDetections(const std::filesystem::path& path,
                                           std::vector<DetectionCamera>* cameras = nullptr);

}  // namespace aviary
