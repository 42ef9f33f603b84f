#include "aviary/wild/test_dataset.h"

#include <fstream>
#include <opencv2/videoio.hpp>

#include "aviary/calib/calibration_io.h"
#include "aviary/geometry/synthetic_rig.h"
#include "aviary/util/error.h"

namespace aviary::testing {

namespace fs = std::filesystem;

cv::Scalar CodedColour(int camera, long frame) {
  return cv::Scalar(8.0 * static_cast<double>(frame % 32), 20.0 * camera + 10, 120);
}

void WriteCodedRecording(const fs::path& dir, const Rig& rig, long frames, double fps) {
  fs::create_directories(dir);
  for (std::size_t c = 0; c < rig.size(); ++c) {
    const Camera& camera = rig.cameras()[c];
    const fs::path video = dir / (camera.name() + ".mkv");
    cv::VideoWriter writer(video.string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('F', 'F', 'V', '1'), fps,
                           cv::Size(camera.width(), camera.height()), true);
    if (!writer.isOpened()) throw InternalError("cannot write test video " + video.string());
    std::ofstream timestamps(dir / (camera.name() + "_ts.txt"));
    for (long f = 0; f < frames; ++f) {
      writer.write(
          cv::Mat(camera.height(), camera.width(), CV_8UC3, CodedColour(static_cast<int>(c), f)));
      timestamps << f << " " << fmt::format("{:.6f}", static_cast<double>(f) / fps) << "\n";
    }
  }
}

void WriteWildDatasetFiles(const fs::path& dir, const WildManifest& manifest, const Rig& rig,
                           const std::vector<WildBird>& birds,
                           const std::vector<WildSequence>& sequences,
                           const std::vector<WildSong>& songs) {
  fs::create_directories(dir);
  WriteWildManifest(dir / "dataset.toml", manifest);
  WriteCalibration(rig, dir / manifest.calibration, CalibrationFormat::kAnipose);
  WriteBirds(dir / "birds.csv", birds);
  WriteSequences(dir / "sequences.csv", sequences);
  WriteSongs(dir / "songs.csv", songs);
}

Rig TinyWildRig() {
  BoxRigOptions options;
  options.width = 64;
  options.height = 40;
  options.bottom_cameras = false;
  return MakeBoxRig(options);
}

std::vector<WildSequence> WriteTinyWildDataset(const fs::path& dir, bool with_recording) {
  const Rig rig = TinyWildRig();
  WildManifest manifest;
  manifest.fps = 40;
  manifest.frames = 30;
  const std::vector<WildBird> birds = {{bird_t(0), "Pink+Yellow", Sex::kMale},
                                       {bird_t(1), "Blue+Teal", Sex::kFemale}};
  auto make = [](SequenceKind kind, long id, int bird, long start, long end,
                 Eigen::Vector3d start_head, Eigen::Vector3d end_head) {
    WildSequence s;
    s.kind = kind;
    s.seq_id = id;
    s.bird = bird_t(bird);
    s.start_frame = frame_t(start);
    s.end_frame = frame_t(end);
    s.start_head = start_head;
    s.start_tail = start_head + Eigen::Vector3d(-0.1, 0, -0.02);
    s.end_head = end_head;
    s.end_tail = end_head + Eigen::Vector3d(-0.1, 0, -0.02);
    return s;
  };
  using K = SequenceKind;
  const Eigen::Vector3d a(2.8, 1.2, 1.0), b(4.0, 1.0, 1.5), c(2.5, 1.5, 1.2), d(3.5, 0.8, 0.8);
  const std::vector<WildSequence> sequences = {
      make(K::kStationary, 1, 0, 0, 9, a, a),   make(K::kMotion, 2, 0, 10, 19, a, b),
      make(K::kStationary, 3, 0, 20, 29, b, b), make(K::kMotion, 4, 1, 3, 27, c, d),
      make(K::kStationary, 5, 1, 0, 2, c, c),
  };
  for (const auto& p : {a, b, c, d}) {
    if (rig.CamerasSeeing(p).empty()) throw InternalError("tiny WILD dataset: a point nobody sees");
  }
  WriteWildDatasetFiles(dir, manifest, rig, birds, sequences,
                        {{bird_t(0), frame_t(5)}, {bird_t(0), frame_t(22)}});
  if (with_recording) WriteCodedRecording(dir / "recording", rig, manifest.frames, manifest.fps);
  return sequences;
}

}  // namespace aviary::testing
