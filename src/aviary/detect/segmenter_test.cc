#include "aviary/detect/segmenter.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "aviary/detect/fusion.h"
#include "aviary/detect/motion_detector.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ErrorOf;

const fs::path kTestData = AVIARY_DETECT_TESTDATA;

// A grey, lightly textured 320x200 frame with a red disc, a green rectangle and a blue disc.
struct Blobs {
  cv::Point red{70, 60};
  int red_radius = 20;
  cv::Rect green{150, 110, 40, 30};
  cv::Point blue{260, 150};
  int blue_radius = 14;
};

cv::Mat BlobFrame(const Blobs& b) {
  cv::Mat frame(200, 320, CV_8UC3);
  cv::theRNG().state = 7;
  cv::randu(frame, 100, 156);  // grey-ish texture: never saturated in one colour
  cv::circle(frame, b.red, b.red_radius, cv::Scalar(30, 30, 220), cv::FILLED);  // BGR
  cv::rectangle(frame, b.green, cv::Scalar(40, 210, 40), cv::FILLED);
  cv::circle(frame, b.blue, b.blue_radius, cv::Scalar(230, 50, 20), cv::FILLED);
  return frame;
}

cv::Point2d Centre(const InstanceMask& mask) {
  double x = 0, y = 0;
  for (const auto& run : mask.runs) {
    const int n = run.col_end - run.col_begin;
    x += n * (run.col_begin + run.col_end - 1) / 2.0;
    y += double(n) * run.row;
  }
  return {x / mask.area(), y / mask.area()};
}

// As LoadSegmenter resolves the default (0: the model's own) for ONNX and TensorFlow models.
SegmenterOptions Options() {
  SegmenterOptions o;
  o.score_threshold = kDnnScoreThreshold;
  return o;
}

TEST(Segmenter, TestModelFindsTheColouredBlobs) {
  auto segmenter = LoadSegmenter(kTestData / "colour_blobs.onnx", Options());
  EXPECT_THAT(segmenter->Describe(), HasSubstr("onnx"));
  EXPECT_THAT(segmenter->Describe(), HasSubstr("colour_blobs.onnx"));
  const Blobs b;
  const auto masks = segmenter->Segment(BlobFrame(b), camera_t(3), frame_t(17));
  ASSERT_EQ(masks.size(), 3u);  // slots red, green, blue, in order
  const cv::Point2d centres[] = {b.red, {b.green.x + (b.green.width - 1) / 2.0,
                                         b.green.y + (b.green.height - 1) / 2.0}, b.blue};
  const double areas[] = {std::numbers::pi * b.red_radius * b.red_radius,
                          double(b.green.area()),
                          std::numbers::pi * b.blue_radius * b.blue_radius};
  for (int k = 0; k < 3; ++k) {
    const InstanceMask& mask = masks[k];
    EXPECT_EQ(mask.source, InstanceMask::kCnn);
    EXPECT_EQ(mask.camera, camera_t(3));
    EXPECT_EQ(mask.frame, frame_t(17));
    EXPECT_EQ(mask.step, 1);
    EXPECT_GT(mask.score, 0.99f) << k;  // saturated colour: logit +9 in the model
    EXPECT_LE(mask.score, 1.0f);
    // The model halves the resolution (2x2 average pool) and the mask is resized back: the
    // centre within 1 px, the area within 8% (the blurred edge sits about half a
    // low-resolution pixel either side of the threshold).
    const cv::Point2d c = Centre(mask);
    EXPECT_NEAR(c.x, centres[k].x, 1.0) << k;
    EXPECT_NEAR(c.y, centres[k].y, 1.0) << k;
    EXPECT_NEAR(mask.area(), areas[k], 0.08 * areas[k]) << k;
  }
  // Deterministic, and the same from a second instance.
  auto second = LoadSegmenter(kTestData / "colour_blobs.onnx", Options());
  EXPECT_EQ(second->Segment(BlobFrame(b), camera_t(3), frame_t(17)), masks);
  EXPECT_EQ(segmenter->Segment(BlobFrame(b), camera_t(3), frame_t(17)), masks);
}

