// The WILD visualizer: a video of one motion sequence with every view tiled in a grid and
// the target's start (green) and end (red) head points reprojected into each view that
// sees them, so that a person can follow the bird from where it took off to where it
// landed (the paper's Figure of the dataset, panel e).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "aviary/wild/dataset.h"

namespace aviary {

struct WildShowOptions {
  // Motion sequence index (0-based, dataset order; `wild info` counts them).
  long sequence_index = 0;
  std::filesystem::path out;  // .mp4 (or another extension the FFmpeg writer knows)
  long preroll = 0;           // frames before the start to include
  double scale = 0.5;         // each view's size in the grid relative to the video
  // Check(): InputError naming the option.
  void Check() const;
};

struct WildShowResult {
  long frames = 0;            // frames written
  long preroll = 0;           // pre-roll frames actually available and written
  int width = 0, height = 0;  // of the output video
  std::string codec;          // "avc1" (H.264) or "mp4v" (when this OpenCV cannot write H.264)
  std::vector<std::string> views_seeing_start, views_seeing_end;  // camera names
};

// Layout: views in a grid of ceil(sqrt(n)) columns, camera k at row k / columns, column
// k % columns; each view resized to round(scale * its size) at the top left of a cell as
// large as the largest resized view;
// a 24-pixel text banner (sequence, frame) on top; width and height then rounded up to
// even numbers (H.264 needs them). Writes to a temporary file beside `out` and renames it
// when complete.
WildShowResult ShowWildSequence(const WildDataset& dataset, const WildShowOptions& options);

// Where pixel `pixel` of a view lands in a cell scaled by `scale` (pixel centres map to
// pixel centres: (u + 0.5) s - 0.5).
Eigen::Vector2d ScalePixel(const Eigen::Vector2d& pixel, double scale);

inline constexpr int kWildShowBannerHeight = 24;

}  // namespace aviary
