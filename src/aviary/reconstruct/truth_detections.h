// "Perfect detections": the simulator's truth instance maps (truth/instances/<camera>.inst)
// turned into DetectionFrames, one mask per bird and view, capped like the detector's masks.
// For tests, and to score reconstruction apart from detection
// (`aviary reconstruct --truth-instances DIR`).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "aviary/detect/masks.h"
#include "aviary/io/instance_io.h"

namespace aviary {

struct TruthDetectionOptions {
  int min_pixels = 1;     // a bird with fewer visible pixels in a view gives no mask there
  int max_pixels = 2000;  // pixel cap per mask, as MotionDetectorOptions::max_pixels
};

class TruthDetections {
 public:
  // Opens `instances_dir/<name>.inst` for every camera (InputError naming a missing one).
  TruthDetections(const std::filesystem::path& instances_dir,
                  const std::vector<std::string>& cameras, const TruthDetectionOptions& options);
  const std::vector<DetectionCamera>& cameras() const { return cameras_; }
  // Frames 0, 1, ... up to the shortest instance file; masks in bird order.
  bool Read(DetectionFrame* frame);

 private:
  TruthDetectionOptions options_;
  std::vector<DetectionCamera> cameras_;
  std::vector<InstanceReader> readers_;
  long next_ = 0, frames_ = 0;
};

// The masks of one instance map (0 = none, k + 1 = bird k), in bird order.
std::vector<InstanceMask> MasksFromInstanceMap(const cv::Mat& ids, camera_t camera, frame_t frame,
                                               const TruthDetectionOptions& options);

// Writes every frame as detections.rle (atomically); returns the frame count.
long WriteTruthDetections(const std::filesystem::path& instances_dir,
                          const std::vector<std::string>& cameras,
                          const TruthDetectionOptions& options, const std::filesystem::path& out);

}  // namespace aviary
