#include "aviary/wild/evaluate.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"
#include "aviary/wild/test_dataset.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::ErrorOf;

// Motion sequences of lengths at and beside the bin edges (two per bin), a stationary one,
// end heads on a grid of exactly representable coordinates; no recording.
WildDataset MakeBinnedDataset(const testing::TempDir& dir) {
  const std::vector<long> lengths = {50, 100, 101, 300, 301, 400};
  std::vector<WildSequence> sequences;
  long start = 0;
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    WildSequence s;
    s.kind = SequenceKind::kMotion;
    s.seq_id = 10 + static_cast<long>(i);
    s.bird = bird_t(static_cast<long>(i % 2));
    s.start_frame = frame_t(start);
    s.end_frame = frame_t(start + lengths[i] - 1);
    s.start_head = {1.0, 1.0, 1.0};
    s.end_head = {1.0 + 0.5 * static_cast<double>(i), 1.25, 2.0};
    sequences.push_back(s);
    start += lengths[i];
  }
  WildSequence perched = sequences.front();
  perched.kind = SequenceKind::kStationary;
  perched.seq_id = 99;
  sequences.push_back(perched);
  WildManifest manifest;
  manifest.frames = start;
  testing::WriteWildDatasetFiles(
      dir.path(), manifest, testing::TinyWildRig(),
      {{bird_t(0), "Red+Green", Sex::kMale}, {bird_t(1), "Teal+Pink", Sex::kFemale}}, sequences,
      {});
  return WildDataset::Open(dir.path());
}

std::vector<WildPrediction> TruePredictions(const WildDataset& dataset) {
  std::vector<WildPrediction> predictions;
  for (std::size_t i = 0; i < dataset.motion_count(); ++i) {
    predictions.push_back({dataset.motion(i).seq_id, dataset.motion(i).end_head, ""});
  }
  return predictions;
}

void ExpectRow(const WildAccuracy& row, long count, const std::array<double, 4>& ac) {
  EXPECT_EQ(row.count, count) << row.name;
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_DOUBLE_EQ(row.Accuracy(i), ac[i]) << row.name << " " << i;
}

TEST(WildEval, LengthBinsSplitAt100And300) {
  EXPECT_EQ(WildLengthBin(1), 0);
  EXPECT_EQ(WildLengthBin(100), 0);
  EXPECT_EQ(WildLengthBin(101), 1);
  EXPECT_EQ(WildLengthBin(300), 1);
  EXPECT_EQ(WildLengthBin(301), 2);
}

TEST(WildEval, TrueEndPointsScoreOneEverywhere) {
  testing::TempDir dir;
  const WildDataset dataset = MakeBinnedDataset(dir);
  const WildEvalResult result = EvaluateWild(dataset, TruePredictions(dataset));
  ASSERT_EQ(result.bins.size(), 3u);
  for (const auto& bin : result.bins) ExpectRow(bin, 2, {1, 1, 1, 1});
  ExpectRow(result.overall, 6, {1, 1, 1, 1});
  EXPECT_EQ(result.missing, 0);
}

// Every prediction 0.2 m from the truth in a random direction (seed 11): outside 0.1 m,
// inside 0.3 m; distances within 1e-12 m of 0.2.
TEST(WildEval, PredictionsTwentyCentimetresOffScoreZeroAtTenAndOneFromThirty) {
  testing::TempDir dir;
  const WildDataset dataset = MakeBinnedDataset(dir);
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  auto predictions = TruePredictions(dataset);
  for (auto& p : predictions) {
    const Eigen::Vector3d direction =
        Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    p.head += 0.2 * direction;
  }
  const WildEvalResult result = EvaluateWild(dataset, predictions);
  for (const auto& bin : result.bins) ExpectRow(bin, 2, {0, 1, 1, 1});
  ExpectRow(result.overall, 6, {0, 1, 1, 1});
  for (const auto& s : result.sequences) EXPECT_NEAR(s.distance, 0.2, 1e-12);
}

// A distance of exactly d counts as within d (the rule is <=).
TEST(WildEval, ADistanceOfExactlyTheThresholdIsWithin) {
  testing::TempDir dir;
  const WildDataset dataset = MakeBinnedDataset(dir);
  auto predictions = TruePredictions(dataset);
  for (auto& p : predictions) p.head.x() += 0.5;  // exact in binary: coordinates are k / 4
  const WildEvalResult result = EvaluateWild(dataset, predictions);
  for (const auto& s : result.sequences) ASSERT_EQ(s.distance, 0.5);
  ExpectRow(result.overall, 6, {0, 0, 1, 1});
}