TEST(Segmenter, ThresholdsAndInputSize) {
  const Blobs b;
  cv::Mat frame = BlobFrame(b);
  // Only the red disc: the other slots peak at sigmoid(-3) = 0.05 on grey, below 0.5.
  cv::Mat red_only(frame.size(), CV_8UC3, cv::Scalar(128, 128, 128));
  cv::circle(red_only, b.red, b.red_radius, cv::Scalar(30, 30, 220), cv::FILLED);
  auto segmenter = LoadSegmenter(kTestData / "colour_blobs.onnx", Options());
  const auto masks = segmenter->Segment(red_only, camera_t(0), frame_t(0));
  ASSERT_EQ(masks.size(), 1u);
  EXPECT_NEAR(Centre(masks[0]).x, b.red.x, 1.0);

  // A score threshold above every score: nothing.
  SegmenterOptions strict = Options();
  strict.score_threshold = 1.0;
  EXPECT_TRUE(LoadSegmenter(kTestData / "colour_blobs.onnx", strict)
                  ->Segment(frame, camera_t(0), frame_t(0))
                  .empty());
  // A lower mask threshold: larger masks (the blurred rim is included).
  SegmenterOptions loose = Options();
  loose.mask_threshold = 0.1;
  const auto wide = LoadSegmenter(kTestData / "colour_blobs.onnx", loose)
                        ->Segment(red_only, camera_t(0), frame_t(0));
  ASSERT_EQ(wide.size(), 1u);
  EXPECT_GT(wide[0].area(), masks[0].area());

  // Inference at half the frame size: masks still come at the frame's resolution, in place.
  SegmenterOptions half = Options();
  half.input_width = 160;
  half.input_height = 100;
  const auto small = LoadSegmenter(kTestData / "colour_blobs.onnx", half)
                         ->Segment(red_only, camera_t(0), frame_t(0));
  ASSERT_EQ(small.size(), 1u);
  EXPECT_NEAR(Centre(small[0]).x, b.red.x, 2.0);
  EXPECT_NEAR(Centre(small[0]).y, b.red.y, 2.0);
  EXPECT_NEAR(small[0].area(), masks[0].area(), 0.15 * masks[0].area());
}

TEST(Segmenter, FusedWithMotionMasks) {
  const Blobs b;
  const auto cnn = LoadSegmenter(kTestData / "colour_blobs.onnx", Options())
                       ->Segment(BlobFrame(b), camera_t(0), frame_t(0));
  ASSERT_EQ(cnn.size(), 3u);
  // Background subtraction saw the red disc, shifted 4 px (motion blur, a frame's lag), and
  // something moving where the CNN saw nothing.
  InstanceMask moving_red, elsewhere;
  for (int r = b.red.y - 15; r < b.red.y + 15; ++r) {
    moving_red.runs.push_back({r, b.red.x - 11, b.red.x + 19});
  }
  for (int r = 10; r < 30; ++r) elsewhere.runs.push_back({r, 280, 300});
  const FusionResult fused = FuseMasks(cnn, {moving_red, elsewhere}, 2000);
  ASSERT_EQ(fused.masks.size(), 4u);
  EXPECT_EQ(fused.duplicates, 1);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(fused.masks[k], cnn[k]);
  EXPECT_EQ(fused.masks[3], elsewhere);
}

