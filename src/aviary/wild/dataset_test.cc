#include "aviary/wild/dataset.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"
#include "aviary/wild/test_dataset.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::ErrorOf;

TEST(WildDataset, IndexesTheMotionSequences) {
  testing::TempDir dir;
  const auto written = testing::WriteTinyWildDataset(dir.path());
  const WildDataset dataset = WildDataset::Open(dir.path());
  EXPECT_EQ(dataset.sequences().size(), 5u);
  ASSERT_EQ(dataset.motion_count(), 2u);
  EXPECT_EQ(dataset.motion(0).seq_id, 2);
  EXPECT_EQ(dataset.motion(1).seq_id, 4);
  EXPECT_EQ(dataset.motion(1).length(), 25);
  EXPECT_TRUE(dataset.motion(0).start_head.isApprox(written[1].start_head, 1e-12));
  EXPECT_TRUE(dataset.motion(1).end_head.isApprox(written[3].end_head, 1e-12));
  EXPECT_THAT(ErrorOf([&] { dataset.motion(2); }), HasSubstr("index 2 is out of range"));
  EXPECT_EQ(dataset.FindBird(bird_t(1))->name, "Blue+Teal");
  EXPECT_EQ(dataset.FindSequence(3)->kind, SequenceKind::kStationary);
  EXPECT_EQ(dataset.FindSequence(99), nullptr);
  EXPECT_EQ(dataset.songs().size(), 2u);
  EXPECT_EQ(dataset.rig().size(), 4u);
  EXPECT_DOUBLE_EQ(dataset.fps(), 40.0);
  ASSERT_TRUE(dataset.has_recording());
  EXPECT_EQ(dataset.recording().cameras().size(), 4u);
  EXPECT_TRUE(dataset.warnings().empty());
}

TEST(WildDataset, FramesRunFromThePreRollToTheEndFrame) {
  testing::TempDir dir;
  testing::WriteTinyWildDataset(dir.path());
  const WildDataset dataset = WildDataset::Open(dir.path());
  WildFrames frames = dataset.Frames(0, 4);  // seq 2: frames 10..19
  EXPECT_EQ(frames.first_frame().value(), 6);
  EXPECT_EQ(frames.preroll(), 4);
  EXPECT_EQ(frames.size(), 14);
  WildFrame frame;
  long expected = 6;
  while (frames.Next(frame)) {
    EXPECT_EQ(frame.frame.value(), expected);
    EXPECT_EQ(frame.preroll, expected < 10);
    ASSERT_EQ(frame.views.size(), 4u);
    for (int c = 0; c < 4; ++c) {
      const cv::Vec3b pixel = frame.views[c].at<cv::Vec3b>(20, 30);
      const cv::Scalar want = testing::CodedColour(c, expected);
      EXPECT_EQ(pixel[0], want[0]) << "camera " << c << " frame " << expected;
      EXPECT_EQ(pixel[1], want[1]) << "camera " << c << " frame " << expected;
    }
    ++expected;
  }
  EXPECT_EQ(expected, 20);

  // Seq 4 starts at frame 3: only 3 of 10 pre-roll frames exist.
  WildFrames clamped = dataset.Frames(1, 10);
  EXPECT_EQ(clamped.first_frame().value(), 0);
  EXPECT_EQ(clamped.preroll(), 3);
  EXPECT_EQ(clamped.requested_preroll(), 10);
  long count = 0;
  while (clamped.Next(frame)) ++count;
  EXPECT_EQ(count, 28);
  EXPECT_EQ(frame.frame.value(), 27);
  EXPECT_THROW(dataset.Frames(0, -1), InputError);
}

TEST(WildDataset, WithoutARecordingFramesAreAClearError) {
  testing::TempDir dir;
  testing::WriteTinyWildDataset(dir.path(), /*with_recording=*/false);
  const WildDataset dataset = WildDataset::Open(dir.path());
  EXPECT_FALSE(dataset.has_recording());
  EXPECT_EQ(dataset.motion_count(), 2u);
  EXPECT_THAT(ErrorOf([&] { dataset.Frames(0); }), HasSubstr("the dataset has no recording"));
  // A recording named in dataset.toml must exist.
  std::ofstream(dir / "dataset.toml", std::ios::app) << "recording = \"videos\"\n";
  EXPECT_THAT(ErrorOf([&] { WildDataset::Open(dir.path()); }), HasSubstr("videos"));
}

