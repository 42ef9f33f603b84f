// A "CNN" that replays masks recorded by an earlier run (`aviary detect --cnn-in FILE`, the file
// written by `--cnn-out`): background subtraction, fusion and the shape filter can then be
// re-tuned over a whole recording without paying for the network again (on a CPU it is 95%
// of detection's time, docs/detect.md "Cost").
#pragma once

#include <filesystem>
#include <vector>

#include "aviary/detect/masks.h"
#include "aviary/detect/segmenter.h"

namespace aviary {

// One segmenter per view, all reading the same file through one shared, locked reader, so the
// file is parsed once. Segment(bgr, view, frame) returns the file's `cnn` masks of that frame
// and view (motion masks in the file are ignored), those scored below `min_score` dropped,
// each dense and as recorded. Frames must be asked for in increasing order (the detector's
// order). InputError naming the file when its cameras differ from `cameras` (names, sizes,
// order), when it has no line for an asked frame, or when a frame is asked for before one
// already read; the reader's own errors for a malformed file.
SegmenterFactory RecordedSegmenters(const std::filesystem::path& path,
                                    const std::vector<DetectionCamera>& cameras,
                                    double min_score = 0);

}  // namespace aviary