TEST(Segmenter, ErrorsNameTheFileAndTheProblem) {
  testing::TempDir dir;
  const auto load = [](const fs::path& path, SegmenterOptions options = Options()) {
    return ErrorOf([&] { LoadSegmenter(path, options); });
  };
  EXPECT_THAT(load(dir / "missing.onnx"), HasSubstr("missing.onnx: model file not found"));
  WriteFileAtomically(dir / "notes.onnx", "this is a text file, not a model\n");
  EXPECT_THAT(load(dir / "notes.onnx"), HasSubstr("notes.onnx: not a model OpenCV"));
  EXPECT_THAT(load(kTestData / "wrong_outputs.onnx"),
              HasSubstr("wrong_outputs.onnx: the model has no output 'scores'"));
  EXPECT_THAT(load(kTestData / "wrong_outputs.onnx"), HasSubstr("probabilities"));
  EXPECT_THAT(load(kTestData / "wrong_shape.onnx"),
              HasSubstr("do not have the layout scores [1,K], masks [1,K,h,w]"));
  WriteFileAtomically(dir / "frozen.pb", "not a graph");
  EXPECT_THAT(load(dir / "frozen.pb"), HasSubstr("frozen.pb: a TensorFlow model needs its graph "
                                                 "text"));
  EXPECT_THAT(load(dir / "frozen.pb"), HasSubstr("frozen.pbtxt"));
  WriteFileAtomically(dir / "frozen.pbtxt", "not a graph either {");
  EXPECT_THAT(load(dir / "frozen.pb"), HasSubstr("frozen.pb: not a model OpenCV"));
  WriteFileAtomically(dir / "model.pt", "x");
  EXPECT_THAT(load(dir / "model.pt"), HasSubstr("model.pt: unknown model type '.pt'"));
  EXPECT_THAT(load(dir.path()), HasSubstr("unknown model type"));
  fs::create_directories(dir / "dir.onnx");
  EXPECT_THAT(load(dir / "dir.onnx"), HasSubstr("dir.onnx: model file is not a file"));
  SegmenterOptions bad = Options();
  bad.score_threshold = 1.5;
  EXPECT_THAT(load(kTestData / "colour_blobs.onnx", bad), HasSubstr("--score-threshold"));
  bad = Options();
  bad.input_width = 100;
  EXPECT_THAT(load(kTestData / "colour_blobs.onnx", bad), HasSubstr("--cnn-height"));
}

