// The WILD ("Where'd It LanD") dataset: one recording of the aviary with its calibration and
// the annotations made on it (stationary and motion sequences of every bird, songs). The
// loader is what trackers, the evaluator, the visualizer and the statistics read: motion
// sequences by index (the WILD task), their start and end points, and their frames.
// Layout of the directory: docs/formats.md, "WILD dataset".
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "aviary/geometry/rig.h"
#include "aviary/io/frame_reader.h"
#include "aviary/io/recording.h"
#include "aviary/wild/dataset_files.h"

namespace aviary {

// dataset.toml.
struct WildManifest {
  int format_version = 1;
  double fps = 40.0;  // frames per second of the recording
  long frames = 0;    // frames in the recording; every annotated frame is below it
  int segment = 0;    // the recording segment; every sequence must be of it
  std::filesystem::path calibration = "calibration.toml";  // relative to the dataset
  std::filesystem::path recording = "recording";           // relative to the dataset
  // Whether dataset.toml names the recording: then it must exist; the default directory
  // may be absent (a dataset made without rendering).
  bool recording_named = false;
};

// Reads and checks dataset.toml (InputError naming the file and key).
WildManifest ReadWildManifest(const std::filesystem::path& path);
// Writes dataset.toml atomically (the simulator and tests).
void WriteWildManifest(const std::filesystem::path& path, const WildManifest& manifest);

// One synchronized multi-view frame of a sequence.
struct WildFrame {
  frame_t frame;               // index in the recording
  bool preroll = false;        // before the sequence's start_frame
  std::vector<cv::Mat> views;  // one BGR image per camera, in the rig's camera order
};

// The frames of one sequence, streamed: from start_frame - preroll (pre-roll clamped at
// frame 0) to end_frame inclusive.
class WildFrames {
 public:
  WildFrames(MultiViewReader reader, frame_t first, frame_t start, frame_t last,
             long requested_preroll);

  frame_t first_frame() const { return first_; }  // first frame Next() yields
  frame_t start_frame() const { return start_; }  // the sequence's first frame
  frame_t last_frame() const { return last_; }    // the sequence's end_frame
  // Pre-roll frames actually available (fewer than asked when the sequence starts near
  // frame 0), and how many were asked for.
  long preroll() const { return start_.value() - first_.value(); }
  long requested_preroll() const { return requested_preroll_; }
  long size() const { return last_.value() - first_.value() + 1; }  // frames Next() yields

  // The next frame into `frame` (its views' buffers are reused: clone to keep); false after
  // last_frame().
  bool Next(WildFrame& frame);

 private:
  MultiViewReader reader_;
  frame_t first_, start_, last_;
  long requested_preroll_ = 0;
};

class WildDataset {
 public:
  // Reads dataset.toml, the calibration, sequences.csv, birds.csv and songs.csv of `dir`,
  // and the recording when present (its videos are probed, not decoded). Checks across
  // files, with InputErrors naming the file and line: every bird of sequences.csv and
  // songs.csv is in birds.csv; every sequence is of the manifest's segment and ends before
  // `frames`; every song is before `frames`. With a recording: it has at least `frames`
  // frames and a video of the calibrated size for every camera of the calibration
  // (CheckRecordingAgainstRig; its warnings are logged and kept in warnings()).
  static WildDataset Open(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const WildManifest& manifest() const { return manifest_; }
  double fps() const { return manifest_.fps; }
  long frames() const { return manifest_.frames; }
  const Rig& rig() const { return rig_; }

  // Every sequence, in file order.
  const std::vector<WildSequence>& sequences() const { return sequences_; }
  const std::vector<WildBird>& birds() const { return birds_; }
  const std::vector<WildSong>& songs() const { return songs_; }
  const WildSequence* FindSequence(long seq_id) const;
  const WildBird* FindBird(bird_t id) const;

  // The motion sequences (the WILD task), indexed 0 .. motion_count() - 1 in file order.
  std::size_t motion_count() const { return motion_.size(); }
  // InputError naming the index and the valid range when out of range.
  const WildSequence& motion(std::size_t index) const;

  bool has_recording() const { return recording_.has_value(); }
  // InputError when the dataset has no recording (made with --no-render).
  const Recording& recording() const;

  // Frames of motion sequence `index` with up to `preroll` frames before its start (for a
  // background model to settle). InputError without a recording or for a bad index.
  WildFrames Frames(std::size_t index, long preroll = 0) const;
  // The same for any sequence (stationary ones included).
  WildFrames SequenceFrames(const WildSequence& sequence, long preroll = 0) const;

  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::filesystem::path dir_;
  WildManifest manifest_;
  Rig rig_;
  std::vector<WildSequence> sequences_;
  std::vector<std::size_t> motion_;  // indices into sequences_
  std::vector<WildBird> birds_;
  std::vector<WildSong> songs_;
  std::optional<Recording> recording_;
  std::vector<std::string> warnings_;
};

}  // namespace aviary
