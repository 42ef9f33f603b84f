#include "aviary/detect/detection_eval.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "aviary/io/instance_io.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// A dataset of two frames and one 20x10 camera: bird 0 perched at x 0..4, bird 1 flying at
// x 10..14 (rows 0..4, 25 px each); detections find bird 0 at frame 0 and bird 1 at frame 1,
// plus one mask on the background at frame 1.
void WriteDataset(const fs::path& dir) {
  fs::create_directories(dir / "truth" / "instances");
  InstanceWriter writer(InstanceFilePath(dir / "truth" / "instances", "cam0"), 20, 10);
  cv::Mat ids = cv::Mat::zeros(10, 20, CV_8UC1);
  ids(cv::Rect(0, 0, 5, 5)).setTo(1);
  ids(cv::Rect(10, 0, 5, 5)).setTo(2);
  writer.Write(ids);
  writer.Write(ids);
  writer.Close();
  WriteFileAtomically(dir / "truth" / "trajectories.csv",
                      "frame,bird_id,state\n0,0,perched\n0,1,flying\n1,0,hopping\n1,1,flying\n");
}

InstanceMask Square(int x, long frame) {
  InstanceMask mask;
  mask.frame = frame_t(frame);
  for (int r = 0; r < 5; ++r) mask.runs.push_back({r, x, x + 5});
  return mask;
}

void WriteDetections(const fs::path& path, int width = 20) {
  DetectionsWriter writer(path, {{"cam0", width, 10}});
  writer.Write({frame_t(0), {{Square(0, 0)}}});
  InstanceMask background;
  background.frame = frame_t(1);
  background.runs = {{8, 0, 10}};
  writer.Write({frame_t(1), {{Square(10, 1), background}}});
  writer.Commit();
}

TEST(DetectionEval, ScoresADatasetFileByFile) {
  testing::TempDir dir;
  WriteDataset(dir / "d");
  WriteDetections(dir / "det.rle");
  const auto report = EvaluateDetectionsOnDataset(dir / "d", dir / "det.rle", {});
  EXPECT_EQ(report.frames, 2);
  ASSERT_EQ(report.cameras, std::vector<std::string>{"cam0"});
  const auto& e = report.evaluation;
  EXPECT_EQ(e.overall.truths, 4);
  EXPECT_DOUBLE_EQ(e.overall.recall(), 0.5);
  EXPECT_DOUBLE_EQ(e.overall.precision(), 2.0 / 3);
  EXPECT_DOUBLE_EQ(e.perched.recall(), 0.5);  // hopping counts as perched
  EXPECT_DOUBLE_EQ(e.flying.recall(), 0.5);
  EXPECT_DOUBLE_EQ(e.flying.precision(), 1);
  const auto json = nlohmann::json::parse(DetectionEvalJson(report, {}));
  EXPECT_DOUBLE_EQ(json["overall"]["recall"].get<double>(), 0.5);
  EXPECT_EQ(json["per_view"][0]["camera"], "cam0");
  const auto& misses = json["overall"]["misses"];
  long missed = 0;
  for (const char* why : {"unseen", "taken", "merged", "fragment", "oversized"}) {
    missed += misses[why].get<long>();
  }
  EXPECT_EQ(missed, 2);  // the two birds no mask matched
  EXPECT_THAT(DetectionEvalTable(report), HasSubstr("flying"));
  EXPECT_THAT(DetectionEvalTable(report), HasSubstr("oversized"));
  // Every bird is 25 pixels: all in the first size bin, which starts at --min-pixels.
  const auto& by_size = json["by_size"];
  ASSERT_EQ(by_size.size(), static_cast<std::size_t>(kSizeBins));
  EXPECT_EQ(by_size[0]["min_pixels"], 20);
  EXPECT_EQ(by_size[0]["max_pixels"], 49);
  EXPECT_EQ(by_size[0]["perched"]["truths"].get<long>() +
                by_size[0]["flying"]["truths"].get<long>(),
            4);
  EXPECT_DOUBLE_EQ(by_size[0]["flying"]["recall"].get<double>(), 0.5);
  EXPECT_TRUE(by_size[kSizeBins - 1]["max_pixels"].is_null());
  EXPECT_THAT(DetectionEvalTable(report), HasSubstr("perched 20-49 px"));
  EXPECT_THAT(DetectionEvalTable(report), Not(HasSubstr("1600+ px")));  // empty bins left out
  long bird_view_truths = 0;
  for (const auto& bird_view : json["per_bird_view"]) {
    EXPECT_EQ(bird_view["camera"], "cam0");
    bird_view_truths += bird_view["truths"].get<long>();
  }
  EXPECT_EQ(bird_view_truths, 4);
  EXPECT_THAT(DetectionEvalTable(report), Not(HasSubstr("bird-views with the most misses")));
  EXPECT_THAT(DetectionEvalTable(report, 1), HasSubstr("the 1 bird-views with the most misses"));
}

