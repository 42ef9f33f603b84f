// Tiny WILD datasets written by tests (wild and cli): a 4-camera 64x40 rig, short FFV1
// videos whose pixels encode the camera and frame, and hand-made annotations. The
// simulator makes real ones; these keep tests fast and their expected values known.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "aviary/geometry/rig.h"
#include "aviary/wild/dataset.h"

namespace aviary::testing {

// Colour (BGR) of every pixel of frame `frame` of camera `camera` in WriteCodedRecording's
// videos: blue 8 * (frame % 32) says the frame, green 20 * camera + 10 the camera; never
// saturated green, so that a drawn green marker stands out.
cv::Scalar CodedColour(int camera, long frame);

// Writes one FFV1 .mkv per camera of `rig` (its size), `frames` frames each, plus a
// timestamp file per camera at `fps`, into `dir` (created).
void WriteCodedRecording(const std::filesystem::path& dir, const Rig& rig, long frames, double fps);

// Writes dataset.toml, calibration.toml, birds.csv, sequences.csv and songs.csv into `dir`
// (created); no recording.
void WriteWildDatasetFiles(const std::filesystem::path& dir, const WildManifest& manifest,
                           const Rig& rig, const std::vector<WildBird>& birds,
                           const std::vector<WildSequence>& sequences,
                           const std::vector<WildSong>& songs);

// The tiny dataset: 4 top cameras of MakeBoxRig at 64x40, 30 frames at 40 Hz, 2 birds,
// sequences (file order) stationary 1 [0, 9] bird 0, motion 2 [10, 19] bird 0, stationary 3
// [20, 29] bird 0, motion 4 [3, 27] bird 1, stationary 5 [0, 2] bird 1; songs of bird 0 at
// frames 5 and 22. Every start and end head is seen by at least one camera. The recording
// is written unless `with_recording` is false. Returns the sequences as written.
std::vector<WildSequence> WriteTinyWildDataset(const std::filesystem::path& dir,
                                               bool with_recording = true);

// The rig of the tiny dataset.
Rig TinyWildRig();

}  // namespace aviary::testing
