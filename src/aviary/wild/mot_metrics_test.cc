// Small cases worked by hand; the arithmetic is in the comments. Unless said otherwise the
// format is mot3d with the default --dist 0.1 m, every point lies on the x axis, and
// ground-truth objects sit 1 m apart so that only the intended pairs are within reach (their
// HOTA similarity max(0, 1 - d / 0.1) is 0).
#include "aviary/wild/mot_metrics.h"

#include <cmath>
#include <functional>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "aviary/util/error.h"

namespace aviary {
namespace {

using ::testing::HasSubstr;

constexpr double kTol = 1e-9;  // figures are exact ratios; only rounding of x differs

struct Row {
  long frame, id;
  double x;
};

MotSequence Mot3d(const std::vector<Row>& rows) {
  MotSequence s;
  s.format = MotFormat::kMot3d;
  s.source = "test";
  for (const Row& r : rows) {
    MotDetection d;
    d.frame = frame_t(r.frame);
    d.id = track_t(r.id);
    d.position_in_world = {r.x, 0.0, 0.0};
    s.detections.push_back(d);
  }
  return s;
}

MotSequence Mot2d(const std::vector<std::pair<long, MotBox>>& id_boxes) {  // all in frame 1
  MotSequence s;
  s.format = MotFormat::kMot2d;
  s.source = "test";
  for (const auto& [id, box] : id_boxes) {
    MotDetection d;
    d.frame = frame_t(1);
    d.id = track_t(id);
    d.box = box;
    s.detections.push_back(d);
  }
  return s;
}

MotMetrics Eval(const MotSequence& gt, const MotSequence& pred, MotMatchOptions options = {}) {
  return EvaluateMot(gt, pred, options);
}

TEST(MotMetrics, PerfectTrackingScoresOne) {
  // Two objects over three frames, predicted exactly under other ids: 6 matches at distance 0.
  // HOTA: each pair's per-frame soft IoU is 1/(1+1-1) = 1, alignment 3/(3+3-3) = 1, and at
  // every alpha TP = 6, AssA = (3*3/3 + 3*3/3)/6 = 1, DetA = 6/6, LocA = 1.
  const auto gt = Mot3d({{1, 1, 0}, {1, 2, 1}, {2, 1, 0}, {2, 2, 1}, {3, 1, 0}, {3, 2, 1}});
  const auto pred = Mot3d({{1, 7, 0}, {1, 8, 1}, {2, 7, 0}, {2, 8, 1}, {3, 7, 0}, {3, 8, 1}});
  const MotMetrics m = Eval(gt, pred);
  EXPECT_EQ(m.frames, 3);
  EXPECT_EQ(m.tp, 6);
  EXPECT_EQ(m.fp + m.fn + m.id_switches + m.fragmentations, 0);
  EXPECT_EQ(m.mostly_tracked, 2);
  EXPECT_NEAR(m.mota, 1.0, kTol);
  EXPECT_NEAR(m.motp, 0.0, kTol);
  EXPECT_NEAR(m.idf1, 1.0, kTol);
  EXPECT_NEAR(m.hota, 1.0, kTol);
  EXPECT_NEAR(m.det_a, 1.0, kTol);
  EXPECT_NEAR(m.ass_a, 1.0, kTol);
  EXPECT_NEAR(m.loc_a, 1.0, kTol);
  ASSERT_EQ(m.hota_per_alpha.size(), 19u);
  EXPECT_NEAR(m.hota_per_alpha.front().alpha, 0.05, kTol);
  EXPECT_NEAR(m.hota_per_alpha.back().alpha, 0.95, kTol);
}

TEST(MotMetrics, IdSwitch) {
  // gt 1 at x=0 in frames 1-4; hypothesis 10 covers frames 1-2, hypothesis 11 frames 3-4.
  // CLEAR: 4 matches, at frame 3 the match changes 10 -> 11: one switch.
  //   MOTA = 1 - (0 + 0 + 1)/4 = 0.75.
  // IDF1: gt 1 pairs with 10 or 11, 2 frames either way: IDTP 2, IDFN 2, IDFP 2,
  //   IDF1 = 2*2/(4+4) = 0.5.
  // HOTA: soft IoU 1 per frame; alignment(1,10) = 2/(4+2-2) = 0.5, same for 11. Every alpha:
  //   TP 4, DetA 1, AssA = (2*2/(4+2-2) + 2*2/(4+2-2))/4 = 0.5, HOTA = sqrt(0.5).
  //   AssRe = (2*2/4 + 2*2/4)/4 = 0.5, AssPr = (2*2/2 + 2*2/2)/4 = 1.
  const auto gt = Mot3d({{1, 1, 0}, {2, 1, 0}, {3, 1, 0}, {4, 1, 0}});
  const auto pred = Mot3d({{1, 10, 0}, {2, 10, 0}, {3, 11, 0}, {4, 11, 0}});
  const MotMetrics m = Eval(gt, pred);
  EXPECT_EQ(m.tp, 4);
  EXPECT_EQ(m.id_switches, 1);
  EXPECT_EQ(m.fragmentations, 0);
  EXPECT_NEAR(m.mota, 0.75, kTol);
  EXPECT_EQ(m.idtp, 2);
  EXPECT_EQ(m.idfp, 2);
  EXPECT_EQ(m.idfn, 2);
  EXPECT_NEAR(m.idf1, 0.5, kTol);
  EXPECT_NEAR(m.det_a, 1.0, kTol);
  EXPECT_NEAR(m.ass_a, 0.5, kTol);
  EXPECT_NEAR(m.ass_re, 0.5, kTol);
  EXPECT_NEAR(m.ass_pr, 1.0, kTol);
  EXPECT_NEAR(m.hota, std::sqrt(0.5), kTol);
}

TEST(MotMetrics, FragmentedTrackWithAMiss) {
  // gt 1 at x=0 in frames 1-5; hypothesis 5 in frames 1, 2, 4, 5. Frame 3 is a miss; at
  // frame 4 the same hypothesis comes back: a fragmentation, not a switch.
  //   MOTA = 1 - 1/5 = 0.8; recall 4/5; precision 4/4; tracked 4/5 = 80%: mostly tracked
  //   (the bound is inclusive, as py-motmetrics).
  // IDF1: IDTP 4, IDFN 1, IDFP 0: IDF1 = 8/9, IDP 1, IDR 0.8.
  // HOTA: alignment 4/(5+4-4) = 0.8; every alpha TP 4, FN 1: DetA 0.8,
  //   AssA = (4*4/(5+4-4))/4 = 0.8, HOTA = sqrt(0.8*0.8) = 0.8.
  const auto gt = Mot3d({{1, 1, 0}, {2, 1, 0}, {3, 1, 0}, {4, 1, 0}, {5, 1, 0}});
  const auto pred = Mot3d({{1, 5, 0}, {2, 5, 0}, {4, 5, 0}, {5, 5, 0}});
  const MotMetrics m = Eval(gt, pred);
  EXPECT_EQ(m.fn, 1);
  EXPECT_EQ(m.fragmentations, 1);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_EQ(m.mostly_tracked, 1);
  EXPECT_NEAR(m.mota, 0.8, kTol);
  EXPECT_NEAR(m.recall, 0.8, kTol);
  EXPECT_NEAR(m.precision, 1.0, kTol);
  EXPECT_NEAR(m.idf1, 8.0 / 9.0, kTol);
  EXPECT_NEAR(m.idp, 1.0, kTol);
  EXPECT_NEAR(m.idr, 0.8, kTol);
  EXPECT_NEAR(m.det_a, 0.8, kTol);
  EXPECT_NEAR(m.ass_a, 0.8, kTol);
  EXPECT_NEAR(m.hota, 0.8, kTol);
}

TEST(MotMetrics, MostlyTrackedPartiallyAndMostlyLostBounds) {
  // Five frames each: gt 1 tracked 1/5 = 20% (partially: ML is < 20%), gt 2 tracked 0/5
  // (mostly lost), gt 3 tracked 3/5 (partially). Fragmentations: gt 1 tracked only at
  // frame 1, never again: 0; gt 3 tracked at 1, missed at 2, tracked at 3-4, missed at 5: 1.
  std::vector<Row> gt, pred;
  for (long f = 1; f <= 5; ++f) {
    gt.push_back({f, 1, 0});
    gt.push_back({f, 2, 1});
    gt.push_back({f, 3, 2});
  }
  pred = {{1, 1, 0}, {1, 3, 2}, {3, 3, 2}, {4, 3, 2}};
  const MotMetrics m = Eval(Mot3d(gt), Mot3d(pred));
  EXPECT_EQ(m.mostly_tracked, 0);
  EXPECT_EQ(m.partially_tracked, 2);
  EXPECT_EQ(m.mostly_lost, 1);
  EXPECT_EQ(m.fragmentations, 1);
  EXPECT_EQ(m.fn, 15 - 4);
}

TEST(MotMetrics, FalsePositives) {
  // gt 1 at x=0 in frames 1-2; hypothesis 1 on it, hypothesis 2 at x=2 (2 m away) in both.
  //   CLEAR: TP 2, FP 2, MOTA = 1 - 2/2 = 0, precision 2/4.
  //   IDF1: IDTP 2, IDFP 2, IDFN 0: 2*2/(2+4) = 2/3.
  //   HOTA: every alpha TP 2, FP 2: DetA 2/4; AssA = (2*2/(2+2-2))/2 = 1; HOTA = sqrt(0.5).
  const auto gt = Mot3d({{1, 1, 0}, {2, 1, 0}});
  const auto pred = Mot3d({{1, 1, 0}, {1, 2, 2}, {2, 1, 0}, {2, 2, 2}});
  const MotMetrics m = Eval(gt, pred);
  EXPECT_EQ(m.tp, 2);
  EXPECT_EQ(m.fp, 2);
  EXPECT_NEAR(m.mota, 0.0, kTol);
  EXPECT_NEAR(m.precision, 0.5, kTol);
  EXPECT_NEAR(m.idf1, 2.0 / 3.0, kTol);
  EXPECT_NEAR(m.det_a, 0.5, kTol);
  EXPECT_NEAR(m.ass_a, 1.0, kTol);
  EXPECT_NEAR(m.hota, std::sqrt(0.5), kTol);
}

TEST(MotMetrics, PreviousMatchIsKeptOverACloserHypothesis) {
  // Frame 1: only hypothesis 10 (0.05 m from gt 1) - matched. Frame 2: 10 at 0.06 m is still
  // within 0.1 m, so the match is kept although 11 sits exactly on the gt (CLEAR's rule):
  // no switch, 11 is a false positive, MOTP = (0.05 + 0.06)/2 = 0.055 m.
  const auto gt = Mot3d({{1, 1, 0}, {2, 1, 0}});
  const auto pred = Mot3d({{1, 10, 0.05}, {2, 10, 0.06}, {2, 11, 0}});
  const MotMetrics m = Eval(gt, pred);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_EQ(m.fp, 1);
  EXPECT_NEAR(m.motp, 0.055, kTol);
  // After a frame without a match the rule no longer applies: gt 1 missed in frame 2 (no
  // hypothesis), then in frame 3 the Hungarian step picks the closer 11: a switch.
  const auto gap = Mot3d({{1, 10, 0.05}, {3, 10, 0.06}, {3, 11, 0}});
  const MotMetrics g = Eval(Mot3d({{1, 1, 0}, {2, 1, 0}, {3, 1, 0}}), gap);
  EXPECT_EQ(g.id_switches, 1);
  EXPECT_NEAR(g.motp, (0.05 + 0.0) / 2, kTol);
}

TEST(MotMetrics, EmptyPredictionAndEmptyGroundTruth) {
  // No prediction: 3 misses. MOTA = 1 - 3/3 = 0, recall 0; MOTP, precision and IDP divide by
  // zero: NaN. IDF1 = 0/(3+0) = 0. HOTA, DetA, AssA 0 and LocA 1, as TrackEval returns.
  const auto gt = Mot3d({{1, 1, 0}, {2, 1, 0}, {3, 1, 0}});
  MotMetrics m = Eval(gt, Mot3d({}));
  EXPECT_EQ(m.fn, 3);
  EXPECT_EQ(m.mostly_lost, 1);
  EXPECT_NEAR(m.mota, 0.0, kTol);
  EXPECT_NEAR(m.recall, 0.0, kTol);
  EXPECT_TRUE(std::isnan(m.motp));
  EXPECT_TRUE(std::isnan(m.precision));
  EXPECT_TRUE(std::isnan(m.idp));
  EXPECT_NEAR(m.idf1, 0.0, kTol);
  EXPECT_NEAR(m.hota, 0.0, kTol);
  EXPECT_NEAR(m.loc_a, 1.0, kTol);
  EXPECT_EQ(m.hota_per_alpha[0].fn, 3);

  // No ground truth: 2 false positives; MOTA and recall are undefined, precision 0, IDF1 0.
  m = Eval(Mot3d({}), Mot3d({{1, 4, 0}, {2, 4, 0}}));
  EXPECT_EQ(m.fp, 2);
  EXPECT_TRUE(std::isnan(m.mota));
  EXPECT_TRUE(std::isnan(m.recall));
  EXPECT_TRUE(std::isnan(m.idr));
  EXPECT_NEAR(m.precision, 0.0, kTol);
  EXPECT_NEAR(m.idf1, 0.0, kTol);
  EXPECT_NEAR(m.hota, 0.0, kTol);
  EXPECT_EQ(m.hota_per_alpha[0].fp, 2);
  EXPECT_EQ(m.mostly_tracked + m.partially_tracked + m.mostly_lost, 0);

  m = Eval(Mot3d({}), Mot3d({}));
  EXPECT_EQ(m.frames, 0);
  EXPECT_TRUE(std::isnan(m.mota));
  EXPECT_TRUE(std::isnan(m.idf1));
  EXPECT_NEAR(m.hota, 0.0, kTol);
}

TEST(MotMetrics, BoxesJustAboveAndBelowTheIouThreshold) {
  // gt box 10 x 10 at the origin. A prediction 10 x 5.1 inside it: IoU = 51/100 = 0.51 >= 0.5,
  // a match with MOTP = 1 - 0.51 = 0.49 (py-motmetrics reports 1 - IoU). 10 x 4.9: IoU 0.49,
  // no match (1 FN, 1 FP). 10 x 5: IoU exactly 0.5 matches (the bound is inclusive).
  const MotBox gt_box{0, 0, 10, 10};
  const auto gt = Mot2d({{1, gt_box}});
  MotMetrics m = Eval(gt, Mot2d({{2, {0, 0, 10, 5.1}}}));
  EXPECT_EQ(m.tp, 1);
  EXPECT_NEAR(m.motp, 0.49, kTol);
  EXPECT_NEAR(m.hota_per_alpha[9].loc_a, 0.51, kTol);  // alpha 0.5: the pair has IoU 0.51
  EXPECT_EQ(m.hota_per_alpha[10].tp, 0);               // alpha 0.55 > 0.51
  m = Eval(gt, Mot2d({{2, {0, 0, 10, 4.9}}}));
  EXPECT_EQ(m.tp, 0);
  EXPECT_EQ(m.fn, 1);
  EXPECT_EQ(m.fp, 1);
  EXPECT_EQ(m.idtp, 0);
  EXPECT_EQ(Eval(gt, Mot2d({{2, {0, 0, 10, 5}}})).tp, 1);
  // A shifted box: (5,0,10,10) overlaps 5 x 10 = 50, union 150: IoU 1/3; --iou 0.3 accepts it.
  MotMatchOptions loose;
  loose.iou = 0.3;
  EXPECT_EQ(Eval(gt, Mot2d({{2, {5, 0, 10, 10}}})).tp, 0);
  m = Eval(gt, Mot2d({{2, {5, 0, 10, 10}}}), loose);
  EXPECT_EQ(m.tp, 1);
  EXPECT_NEAR(m.motp, 2.0 / 3.0, kTol);
  // Boxes that only touch have IoU 0.
  EXPECT_EQ(Eval(gt, Mot2d({{2, {10, 0, 10, 10}}}), loose).tp, 0);
}

TEST(MotMetrics, PointsJustInsideAndOutsideTheDistance) {
  const auto gt = Mot3d({{1, 1, 0}});
  EXPECT_EQ(Eval(gt, Mot3d({{1, 1, 0.099}})).tp, 1);
  EXPECT_EQ(Eval(gt, Mot3d({{1, 1, 0.101}})).tp, 0);
  MotMatchOptions wide;
  wide.dist = 0.3;
  EXPECT_EQ(Eval(gt, Mot3d({{1, 1, 0.101}}), wide).tp, 1);
}

// Every figure derived by hand on two objects over three frames, with partial similarities
// so that HOTA's alphas and its association scores matter.
//   gt A (id 1) at x=0, gt B (id 2) at x=1 in frames 1-3. Hypotheses:
//   frame 1: 10 at 0.018 (0.018 m from A, S = 1 - 0.018/0.1 = 0.82), 11 at 1.053 (B, S 0.47)
//   frame 2: 10 at 0.004 (A, S 0.96); none near B
//   frame 3: 10 at 1.012 (B, S 0.88), 11 at 0.034 (A, S 0.66): the two swap.
TEST(MotMetrics, TwoObjectsThreeFramesEveryFigureByHand) {
  const auto gt = Mot3d({{1, 1, 0}, {1, 2, 1}, {2, 1, 0}, {2, 2, 1}, {3, 1, 0}, {3, 2, 1}});
  const auto pred =
      Mot3d({{1, 10, 0.018}, {1, 11, 1.053}, {2, 10, 0.004}, {3, 10, 1.012}, {3, 11, 0.034}});
  const MotMetrics m = Eval(gt, pred);
  EXPECT_EQ(m.frames, 3);
  EXPECT_EQ(m.gt_detections, 6);
  EXPECT_EQ(m.pred_detections, 5);
  // CLEAR. Frame 1: A-10, B-11 (no history). Frame 2: A keeps 10; B missed. Frame 3: A's 10
  // is now 1.012 m away; Hungarian pairs A-11 and B-10: both switch.
  //   TP 5, FN 1, FP 0, IDSW 2: MOTA = 1 - (1+0+2)/6 = 0.5.
  //   MOTP = (0.018 + 0.053 + 0.004 + 0.012 + 0.034)/5 = 0.121/5 = 0.0242 m.
  //   B: tracked, missed, tracked: 1 fragmentation. A 3/3 mostly tracked, B 2/3 partially.
  EXPECT_EQ(m.tp, 5);
  EXPECT_EQ(m.fn, 1);
  EXPECT_EQ(m.fp, 0);
  EXPECT_EQ(m.id_switches, 2);
  EXPECT_EQ(m.fragmentations, 1);
  EXPECT_EQ(m.mostly_tracked, 1);
  EXPECT_EQ(m.partially_tracked, 1);
  EXPECT_EQ(m.mostly_lost, 0);
  EXPECT_NEAR(m.mota, 0.5, kTol);
  EXPECT_NEAR(m.motp, 0.0242, kTol);
  EXPECT_NEAR(m.recall, 5.0 / 6.0, kTol);
  EXPECT_NEAR(m.precision, 1.0, kTol);
  // IDF1. Frames within 0.1 m per pair: A-10 2, A-11 1, B-10 1, B-11 1. {A-10, B-11} = 3
  // beats {A-11, B-10} = 2: IDTP 3, IDFN 6-3 = 3, IDFP 5-3 = 2; IDF1 = 6/11, IDP 3/5, IDR 3/6.
  EXPECT_EQ(m.idtp, 3);
  EXPECT_EQ(m.idfn, 3);
  EXPECT_EQ(m.idfp, 2);
  EXPECT_NEAR(m.idf1, 6.0 / 11.0, kTol);
  EXPECT_NEAR(m.idp, 0.6, kTol);
  EXPECT_NEAR(m.idr, 0.5, kTol);
  // HOTA. Detection counts: A 3, B 3, 10: 3, 11: 2. Each frame's near pair is alone in its
  // row and column, so its soft IoU is S/(S+S-S) = 1: potential A-10 2, A-11 1, B-10 1,
  // B-11 1; alignment A-10 2/(3+3-2) = 0.5, A-11 1/(3+2-1) = 0.25, B-10 1/(3+3-1) = 0.2,
  // B-11 1/(3+2-1) = 0.25. The per-frame assignment maximizing alignment x S takes the near
  // pairs: S = 0.82, 0.47 | 0.96 | 0.88, 0.66. Per alpha the pairs with S >= alpha:
  //   alpha 0.05-0.45 (9 alphas): all 5. TP 5, FN 1, FP 0: DetA 5/6;
  //     AssA = (2*2/4 + 1*1/4 + 1*1/4 + 1*1/5)/5 = 1.7/5 = 0.34; LocA = 3.79/5 = 0.758.
  //   0.50-0.65 (4): without B-11. TP 4, FN 2, FP 1: DetA 4/7;
  //     AssA = (2*2/4 + 1/4 + 1/5)/4 = 0.3625; LocA = 3.32/4 = 0.83.
  //   0.70-0.80 (3): without A-11. TP 3, FN 3, FP 2: DetA 3/8; AssA = (1 + 1/5)/3 = 0.4;
  //     LocA = 2.66/3.
  //   0.85 (1): B-10 and A-10 at frame 2. TP 2, FN 4, FP 3: DetA 2/9;
  //     AssA = (1*1/5 + 1*1/5)/2 = 0.2 (A-10 matched once: 1/(3+3-1)); LocA = 1.84/2 = 0.92.
  //   0.90-0.95 (2): A-10 at frame 2 only. TP 1, FN 5, FP 4: DetA 1/10; AssA 1/5; LocA 0.96.
  struct Group {
    int alphas;
    double det_a, ass_a, loc_a;
    long tp, fn, fp;
  };
  const std::vector<Group> groups = {{9, 5.0 / 6, 0.34, 0.758, 5, 1, 0},
                                     {4, 4.0 / 7, 0.3625, 0.83, 4, 2, 1},
                                     {3, 3.0 / 8, 0.4, 2.66 / 3, 3, 3, 2},
                                     {1, 2.0 / 9, 0.2, 0.92, 2, 4, 3},
                                     {2, 1.0 / 10, 0.2, 0.96, 1, 5, 4}};
  double hota = 0, det_a = 0, ass_a = 0, loc_a = 0;
  int a = 0;
  for (const Group& g : groups) {
    for (int k = 0; k < g.alphas; ++k, ++a) {
      const HotaAtAlpha& h = m.hota_per_alpha.at(a);
      EXPECT_EQ(h.tp, g.tp) << "alpha " << h.alpha;
      EXPECT_EQ(h.fn, g.fn) << "alpha " << h.alpha;
      EXPECT_EQ(h.fp, g.fp) << "alpha " << h.alpha;
      EXPECT_NEAR(h.det_a, g.det_a, kTol) << "alpha " << h.alpha;
      EXPECT_NEAR(h.ass_a, g.ass_a, kTol) << "alpha " << h.alpha;
      EXPECT_NEAR(h.loc_a, g.loc_a, kTol) << "alpha " << h.alpha;
      EXPECT_NEAR(h.hota, std::sqrt(g.det_a * g.ass_a), kTol) << "alpha " << h.alpha;
    }
    hota += g.alphas * std::sqrt(g.det_a * g.ass_a) / 19;
    det_a += g.alphas * g.det_a / 19;
    ass_a += g.alphas * g.ass_a / 19;
    loc_a += g.alphas * g.loc_a / 19;
  }
  EXPECT_EQ(a, 19);
  // Means over the 19 alphas: HOTA = (9 sqrt(5/6 * 0.34) + 4 sqrt(4/7 * 0.3625) +
  // 3 sqrt(3/8 * 0.4) + sqrt(2/9 * 0.2) + 2 sqrt(0.1 * 0.2))/19 = 0.435089...,
  // DetA = 11.332937.../19 = 0.596470..., AssA = 6.31/19 = 0.332105..., LocA = 15.642/19.
  EXPECT_NEAR(m.hota, hota, kTol);
  EXPECT_NEAR(m.hota, 0.435089, 1e-6);
  EXPECT_NEAR(m.det_a, det_a, kTol);
  EXPECT_NEAR(m.det_a, 0.596470, 1e-6);
  EXPECT_NEAR(m.ass_a, 6.31 / 19, kTol);
  EXPECT_NEAR(m.loc_a, 15.642 / 19, kTol);
  EXPECT_NEAR(ass_a, 6.31 / 19, kTol);  // the table above agrees with the sum in the comment
  EXPECT_NEAR(loc_a, 15.642 / 19, kTol);
}

// Seeded random scenes: identities every evaluation must keep, whatever the figures are.
// TP + FN = GT rows, TP + FP = predicted rows, the same for IDTP and for HOTA at every alpha,
// every HOTA figure in [0, 1]; and a prediction that copies the truth under other ids scores
// exactly 1.
TEST(MotMetrics, RandomScenesKeepTheCountIdentities) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> jitter(-0.12, 0.12);
  std::bernoulli_distribution present(0.8), relabel(0.05);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Row> gt, pred, copy;
    long next_pred_id = 100;
    std::vector<long> pred_id_of(6);
    for (long& id : pred_id_of) id = next_pred_id++;
    for (long f = 0; f < 30; ++f) {
      for (long o = 0; o < 6; ++o) {
        if (!present(rng)) continue;
        const double x = 0.5 * o + 0.01 * f;  // objects 0.5 m apart, drifting
        gt.push_back({f, o, x});
        copy.push_back({f, o + 1000, x});
        if (!present(rng)) continue;
        if (relabel(rng)) pred_id_of[o] = next_pred_id++;  // the tracker loses and restarts
        pred.push_back({f, pred_id_of[o], x + jitter(rng)});
      }
    }
    const MotMetrics m = Eval(Mot3d(gt), Mot3d(pred));
    EXPECT_EQ(m.tp + m.fn, m.gt_detections);
    EXPECT_EQ(m.tp + m.fp, m.pred_detections);
    EXPECT_EQ(m.idtp + m.idfn, m.gt_detections);
    EXPECT_EQ(m.idtp + m.idfp, m.pred_detections);
    EXPECT_GE(m.idfn, 0);
    EXPECT_GE(m.idfp, 0);
    EXPECT_EQ(m.mostly_tracked + m.partially_tracked + m.mostly_lost, m.gt_ids);
    EXPECT_GT(m.tp, 0);
    EXPECT_GT(m.fp, 0);  // jitter beyond 0.1 m makes some
    for (const HotaAtAlpha& h : m.hota_per_alpha) {
      EXPECT_EQ(h.tp + h.fn, m.gt_detections);
      EXPECT_EQ(h.tp + h.fp, m.pred_detections);
      for (double v : {h.det_a, h.ass_a, h.loc_a, h.hota}) {
        EXPECT_GE(v, 0.0);
        EXPECT_LE(v, 1.0 + kTol);
      }
    }
    // Higher alphas can only lose TPs: the assignment is shared, the threshold rises.
    for (std::size_t a = 1; a < m.hota_per_alpha.size(); ++a) {
      EXPECT_LE(m.hota_per_alpha[a].tp, m.hota_per_alpha[a - 1].tp);
    }
    const MotMetrics perfect = Eval(Mot3d(gt), Mot3d(copy));
    EXPECT_NEAR(perfect.mota, 1.0, kTol);
    EXPECT_NEAR(perfect.idf1, 1.0, kTol);
    EXPECT_NEAR(perfect.hota, 1.0, kTol);
    EXPECT_EQ(perfect.id_switches, 0);
  }
}

TEST(MotMetrics, RejectsBadOptionsAndMixedFormats) {
  auto error_of = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  MotMatchOptions bad;
  bad.iou = 0;
  EXPECT_THAT(error_of([&] { Eval(Mot3d({}), Mot3d({}), bad); }), HasSubstr("--iou 0"));
  bad = {};
  bad.dist = -0.1;
  EXPECT_THAT(error_of([&] { Eval(Mot3d({}), Mot3d({}), bad); }), HasSubstr("--dist -0.1"));
  EXPECT_THAT(error_of([&] { Eval(Mot3d({}), Mot2d({})); }),
              HasSubstr("ground truth test is mot3d but prediction test is mot2d"));
}

}  // namespace
}  // namespace aviary
