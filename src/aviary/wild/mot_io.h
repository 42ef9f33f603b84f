// MOTChallenge text files (docs/formats.md, "MOTChallenge tracks"): the interchange format for
// frame-level tracking ground truth and results, read by `aviary eval mot` and written by the
// tracker. One row per object per frame: frame,id,bb_left,bb_top,bb_width,bb_height,conf,x,y,z.
// mot2d uses the box (pixels), mot3d the world point x,y,z (metres).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "aviary/util/ids.h"

namespace aviary {

enum class MotFormat { kMot2d, kMot3d };
const char* ToString(MotFormat format);  // "mot2d" | "mot3d"
// "mot2d" | "mot3d"; anything else is an InputError listing the choices.
MotFormat ParseMotFormat(std::string_view name);

// Ground truth and predictions differ in one rule: in mot2d ground truth, column 7 is
// MOTChallenge's "consider" flag and a row with 0 there is left out (a distractor or an
// ignored region), as the MOTChallenge devkit and TrackEval do. In predictions column 7 is a
// confidence score and every row counts.
enum class MotRole { kGroundTruth, kPrediction };

struct MotBox {
  double left = 0, top = 0, width = 0, height = 0;  // pixels; width, height > 0
};

struct MotDetection {
  frame_t frame;
  track_t id;  // the trajectory (ground-truth object or hypothesis)
  MotBox box;  // mot2d: the box; mot3d: unused (written as -1)
  Eigen::Vector3d position_in_world = Eigen::Vector3d::Constant(-1);  // mot3d: metres
  double conf = -1;  // as in the file; -1 where not given
};

struct MotSequence {
  MotFormat format = MotFormat::kMot3d;
  std::string source;  // the file name, for messages and reports
  // Sorted by (frame, id); each (frame, id) pair at most once.
  std::vector<MotDetection> detections;
  long ignored_rows = 0;  // mot2d ground-truth rows with conf == 0, left out
};

// Reads a MOTChallenge file. Fields are separated by commas (spaces around them are allowed),
// blank lines are skipped, there is no header. mot2d rows have 6 to 10 fields (MOT16/17
// ground truth has 9: ..., conf, class, visibility), mot3d rows exactly 10. Frame and id are
// integers (3 or 3.0), frame >= 0, id >= 0; every field present is a finite number; mot2d
// boxes have width and height > 0. Any violation, or a (frame, id) pair given twice, is an
// InputError naming file, line and field. An empty file is an empty sequence.
MotSequence ReadMotFile(const std::filesystem::path& path, MotFormat format, MotRole role);
// Parses `text` as if read from a file named `source` (tests, in-memory data).
MotSequence ParseMotText(std::string_view text, std::string source, MotFormat format, MotRole role);

// Writes MOT3D rows "frame,id,-1,-1,-1,-1,conf,x,y,z" sorted by (frame, id), atomically.
// The detections must have finite positions and unique (frame, id) pairs (InternalError
// otherwise: they come from our own tracker).
void WriteMot3d(const std::filesystem::path& path, std::vector<MotDetection> detections);
// One MOT3D row, "frame,id,-1,-1,-1,-1,conf,x,y,z\n" (for writers that stream rows).
std::string Mot3dRow(const MotDetection& detection);

}  // namespace aviary