TEST(Segmenter, CheckedInModelsMatchTheScript) {
  // The .onnx files are checked in so that tests need no python; when Debian's python3-onnx
  // is there (scripts/install-deps.sh installs it), they must be what the script makes.
  if (std::system("/usr/bin/python3 -c 'import onnx' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3-onnx not installed: the checked-in models are not regenerated";
  }
  testing::TempDir dir;
  const std::string command = fmt::format("/usr/bin/python3 '{}' '{}' >/dev/null",
                                          AVIARY_MAKE_TEST_ONNX, dir.path().string());
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  for (const char* name : {"colour_blobs.onnx", "wrong_outputs.onnx", "wrong_shape.onnx"}) {
    EXPECT_EQ(ReadTextFile(dir / name), ReadTextFile(kTestData / name)) << name;
  }
}

// A segmenter that returns fixed instances, to test what wraps a backend.
class FixedSegmenter : public InstanceSegmenter {
 public:
  explicit FixedSegmenter(std::vector<InstanceMask> masks) : masks_(std::move(masks)) {}
  std::string Describe() const override { return "fixed"; }
  std::vector<InstanceMask> Segment(const cv::Mat&, camera_t, frame_t) override { return masks_; }

 private:
  std::vector<InstanceMask> masks_;
};

InstanceMask Box(int x, int y, int w, int h) {
  InstanceMask m;
  m.source = InstanceMask::kCnn;
  for (int r = y; r < y + h; ++r) m.runs.push_back({r, x, x + w});
  return m;
}

// A disc of radius R centred at (cx, cy), as an instance mask.
InstanceMask Disc(int cx, int cy, int radius) {
  InstanceMask m;
  m.source = InstanceMask::kCnn;
  for (int r = cy - radius; r <= cy + radius; ++r) {
    const double dy = r - cy;
    const int half = static_cast<int>(std::floor(std::sqrt(radius * radius - dy * dy)));
    m.runs.push_back({r, cx - half, cx + half + 1});
  }
  return m;
}

// The union of masks that touch, as one mask of score 0.93.
InstanceMask Union(const std::vector<InstanceMask>& parts) {
  cv::Mat image = cv::Mat::zeros(200, 300, CV_8UC1), labels, stats, centroids;
  for (const auto& p : parts) PaintMask(p, {0, 0}, &image);
  EXPECT_EQ(cv::connectedComponentsWithStats(image, labels, stats, centroids, 8, CV_32S), 2);
  InstanceMask m = MasksFromLabels(labels, stats, 1, camera_t(0), frame_t(0)).at(0);
  m.source = InstanceMask::kCnn;
  m.score = 0.93f;
  return m;
}

// Pixels two dense masks share.
int Overlap(const InstanceMask& a, const InstanceMask& b) {
  return static_cast<int>(std::lround(OverlapOverSmaller(a, b) * std::min(a.area(), b.area())));
}

TEST(Segmenter, OpeningCutsThePerchOffTheBirdAndSplitsThinJoins) {
  // A "bird" (disc r = 20 at (60, 60)) whose mask spilled onto a "perch" (a 8-pixel bar from
  // x = 60 to 250 under it): the opening at 0.5 (disc r = 10) keeps the body, drops the bar.
  const InstanceMask bird = Disc(60, 60, 20);
  const InstanceMask spilled = Union({bird, Box(60, 76, 190, 8)});
  EXPECT_GT(MaskElongation(spilled), 2.0);
  const auto pieces = OpenMask(spilled, 0.5);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].source, InstanceMask::kCnn);
  EXPECT_FLOAT_EQ(pieces[0].score, 0.93f);
  const double area = pieces[0].area(), bird_area = bird.area();
  EXPECT_NEAR(area / bird_area, 1.0, 0.03);  // the disc opened by a smaller disc is itself
  EXPECT_GE(Overlap(pieces[0], bird), 0.97 * bird_area);
  EXPECT_LT(pieces[0].bbox().br().x, 82);  // nothing of the bar beyond the disc is left
  EXPECT_LT(MaskElongation(pieces[0]), 1.1);

  // Two discs joined by a 4-pixel neck: two instances, one per disc.
  const InstanceMask pair = Union({Disc(60, 100, 15), Disc(110, 100, 15), Box(70, 98, 30, 4)});
  const auto split = OpenMask(pair, 0.5);
  ASSERT_EQ(split.size(), 2u);
  EXPECT_GE(Overlap(split[0], Disc(60, 100, 15)), 0.95 * Disc(60, 100, 15).area());
  EXPECT_GE(Overlap(split[1], Disc(110, 100, 15)), 0.95 * Disc(110, 100, 15).area());

  // Off, too thin to open (r rounds to 0) or subsampled: the mask itself. A one-pixel line
  // (inscribed radius 1) at 0.5 has r = 1 and is opened away entirely.
  EXPECT_EQ(OpenMask(spilled, 0), std::vector<InstanceMask>{spilled});
  EXPECT_EQ(OpenMask(Box(0, 0, 30, 1), 0.4), std::vector<InstanceMask>{Box(0, 0, 30, 1)});
  EXPECT_TRUE(OpenMask(Box(0, 0, 30, 1), 0.5).empty());
  InstanceMask grid = spilled;
  grid.step = 2;
  EXPECT_EQ(OpenMask(grid, 0.5), std::vector<InstanceMask>{grid});

  // Through the segmenter wrapper, before the elongation filter: the spilled mask alone would
  // be dropped at 2 (elongation over 2), its opened body is kept.
  const std::vector<InstanceMask> one = {spilled};
  auto both = WithShapeFilter(std::make_unique<FixedSegmenter>(one), 2, 0.5);
  EXPECT_THAT(both->Describe(), ::testing::HasSubstr("opened by 0.5"));
  EXPECT_EQ(both->Segment(cv::Mat(), camera_t(0), frame_t(0)).size(), 1u);
  EXPECT_TRUE(WithShapeFilter(std::make_unique<FixedSegmenter>(one), 2)
                  ->Segment(cv::Mat(), camera_t(0), frame_t(0))
                  .empty());
  SegmenterOptions o;
  o.opening = 1.5;
  EXPECT_THAT(testing::ErrorOf([&] { o.Check(); }), ::testing::HasSubstr("--cnn-opening"));
  o.opening = std::nan("");
  EXPECT_THAT(testing::ErrorOf([&] { o.Check(); }), ::testing::HasSubstr("--cnn-opening"));
}

