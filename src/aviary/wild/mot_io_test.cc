#include "aviary/wild/mot_io.h"

#include <fstream>
#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::ErrorOf;

std::string Error2d(const std::string& text, MotRole role = MotRole::kPrediction) {
  return ErrorOf([&] { ParseMotText(text, "t.txt", MotFormat::kMot2d, role); });
}
std::string Error3d(const std::string& text) {
  return ErrorOf([&] { ParseMotText(text, "t.txt", MotFormat::kMot3d, MotRole::kPrediction); });
}

TEST(MotIo, ReadsMot17GroundTruthAndSkipsIgnoredRows) {
  // MOT17 gt: 9 fields (conf = "consider" flag, class, visibility); spaces around commas,
  // CRLF line ends, a blank line and integers written as floats all occur in real files.
  const std::string text =
      "2,1,10,20,30,40,1,1,0.8\r\n"
      "1, 1, 11.5, 20, 30, 40, 1, 1, 1\n"
      "\n"
      "1.0,2,100,200,5,6,0,7,0.1\n";  // consider flag 0: ignored
  const MotSequence gt = ParseMotText(text, "gt.txt", MotFormat::kMot2d, MotRole::kGroundTruth);
  ASSERT_EQ(gt.detections.size(), 2u);
  EXPECT_EQ(gt.ignored_rows, 1);
  EXPECT_EQ(gt.detections[0].frame, frame_t(1));  // sorted by frame
  EXPECT_EQ(gt.detections[0].box.left, 11.5);
  EXPECT_EQ(gt.detections[1].frame, frame_t(2));
  EXPECT_EQ(gt.detections[1].box.height, 40.0);
  // The same rows as a prediction: column 7 is a score and every row counts.
  EXPECT_EQ(ParseMotText(text, "p.txt", MotFormat::kMot2d, MotRole::kPrediction).detections.size(),
            3u);
  EXPECT_TRUE(
      ParseMotText("", "e.txt", MotFormat::kMot3d, MotRole::kPrediction).detections.empty());
}

TEST(MotIo, BadRowsNameFileLineAndField) {
  EXPECT_THAT(Error2d("1,1,0,0,10,10,1,-1,-1,-1\n1,2,0,0,abc,10,1,-1,-1,-1\n"),
              HasSubstr("t.txt:2: field 5 (bb_width): 'abc' is not a number"));
  EXPECT_THAT(Error2d("1,1,0,0,10,nan,1,-1,-1,-1\n"),
              HasSubstr("t.txt:1: field 6 (bb_height): 'nan' is not a finite number"));
  EXPECT_THAT(Error2d("1,1,0,0,-4,10,1,-1,-1,-1\n"),
              HasSubstr("t.txt:1: field 5 (bb_width): -4 must be > 0"));
  EXPECT_THAT(Error2d("1,1,0,0,4,0,1,-1,-1,-1\n"), HasSubstr("field 6 (bb_height): 0 must be > 0"));
  EXPECT_THAT(Error2d("-1,1,0,0,4,4,1,-1,-1,-1\n"),
              HasSubstr("t.txt:1: field 1 (frame): -1 is negative"));
  EXPECT_THAT(Error2d("1,-1,0,0,4,4,1,-1,-1,-1\n"), HasSubstr("field 2 (id): -1 is negative"));
  EXPECT_THAT(Error2d("1.5,1,0,0,4,4,1,-1,-1,-1\n"),
              HasSubstr("field 1 (frame): '1.5' is not an integer"));
  EXPECT_THAT(Error2d("1,1,0,0,4\n"), HasSubstr("t.txt:1: 5 fields, expected 6 to 10 for mot2d"));
  EXPECT_THAT(Error2d("1,1,0,0,4,4,1,-1,-1,-1,9\n"), HasSubstr("11 fields"));
  EXPECT_THAT(Error2d("1,1,0,0,4,4,1,-1,x,-1\n"), HasSubstr("field 9 (y): 'x' is not a number"));
  // Duplicates are errors even where one of them is an ignored gt row.
  EXPECT_THAT(
      Error2d("3,7,0,0,4,4,1,1,1\n4,7,0,0,4,4,1,1,1\n3,7,1,1,4,4,0,1,1\n", MotRole::kGroundTruth),
      HasSubstr("t.txt:3: frame 3 has id 7 twice (first on line 1)"));
  EXPECT_THAT(Error3d("1,1,-1,-1,-1,-1,1,0.5,1\n"), HasSubstr("9 fields, expected 10 for mot3d"));
  EXPECT_THAT(Error3d("1,1,-1,-1,-1,-1,1,0.5,1,inf\n"),
              HasSubstr("field 10 (z): 'inf' is not a finite number"));
  // mot3d does not use the box: -1 there is fine.
  EXPECT_EQ(Error3d("1,1,-1,-1,-1,-1,1,0.5,1,2\n"), "(no error)");
  EXPECT_THAT(ErrorOf([] { ParseMotFormat("mot4d"); }), HasSubstr("expected mot2d or mot3d"));
  EXPECT_THAT(
      ErrorOf([] { ReadMotFile("/nonexistent/x.txt", MotFormat::kMot3d, MotRole::kGroundTruth); }),
      HasSubstr("/nonexistent/x.txt"));
}

TEST(MotIo, Mot3dRoundTripIsExact) {
  testing::TempDir dir;
  std::vector<MotDetection> detections(3);
  detections[0] = {frame_t(5), track_t(2), {}, {1.0 / 3.0, 2.4, 0.001}, 0.9};
  detections[1] = {frame_t(4), track_t(9), {}, {5.9, -0.0, 2.2}, 1.0};
  detections[2] = {frame_t(5), track_t(1), {}, {0.1, 0.2, 0.3}, -1};
  WriteMot3d(dir / "t.txt", detections);
  EXPECT_THAT(ReadTextFile(dir / "t.txt"), HasSubstr("4,9,-1,-1,-1,-1,1,5.9,"));
  const MotSequence back = ReadMotFile(dir / "t.txt", MotFormat::kMot3d, MotRole::kPrediction);
  ASSERT_EQ(back.detections.size(), 3u);
  // Sorted by (frame, id): (4,9), (5,1), (5,2).
  EXPECT_EQ(back.detections[0].id, track_t(9));
  EXPECT_EQ(back.detections[1].id, track_t(1));
  EXPECT_EQ(back.detections[2].position_in_world, detections[0].position_in_world);  // exact
  EXPECT_EQ(back.detections[2].conf, 0.9);
  EXPECT_EQ(back.detections[1].conf, -1.0);

  detections.push_back(detections[0]);  // a duplicate (frame, id) is our bug, not the user's
  EXPECT_THROW(WriteMot3d(dir / "u.txt", detections), InternalError);
  EXPECT_FALSE(fs::exists(dir / "u.txt"));
}

}  // namespace
}  // namespace aviary