TEST(DetectionEval, JoinedShadowMasksAreScoredAsTheThreeDStageSeesThem) {
  // Bird 1 (flying, columns 10..14 of rows 0..4: 25 pixels) found at frame 1 as a motion
  // mask on columns 10..11 and a shadow mask on columns 13..14, a column apart: 10 pixels
  // each, IoU 0.4, neither matches. Merged, as the 3D stage merges them, they cover 20 of its
  // 25 pixels: IoU 0.8.
  testing::TempDir dir;
  WriteDataset(dir / "d");
  {
    DetectionsWriter writer(dir / "det.rle", {{"cam0", 20, 10}});
    writer.Write({frame_t(0), {{}}});
    InstanceMask left, right;
    left.frame = right.frame = frame_t(1);
    right.source = InstanceMask::kShadow;
    for (int r = 0; r < 5; ++r) {
      left.runs.push_back({r, 10, 12});
      right.runs.push_back({r, 13, 15});
    }
    writer.Write({frame_t(1), {{left, right}}});
    writer.Commit();
  }
  const auto apart = EvaluateDetectionsOnDataset(dir / "d", dir / "det.rle", {});
  EXPECT_EQ(apart.evaluation.flying.found, 0);
  EXPECT_EQ(apart.evaluation.flying.masks, 2);
  DetectionEvalOptions joined;
  joined.join_shadows = true;
  const auto report = EvaluateDetectionsOnDataset(dir / "d", dir / "det.rle", joined);
  EXPECT_EQ(report.evaluation.flying.found, 1);
  EXPECT_EQ(report.evaluation.flying.masks, 1);
  EXPECT_DOUBLE_EQ(report.evaluation.flying.precision(), 1);
  EXPECT_THAT(DetectionEvalTable(report), HasSubstr("shadow masks merged"));
  EXPECT_EQ(nlohmann::json::parse(DetectionEvalJson(report, joined))["join_shadows"], true);
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DetectionEval, MismatchedInputsNameTheFile) {
  testing::TempDir dir;
  WriteDataset(dir / "d");
  WriteDetections(dir / "wide.rle", 30);
  EXPECT_THAT(ErrorOf([&] { EvaluateDetectionsOnDataset(dir / "d", dir / "wide.rle", {}); }),
              HasSubstr("20x10 instance maps, but"));
  DetectionsWriter other(dir / "other.rle", {{"cam9", 20, 10}});
  other.Commit();
  EXPECT_THAT(ErrorOf([&] { EvaluateDetectionsOnDataset(dir / "d", dir / "other.rle", {}); }),
              HasSubstr("camera cam9 of"));
  DetectionsWriter late(dir / "late.rle", {{"cam0", 20, 10}});
  late.Write({frame_t(5), {{}}});
  late.Commit();
  EXPECT_THAT(ErrorOf([&] { EvaluateDetectionsOnDataset(dir / "d", dir / "late.rle", {}); }),
              HasSubstr("frame 5 is beyond the 2 frames"));
  const fs::path trajectories = dir / "d" / "truth" / "trajectories.csv";
  WriteFileAtomically(trajectories, "frame,bird_id,state\n0,0,sleeping\n");
  WriteDetections(dir / "det.rle");
  EXPECT_THAT(ErrorOf([&] { EvaluateDetectionsOnDataset(dir / "d", dir / "det.rle", {}); }),
              HasSubstr("trajectories.csv:2: unknown state 'sleeping'"));
  WriteFileAtomically(trajectories, "frame,bird_id,state\n0,0,perched\n");
  EXPECT_THAT(ErrorOf([&] { EvaluateDetectionsOnDataset(dir / "d", dir / "det.rle", {}); }),
              HasSubstr("no row for bird 1 at frame 0"));
}

}  // namespace
}  // namespace aviary