TEST(WildDataset, ErrorsAcrossFilesNameTheFileAndLine) {
  testing::TempDir dir;
  auto sequences = testing::WriteTinyWildDataset(dir.path());
  const fs::path csv = dir / "sequences.csv";
  auto open = [&] { WildDataset::Open(dir.path()); };

  sequences[2].bird = bird_t(7);  // line 4 (the header is line 1)
  WriteSequences(csv, sequences);
  EXPECT_THAT(ErrorOf(open), HasSubstr("sequences.csv:4: bird_id 7 is not in birds.csv"));
  sequences[2].bird = bird_t(0);
  sequences[1].end_frame = frame_t(30);
  WriteSequences(csv, sequences);
  EXPECT_THAT(ErrorOf(open), HasSubstr("sequences.csv:3: end_frame 30 is not before the "
                                       "recording's 30 frames"));
  sequences[1].end_frame = frame_t(19);
  sequences[4].segment = 2;
  WriteSequences(csv, sequences);
  EXPECT_THAT(ErrorOf(open), HasSubstr("sequences.csv:6: segment 2, but the dataset is segment 0"));
  sequences[4].segment = 0;
  WriteSequences(csv, sequences);
  EXPECT_NO_THROW(open());

  WriteFileAtomically(dir / "songs.csv", "bird_id,frame\n0,5\n# a comment\n3,8\n");
  EXPECT_THAT(ErrorOf(open), HasSubstr("songs.csv:4: bird_id 3 is not in birds.csv"));
  WriteFileAtomically(dir / "songs.csv", "bird_id,frame\n0,30\n");
  EXPECT_THAT(ErrorOf(open), HasSubstr("songs.csv:2: frame 30 is not before"));
  WriteFileAtomically(dir / "songs.csv", "bird_id,frame\n");
  EXPECT_NO_THROW(open());

  const std::string manifest = ReadTextFile(dir / "dataset.toml");
  WriteFileAtomically(dir / "dataset.toml", "format_version = 2\nfps = 40.0\nframes = 30\n");
  EXPECT_THAT(ErrorOf(open), HasSubstr("dataset.toml: format_version 2 is not supported"));
  WriteFileAtomically(dir / "dataset.toml", "format_version = 1\nframes = 30\n");
  EXPECT_THAT(ErrorOf(open), HasSubstr("dataset.toml: missing key 'fps'"));
  WriteFileAtomically(dir / "dataset.toml", "format_version = 1\nfps = 40.0\nframes = 30.5\n");
  EXPECT_THAT(ErrorOf(open), HasSubstr("dataset.toml: key 'frames' must be an integer"));
  WriteFileAtomically(dir / "dataset.toml", "format_version = 1\nfps = -4\nframes = 30\n");
  EXPECT_THAT(ErrorOf(open), HasSubstr("'fps' must be a positive number"));
  WriteFileAtomically(dir / "dataset.toml", "format_version = 1\nfps = [\n");
  EXPECT_THAT(ErrorOf(open), HasSubstr("dataset.toml:"));
  // More frames than the videos have.
  WriteFileAtomically(dir / "dataset.toml", "format_version = 1\nfps = 40.0\nframes = 31\n");
  EXPECT_THAT(ErrorOf(open), HasSubstr("the recording has 30 frames in common, fewer than the 31"));
  WriteFileAtomically(dir / "dataset.toml", manifest);
  EXPECT_NO_THROW(open());
  // A camera of the calibration without its video.
  fs::remove(dir / "recording" / "cam3.mkv");
  fs::remove(dir / "recording" / "cam3_ts.txt");
  EXPECT_THAT(ErrorOf(open), HasSubstr("no video for camera 'cam3'"));
  EXPECT_THAT(ErrorOf([&] { WildDataset::Open(dir / "nope"); }), HasSubstr("does not exist"));
}

}  // namespace
}  // namespace aviary
