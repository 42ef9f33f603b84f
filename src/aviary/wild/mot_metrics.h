// Frame-level multi-object tracking metrics on full ground truth (docs/metrics.md): CLEAR MOT
// (MOTA, MOTP, ...) as py-motmetrics computes them, the identity measures IDF1/IDP/IDR of
// Ristani et al. 2016, and HOTA as TrackEval computes it. The simulator's truth and the
// tracker's output meet here, through MOTChallenge files (mot_io.h).
#pragma once

#include <array>
#include <vector>

#include "aviary/wild/mot_io.h"

namespace aviary {

struct MotMatchOptions {
  // mot2d: a ground-truth box and a predicted box may match when IoU >= iou (CLEAR, IDF1).
  double iou = 0.5;
  // mot3d: a ground-truth point and a predicted point may match when their distance is
  // <= dist metres (CLEAR, IDF1); HOTA's similarity is max(0, 1 - distance / dist).
  double dist = 0.1;
  // InputError unless 0 < iou <= 1 and 0 < dist < inf.
  void Check() const;
};

// HOTA's figures at one localization threshold alpha (TrackEval's per-alpha arrays).
struct HotaAtAlpha {
  double alpha = 0;
  long tp = 0, fn = 0, fp = 0;
  double det_a = 0, det_re = 0, det_pr = 0;
  double ass_a = 0, ass_re = 0, ass_pr = 0;
  double loc_a = 0;
  double hota = 0;  // sqrt(det_a * ass_a)
};

// Every figure of one evaluation. A ratio whose denominator is zero (MOTA without ground
// truth, MOTP without matches, ...) is NaN: undefined, not 0 or 1. HOTA's figures follow
// TrackEval, which divides by max(1, ...) and so is always defined.
struct MotMetrics {
  MotFormat format = MotFormat::kMot3d;
  long frames = 0;  // frames with a ground-truth or predicted row
  long gt_detections = 0, pred_detections = 0;
  long gt_ids = 0, pred_ids = 0;

  // CLEAR MOT (Bernardin and Stiefelhagen 2008, as py-motmetrics).
  long tp = 0;                 // matched ground-truth rows (py-motmetrics num_detections)
  long fp = 0, fn = 0;         // unmatched predictions, unmatched ground truth (misses)
  long id_switches = 0;        // a gt matched to another hypothesis than at its last match
  long fragmentations = 0;     // tracked -> missed transitions inside a gt's tracked span
  long mostly_tracked = 0;     // gt trajectories matched in >= 80% of their frames
  long partially_tracked = 0;  // in >= 20% and < 80%
  long mostly_lost = 0;        // in < 20%
  double mota = 0;             // 1 - (fn + fp + id_switches) / gt_detections
  double motp = 0;             // mean over matches: metres (mot3d), 1 - IoU (mot2d)
  double recall = 0, precision = 0;

  // Identity measures (Ristani et al. 2016).
  long idtp = 0, idfp = 0, idfn = 0;
  double idf1 = 0, idp = 0, idr = 0;

  // HOTA (Luiten et al. 2021, as TrackEval): per alpha, and the means over the 19 alphas.
  std::vector<HotaAtAlpha> hota_per_alpha;
  double hota = 0, det_a = 0, ass_a = 0, loc_a = 0;
  double det_re = 0, det_pr = 0, ass_re = 0, ass_pr = 0;
};

// Compares a prediction with ground truth of the same format (InputError otherwise) and
// returns every figure above. Frames are the union of those in either sequence, in order;
// the cost is about O(F n^3) for F frames of n objects, plus one assignment between all
// ground-truth and all predicted trajectories.
MotMetrics EvaluateMot(const MotSequence& gt, const MotSequence& pred,
                       const MotMatchOptions& options);

}  // namespace aviary