TEST(Segmenter, ShapeFilterDropsBarsKeepsCompactInstances) {
  const std::vector<InstanceMask> masks = {Box(0, 0, 20, 12), Box(40, 0, 60, 6),
                                           Box(0, 30, 12, 40)};  // 1.67, 10 and 3.33 elongated
  auto plain = WithShapeFilter(std::make_unique<FixedSegmenter>(masks), 0);
  EXPECT_EQ(plain->Describe(), "fixed");  // 0: no filter, the backend itself
  EXPECT_EQ(plain->Segment(cv::Mat(), camera_t(0), frame_t(0)).size(), 3u);
  auto filtered = WithShapeFilter(std::make_unique<FixedSegmenter>(masks), 4);
  EXPECT_THAT(filtered->Describe(), ::testing::HasSubstr("elongated over 4 dropped"));
  const auto kept = filtered->Segment(cv::Mat(), camera_t(0), frame_t(0));
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0], masks[0]);
  EXPECT_EQ(kept[1], masks[2]);
  EXPECT_EQ(WithShapeFilter(std::make_unique<FixedSegmenter>(masks), 3)
                ->Segment(cv::Mat(), camera_t(0), frame_t(0))
                .size(),
            1u);
  SegmenterOptions o;
  o.max_elongation = 0.5;
  EXPECT_THAT(testing::ErrorOf([&] { o.Check(); }), ::testing::HasSubstr("--cnn-max-elongation"));
  o.max_elongation = std::nan("");
  EXPECT_THAT(testing::ErrorOf([&] { o.Check(); }), ::testing::HasSubstr("--cnn-max-elongation"));
  o.max_elongation = 4;
  EXPECT_NO_THROW(o.Check());
}

TEST(OnnxDecoding, HandMadeTensors) {
  // Two slots at 2x2: slot 0 scored 0.8 with its left column certain; slot 1 scored 0.3.
  const int score_dims[] = {1, 2};
  cv::Mat scores(2, score_dims, CV_32F);
  scores.at<float>(0, 0) = 0.8f;
  scores.at<float>(0, 1) = 0.3f;
  const int mask_dims[] = {1, 2, 2, 2};
  cv::Mat masks(4, mask_dims, CV_32F, cv::Scalar(0));
  masks.at<float>(cv::Vec4i(0, 0, 0, 0)) = 1;
  masks.at<float>(cv::Vec4i(0, 0, 1, 0)) = 1;
  masks.at<float>(cv::Vec4i(0, 1, 0, 0)) = 1;
  const auto out =
      DecodeAviaryOnnx(scores, masks, {2, 2}, Options(), camera_t(1), frame_t(5), "m.onnx");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out[0].score, 0.8f);
  EXPECT_EQ(out[0].runs, (std::vector<MaskRun>{{0, 0, 1}, {1, 0, 1}}));
  // Resized to 8x4 (bilinear): the left half of each row is above 0.5.
  const auto wide =
      DecodeAviaryOnnx(scores, masks, {8, 4}, Options(), camera_t(1), frame_t(5), "m.onnx");
  ASSERT_EQ(wide.size(), 1u);
  EXPECT_EQ(wide[0].area(), 4 * 4);
  EXPECT_EQ(wide[0].bbox(), cv::Rect(0, 0, 4, 4));

  scores.at<float>(0, 1) = 1.5f;
  EXPECT_THAT(ErrorOf([&] {
                DecodeAviaryOnnx(scores, masks, {2, 2}, Options(), camera_t(1), frame_t(5),
                                 "m.onnx");
              }),
              HasSubstr("m.onnx: score 1.5 of slot 1 is not a probability"));
  const int three[] = {1, 3};
  EXPECT_THAT(ErrorOf([&] {
                DecodeAviaryOnnx(cv::Mat(2, three, CV_32F, cv::Scalar(0.5)), masks, {2, 2},
                                 Options(), camera_t(1), frame_t(5), "m.onnx");
              }),
              HasSubstr("has 3 slots, masks [1,2,2,2] has 2"));
}

// OpenCV's TensorFlow Mask R-CNN outputs, made by hand: no TF model file can be had here.
struct MaskRcnnTensors {
  cv::Mat detections, masks;
  MaskRcnnTensors(int n, int classes, int h = 15, int w = 15) {
    const int det_dims[] = {1, 1, n, 7};
    detections = cv::Mat(4, det_dims, CV_32F, cv::Scalar(0));
    const int mask_dims[] = {n, classes, h, w};
    masks = cv::Mat(4, mask_dims, CV_32F, cv::Scalar(0));
  }
  void Set(int i, float class_id, float score, float l, float t, float r, float b) {
    float* row = detections.ptr<float>(0, 0, i);
    const float values[] = {0, class_id, score, l, t, r, b};
    std::copy(std::begin(values), std::end(values), row);
  }
  cv::Mat Plane(int i, int c) {
    return cv::Mat(masks.size[2], masks.size[3], CV_32F, masks.ptr<float>(i, c));
  }
};