TEST(WildEval, MissingPredictionsAreCountedAsFailures) {
  testing::TempDir dir;
  const WildDataset dataset = MakeBinnedDataset(dir);
  auto predictions = TruePredictions(dataset);
  predictions.erase(predictions.begin() + 4);  // seq 14 (301 frames)
  predictions.erase(predictions.begin() + 1);  // seq 11 (100 frames)
  const WildEvalResult result = EvaluateWild(dataset, predictions);
  EXPECT_EQ(result.missing, 2);
  EXPECT_EQ(result.missing_ids, (std::vector<long>{11, 14}));
  ExpectRow(result.bins[0], 2, {0.5, 0.5, 0.5, 0.5});
  ExpectRow(result.bins[1], 2, {1, 1, 1, 1});
  ExpectRow(result.bins[2], 2, {0.5, 0.5, 0.5, 0.5});
  ExpectRow(result.overall, 6, {4.0 / 6, 4.0 / 6, 4.0 / 6, 4.0 / 6});
  EXPECT_EQ(result.bins[0].missing, 1);

  const nlohmann::json j = WildEvalToJson(result);
  EXPECT_EQ(j["missing"], 2);
  ASSERT_EQ(j["bins"].size(), 3u);
  EXPECT_EQ(j["bins"][2]["name"], ">300");
  EXPECT_EQ(j["bins"][2]["count"], 2);
  EXPECT_DOUBLE_EQ(j["bins"][2]["AC0.3"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["overall"]["AC1.0"].get<double>(), 4.0 / 6);
  const std::string table = FormatWildTable(result);
  EXPECT_THAT(table, HasSubstr("Length      Count  AC0.1  AC0.3  AC0.5  AC1.0"));
  EXPECT_THAT(table, HasSubstr("<=100           2   0.50   0.50   0.50   0.50"));
  EXPECT_THAT(table, HasSubstr("all             6   0.67   0.67   0.67   0.67"));
}

TEST(WildEval, AnEmptyBinHasNoAccuracy) {
  testing::TempDir dir;
  testing::WriteTinyWildDataset(dir.path(), false);  // two short motion sequences
  const WildDataset dataset = WildDataset::Open(dir.path());
  const WildEvalResult result = EvaluateWild(dataset, {});
  EXPECT_EQ(result.bins[1].count, 0);
  EXPECT_TRUE(std::isnan(result.bins[1].Accuracy(0)));
  EXPECT_TRUE(WildEvalToJson(result)["bins"][1]["AC0.1"].is_null());
  EXPECT_THAT(FormatWildTable(result), HasSubstr("101-300         0      -      -      -      -"));
  ExpectRow(result.overall, 2, {0, 0, 0, 0});
}

TEST(WildEval, BadPredictionsNameTheLine) {
  testing::TempDir dir;
  const WildDataset dataset = MakeBinnedDataset(dir);
  const fs::path pred = dir / "pred.csv";
  auto eval = [&] { EvaluateWild(dataset, ReadWildPredictions(pred)); };

  WriteFileAtomically(pred, "seq_id,x,y,z\n10,1,1.25,2\n11,1.5,abc,2\n");
  EXPECT_THAT(ErrorOf(eval), HasSubstr("pred.csv:3"));
  EXPECT_THAT(ErrorOf(eval), HasSubstr("'y'"));
  WriteFileAtomically(pred, "seq_id,x,y,z\n10,1,1.25,2\n11,1.5,1.25\n");
  EXPECT_THAT(ErrorOf(eval), HasSubstr("pred.csv:3"));
  WriteFileAtomically(pred, "seq_id,x,y,z\n10,1,1.25,nan\n");
  EXPECT_THAT(ErrorOf(eval), HasSubstr("pred.csv:2"));
  WriteFileAtomically(pred, "10,1,1.25,2\n");  // no header
  EXPECT_THAT(ErrorOf(eval), HasSubstr("seq_id"));
  WriteFileAtomically(pred, "seq_id,x,y,z\n10,1,1.25,2\n# comment\n\n77,1,1,1\n");
  EXPECT_THAT(ErrorOf(eval), HasSubstr("pred.csv:5: seq_id 77 is not a sequence of the dataset"));
  WriteFileAtomically(pred, "seq_id,x,y,z\n99,1,1,1\n");
  EXPECT_THAT(ErrorOf(eval), HasSubstr("pred.csv:2: seq_id 99 is a stationary sequence"));
  WriteFileAtomically(pred, "seq_id,x,y,z\n10,1,1,1\n12,1,1,1\n10,2,2,2\n");
  EXPECT_THAT(ErrorOf(eval), HasSubstr("pred.csv:4: seq_id 10 is predicted twice (first at "));
  EXPECT_THAT(ErrorOf(eval), HasSubstr("pred.csv:2"));
  // Extra columns are allowed; the good file scores.
  WriteFileAtomically(pred, "seq_id,x,y,z,score\n10,1,1.25,2,0.9\n");
  const WildEvalResult result = EvaluateWild(dataset, ReadWildPredictions(pred));
  EXPECT_EQ(result.missing, 5);
  EXPECT_EQ(result.bins[0].within[0], 1);
}

}  // namespace
}  // namespace aviary