TEST(MaskRcnnDecoding, BoxesMasksClassesAndThresholds) {
  MaskRcnnTensors t(4, 3);
  const cv::Size frame(200, 100);
  // 0: class 2, a certain mask filling its box (0.1..0.3 x 0.2..0.5 -> pixels 20..60 x 20..50).
  t.Set(0, 2, 0.9f, 0.1f, 0.2f, 0.3f, 0.5f);
  t.Plane(0, 2).setTo(1.0);
  t.Plane(0, 1).setTo(0.0);  // another class's plane: must not be the one used
  // 1: scored below the threshold.
  t.Set(1, 1, 0.3f, 0.5f, 0.5f, 0.9f, 0.9f);
  t.Plane(1, 1).setTo(1.0);
  // 2: class 1, only the left 7 of 15 mask columns certain, box 0.5..0.8 x 0..0.3 with the
  // right edge past the frame's clamped at column 199.
  t.Set(2, 1, 0.7f, 0.5f, 0.0f, 1.2f, 0.3f);
  t.Plane(2, 1).colRange(0, 7).setTo(1.0);
  // 3: a confident box whose mask is all below the mask threshold: dropped.
  t.Set(3, 0, 0.95f, 0.0f, 0.0f, 0.1f, 0.1f);
  t.Plane(3, 0).setTo(0.4);

  const auto out = DecodeMaskRcnn(t.detections, t.masks, frame, Options(), camera_t(2),
                                  frame_t(9), "m.pb");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].source, InstanceMask::kCnn);
  EXPECT_EQ(out[0].camera, camera_t(2));
  EXPECT_FLOAT_EQ(out[0].score, 0.9f);
  EXPECT_EQ(out[0].bbox(), cv::Rect(20, 20, 41, 31));
  EXPECT_EQ(out[0].area(), 41 * 31);
  // Box 2: columns 100..199 (100 wide), rows 0..30; the left 7/15 of the mask resized to 100
  // columns: 46.7 columns, give or take one for the bilinear edge.
  EXPECT_FLOAT_EQ(out[1].score, 0.7f);
  const cv::Rect box = out[1].bbox();
  EXPECT_EQ(box.x, 100);
  EXPECT_EQ(box.y, 0);
  EXPECT_EQ(box.height, 31);
  EXPECT_NEAR(box.width, 100.0 * 7 / 15, 1.5);
  EXPECT_EQ(out[1].area(), box.width * 31);

  // Class filter: only class 2.
  SegmenterOptions only2 = Options();
  only2.class_id = 2;
  const auto filtered = DecodeMaskRcnn(t.detections, t.masks, frame, only2, camera_t(2),
                                       frame_t(9), "m.pb");
  ASSERT_EQ(filtered.size(), 1u);
  EXPECT_EQ(filtered[0], out[0]);
}

TEST(MaskRcnnDecoding, WrongLayoutsAreInputErrors) {
  MaskRcnnTensors t(2, 3);
  t.Set(0, 5, 0.9f, 0.1f, 0.1f, 0.2f, 0.2f);  // class 5 of 3
  const auto decode = [&](const cv::Mat& d, const cv::Mat& m) {
    return ErrorOf([&] { DecodeMaskRcnn(d, m, {100, 100}, Options(), camera_t(0), frame_t(0), "m.pb"); });
  };
  EXPECT_THAT(decode(t.detections, t.masks),
              HasSubstr("m.pb: detection 0 has class 5, detection_masks has classes 0..2"));
  const int six[] = {1, 1, 2, 6};
  EXPECT_THAT(decode(cv::Mat(4, six, CV_32F, cv::Scalar(0)), t.masks),
              HasSubstr("detection_out_final is [1,1,2,6], expected [1,1,N,7]"));
  MaskRcnnTensors few(2, 3);
  const int one[] = {1, 3, 15, 15};
  EXPECT_THAT(decode(few.detections, cv::Mat(4, one, CV_32F, cv::Scalar(0))),
              HasSubstr("detection_masks is [1,3,15,15], expected [N,C,h,w] of float with N >= 2"));
  few.Set(1, 0, std::nanf(""), 0, 0, 1, 1);
  EXPECT_THAT(decode(few.detections, few.masks), HasSubstr("detection 1 has score nan"));
}

}  // namespace
}  // namespace aviary
