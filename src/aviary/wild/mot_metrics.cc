#include "aviary/wild/mot_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "aviary/util/error.h"
#include "aviary/util/linear_assignment.h"

namespace aviary {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();  // TrackEval's np.finfo eps
constexpr int kAlphas = 19;  // TrackEval: np.arange(0.05, 0.99, 0.05)

double Ratio(double numerator, double denominator) {
  return denominator == 0 ? kNaN : numerator / denominator;
}

// The rows of one frame, ground truth and prediction each sorted by id, as indices into the
// dense id numbering (0..gt_ids-1, 0..pred_ids-1).
struct Frame {
  std::vector<const MotDetection*> gt, pred;
  std::vector<int> gt_index, pred_index;
};

// Dense numbering of a sequence's trajectory ids, in id order.
std::map<track_t, int> IdNumbering(const MotSequence& sequence) {
  std::map<track_t, int> index;
  for (const auto& d : sequence.detections) index.emplace(d.id, 0);
  int next = 0;
  for (auto& [id, i] : index) i = next++;
  return index;
}

// Frames present in either sequence, in order (py-motmetrics compares the union of frames).
std::vector<Frame> MergeFrames(const MotSequence& gt, const MotSequence& pred,
                               const std::map<track_t, int>& gt_ids,
                               const std::map<track_t, int>& pred_ids) {
  std::map<frame_t, Frame> frames;
  for (const auto& d : gt.detections) {
    Frame& f = frames[d.frame];
    f.gt.push_back(&d);
    f.gt_index.push_back(gt_ids.at(d.id));
  }
  for (const auto& d : pred.detections) {
    Frame& f = frames[d.frame];
    f.pred.push_back(&d);
    f.pred_index.push_back(pred_ids.at(d.id));
  }
  std::vector<Frame> ordered;
  ordered.reserve(frames.size());
  for (auto& [frame, f] : frames) ordered.push_back(std::move(f));
  return ordered;
}

// Box IoU with continuous coordinates (area = width * height), as py-motmetrics and TrackEval.
double BoxIou(const MotBox& a, const MotBox& b) {
  const double w = std::min(a.left + a.width, b.left + b.width) - std::max(a.left, b.left);
  const double h = std::min(a.top + a.height, b.top + b.height) - std::max(a.top, b.top);
  if (w <= 0 || h <= 0) return 0.0;
  const double intersection = w * h;
  return intersection / (a.width * a.height + b.width * b.height - intersection);
}

// Pairwise figures of one frame (rows: ground truth, columns: predictions).
struct FramePairs {
  Eigen::MatrixXd distance;    // CLEAR distance: 1 - IoU (mot2d) or metres (mot3d); +inf
                               // where the pair may not match
  Eigen::MatrixXd similarity;  // HOTA similarity in [0, 1]
};

FramePairs PairsOf(const Frame& f, MotFormat format, const MotMatchOptions& options) {
  const auto n = static_cast<Eigen::Index>(f.gt.size());
  const auto m = static_cast<Eigen::Index>(f.pred.size());
  FramePairs pairs{Eigen::MatrixXd(n, m), Eigen::MatrixXd(n, m)};
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      if (format == MotFormat::kMot2d) {
        const double iou = BoxIou(f.gt[i]->box, f.pred[j]->box);
        // py-motmetrics' iou_matrix(max_iou = 1 - threshold) forbids 1 - IoU > max_iou; the
        // same arithmetic here keeps boundary cases identical.
        const double d = 1.0 - iou;
        pairs.distance(i, j) = d <= 1.0 - options.iou ? d : kInf;
        pairs.similarity(i, j) = iou;
      } else {
        const double d = (f.gt[i]->position_in_world - f.pred[j]->position_in_world).norm();
        pairs.distance(i, j) = d <= options.dist ? d : kInf;
        pairs.similarity(i, j) = std::max(0.0, 1.0 - d / options.dist);
      }
    }
  }
  return pairs;
}

// CLEAR MOT, frame by frame, as py-motmetrics' MOTAccumulator.update().
class ClearAccumulator {
 public:
  explicit ClearAccumulator(int gt_ids) : gt_(gt_ids) {}

  void AddFrame(long k, const Frame& f, const FramePairs& pairs) {
    const int n = static_cast<int>(f.gt.size()), m = static_cast<int>(f.pred.size());
    std::vector<int> match(n, -1);  // column matched to each gt row
    std::vector<char> pred_taken(m, 0);
    // 1. Keep the previous frame's matches that are still allowed.
    for (int i = 0; i < n; ++i) {
      const GtState& s = gt_[f.gt_index[i]];
      if (s.last_match_frame != k - 1) continue;
      for (int j = 0; j < m; ++j) {
        if (f.pred_index[j] != s.last_hyp || pred_taken[j]) continue;
        if (std::isfinite(pairs.distance(i, j))) {
          match[i] = j;
          pred_taken[j] = 1;
          Match(k, f, pairs, i, j, /*may_switch=*/false);
        }
        break;
      }
    }
    // 2. The rest: as many allowed pairs as possible, then least total distance.
    Eigen::MatrixXd cost = pairs.distance;
    for (int i = 0; i < n; ++i) {
      if (match[i] >= 0) cost.row(i).setConstant(kInf);
    }
    for (int j = 0; j < m; ++j) {
      if (pred_taken[j]) cost.col(j).setConstant(kInf);
    }
    const std::vector<int> assigned = MaxCardinalityMinCostAssignment(cost);
    for (int i = 0; i < n; ++i) {
      if (assigned[i] < 0) continue;
      match[i] = assigned[i];
      pred_taken[assigned[i]] = 1;
      Match(k, f, pairs, i, assigned[i], /*may_switch=*/true);
    }
    // 3, 4. Misses and false positives; per-trajectory bookkeeping.
    for (int i = 0; i < n; ++i) {
      GtState& s = gt_[f.gt_index[i]];
      ++s.present;
      if (match[i] >= 0) {
        ++s.tracked;
        fragmentations_ += s.pending_fragment ? 1 : 0;
        s.pending_fragment = false;
      } else {
        ++fn_;
        if (s.was_tracked) s.pending_fragment = true;
      }
      s.was_tracked = match[i] >= 0;
    }
    fp_ += std::count(pred_taken.begin(), pred_taken.end(), 0);
  }

  void Finish(MotMetrics* r) const {
    r->tp = tp_;
    r->fp = fp_;
    r->fn = fn_;
    r->id_switches = id_switches_;
    r->fragmentations = fragmentations_;
    for (const GtState& s : gt_) {
      // py-motmetrics: MT ratio >= 0.8, ML ratio < 0.2; integers avoid rounding at the edges.
      if (5 * s.tracked >= 4 * s.present) {
        ++r->mostly_tracked;
      } else if (5 * s.tracked < s.present) {
        ++r->mostly_lost;
      } else {
        ++r->partially_tracked;
      }
    }
    const double gt = static_cast<double>(r->gt_detections);
    r->mota = 1.0 - Ratio(static_cast<double>(fn_ + fp_ + id_switches_), gt);
    r->motp = Ratio(distance_sum_, static_cast<double>(tp_));
    r->recall = Ratio(static_cast<double>(tp_), gt);
    r->precision = Ratio(static_cast<double>(tp_), static_cast<double>(tp_ + fp_));
  }

 private:
  struct GtState {
    int last_hyp = -1;           // hypothesis of the last match ever (py-motmetrics' m)
    long last_match_frame = -2;  // index (in the merged frames) of that match
    long present = 0, tracked = 0;
    bool was_tracked = false;       // at this trajectory's previous frame
    bool pending_fragment = false;  // missed since being tracked; counts if tracked again
  };

  void Match(long k, const Frame& f, const FramePairs& pairs, int i, int j, bool may_switch) {
    GtState& s = gt_[f.gt_index[i]];
    const int h = f.pred_index[j];
    if (may_switch && s.last_hyp >= 0 && s.last_hyp != h) ++id_switches_;
    s.last_hyp = h;
    s.last_match_frame = k;
    ++tp_;
    distance_sum_ += pairs.distance(i, j);
  }

  std::vector<GtState> gt_;
  long tp_ = 0, fp_ = 0, fn_ = 0, id_switches_ = 0, fragmentations_ = 0;
  double distance_sum_ = 0;
};

// IDF1: one global assignment of ground-truth to predicted trajectories that maximizes the
// number of frames in which the paired rows may match (Ristani et al. 2016); `overlap` holds
// those counts per pair.
void ComputeIdentity(const Eigen::MatrixXd& overlap, MotMetrics* r) {
  long idtp = 0;
  if (overlap.size() > 0) {
    const std::vector<int> assigned = MinCostAssignment(-overlap);
    for (int i = 0; i < static_cast<int>(assigned.size()); ++i) {
      if (assigned[i] >= 0) idtp += std::lround(overlap(i, assigned[i]));
    }
  }
  r->idtp = idtp;
  r->idfn = r->gt_detections - idtp;
  r->idfp = r->pred_detections - idtp;
  r->idp = Ratio(static_cast<double>(idtp), static_cast<double>(r->pred_detections));
  r->idr = Ratio(static_cast<double>(idtp), static_cast<double>(r->gt_detections));
  r->idf1 = Ratio(2.0 * static_cast<double>(idtp),
                  static_cast<double>(r->gt_detections + r->pred_detections));
}

double Alpha(int a) { return 0.05 + a * 0.05; }  // as numpy's arange computes it

void FinishHota(MotMetrics* r) {
  for (HotaAtAlpha& h : r->hota_per_alpha) {
    h.det_re = h.tp / std::max(1.0, static_cast<double>(h.tp + h.fn));
    h.det_pr = h.tp / std::max(1.0, static_cast<double>(h.tp + h.fp));
    h.det_a = h.tp / std::max(1.0, static_cast<double>(h.tp + h.fn + h.fp));
    h.hota = std::sqrt(h.det_a * h.ass_a);
  }
  const double n = static_cast<double>(r->hota_per_alpha.size());
  auto mean = [&](double HotaAtAlpha::*field) {
    double sum = 0;
    for (const HotaAtAlpha& h : r->hota_per_alpha) sum += h.*field;
    return sum / n;
  };
  r->hota = mean(&HotaAtAlpha::hota);
  r->det_a = mean(&HotaAtAlpha::det_a);
  r->ass_a = mean(&HotaAtAlpha::ass_a);
  r->loc_a = mean(&HotaAtAlpha::loc_a);
  r->det_re = mean(&HotaAtAlpha::det_re);
  r->det_pr = mean(&HotaAtAlpha::det_pr);
  r->ass_re = mean(&HotaAtAlpha::ass_re);
  r->ass_pr = mean(&HotaAtAlpha::ass_pr);
}

// HOTA as TrackEval's metrics/hota.py: a first pass accumulates a soft global alignment
// between every gt and predicted trajectory; per frame, the assignment maximizing
// alignment x similarity is computed once and each alpha keeps its pairs with
// similarity >= alpha; association and localization scores follow per alpha.
void ComputeHota(const std::vector<Frame>& frames, MotFormat format, const MotMatchOptions& options,
                 MotMetrics* r) {
  r->hota_per_alpha.assign(kAlphas, HotaAtAlpha{});
  for (int a = 0; a < kAlphas; ++a) r->hota_per_alpha[a].alpha = Alpha(a);
  if (r->pred_detections == 0 || r->gt_detections == 0) {  // TrackEval's early returns
    for (HotaAtAlpha& h : r->hota_per_alpha) {
      h.fn = r->gt_detections;
      h.fp = r->pred_detections;
      h.loc_a = 1.0;
    }
    FinishHota(r);
    return;
  }
  const int g = static_cast<int>(r->gt_ids), p = static_cast<int>(r->pred_ids);
  Eigen::MatrixXd potential = Eigen::MatrixXd::Zero(g, p);
  Eigen::VectorXd gt_count = Eigen::VectorXd::Zero(g), pred_count = Eigen::VectorXd::Zero(p);
  for (const Frame& f : frames) {
    const Eigen::MatrixXd s = PairsOf(f, format, options).similarity;
    const Eigen::VectorXd row_sum = s.rowwise().sum();
    const Eigen::RowVectorXd col_sum = s.colwise().sum();
    for (int i = 0; i < s.rows(); ++i) {
      for (int j = 0; j < s.cols(); ++j) {
        const double denominator = row_sum(i) + col_sum(j) - s(i, j);
        if (denominator > kEps) potential(f.gt_index[i], f.pred_index[j]) += s(i, j) / denominator;
      }
    }
    for (int i : f.gt_index) gt_count(i) += 1;
    for (int j : f.pred_index) pred_count(j) += 1;
  }
  Eigen::MatrixXd alignment(g, p);
  for (int i = 0; i < g; ++i) {
    for (int j = 0; j < p; ++j) {
      alignment(i, j) = potential(i, j) / (gt_count(i) + pred_count(j) - potential(i, j));
    }
  }

  std::map<std::pair<int, int>, std::array<long, kAlphas>> matches;  // per trajectory pair
  std::array<double, kAlphas> similarity_sum{};
  for (const Frame& f : frames) {
    const long n = static_cast<long>(f.gt.size()), m = static_cast<long>(f.pred.size());
    if (n == 0 || m == 0) {
      for (HotaAtAlpha& h : r->hota_per_alpha) {
        h.fn += n;
        h.fp += m;
      }
      continue;
    }
    const Eigen::MatrixXd s = PairsOf(f, format, options).similarity;
    Eigen::MatrixXd score(n, m);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < m; ++j) score(i, j) = alignment(f.gt_index[i], f.pred_index[j]) * s(i, j);
    }
    const std::vector<int> assigned = MinCostAssignment(-score);
    for (int a = 0; a < kAlphas; ++a) {
      HotaAtAlpha& h = r->hota_per_alpha[a];
      long matched = 0;
      for (int i = 0; i < n; ++i) {
        const int j = assigned[i];
        if (j < 0 || !(s(i, j) >= h.alpha - kEps)) continue;
        ++matched;
        similarity_sum[a] += s(i, j);
        auto [it, fresh] = matches.try_emplace({f.gt_index[i], f.pred_index[j]});
        if (fresh) it->second.fill(0);
        ++it->second[a];
      }
      h.tp += matched;
      h.fn += n - matched;
      h.fp += m - matched;
    }
  }
  for (int a = 0; a < kAlphas; ++a) {
    HotaAtAlpha& h = r->hota_per_alpha[a];
    double ass_a = 0, ass_re = 0, ass_pr = 0;
    for (const auto& [pair, counts] : matches) {
      const double c = static_cast<double>(counts[a]);
      const double gc = gt_count(pair.first), pc = pred_count(pair.second);
      ass_a += c * c / std::max(1.0, gc + pc - c);
      ass_re += c * c / std::max(1.0, gc);
      ass_pr += c * c / std::max(1.0, pc);
    }
    const double tp = std::max(1.0, static_cast<double>(h.tp));
    h.ass_a = ass_a / tp;
    h.ass_re = ass_re / tp;
    h.ass_pr = ass_pr / tp;
    h.loc_a = std::max(1e-10, similarity_sum[a]) / std::max(1e-10, static_cast<double>(h.tp));
  }
  FinishHota(r);
}

}  // namespace

void MotMatchOptions::Check() const {
  if (!(iou > 0 && iou <= 1)) ThrowInput("--iou {} is outside (0, 1]", iou);
  if (!(dist > 0 && std::isfinite(dist))) ThrowInput("--dist {} must be a distance > 0 m", dist);
}

MotMetrics EvaluateMot(const MotSequence& gt, const MotSequence& pred,
                       const MotMatchOptions& options) {
  options.Check();
  if (gt.format != pred.format) {
    ThrowInput("ground truth {} is {} but prediction {} is {}", gt.source, ToString(gt.format),
               pred.source, ToString(pred.format));
  }
  const std::map<track_t, int> gt_ids = IdNumbering(gt), pred_ids = IdNumbering(pred);
  const std::vector<Frame> frames = MergeFrames(gt, pred, gt_ids, pred_ids);
  MotMetrics r;
  r.format = gt.format;
  r.frames = static_cast<long>(frames.size());
  r.gt_detections = static_cast<long>(gt.detections.size());
  r.pred_detections = static_cast<long>(pred.detections.size());
  r.gt_ids = static_cast<long>(gt_ids.size());
  r.pred_ids = static_cast<long>(pred_ids.size());

  ClearAccumulator clear(static_cast<int>(r.gt_ids));
  Eigen::MatrixXd overlap = Eigen::MatrixXd::Zero(r.gt_ids, r.pred_ids);
  for (long k = 0; k < r.frames; ++k) {
    const Frame& f = frames[k];
    const FramePairs pairs = PairsOf(f, gt.format, options);
    clear.AddFrame(k, f, pairs);
    for (int i = 0; i < pairs.distance.rows(); ++i) {
      for (int j = 0; j < pairs.distance.cols(); ++j) {
        if (std::isfinite(pairs.distance(i, j))) overlap(f.gt_index[i], f.pred_index[j]) += 1;
      }
    }
  }
  clear.Finish(&r);
  ComputeIdentity(overlap, &r);
  ComputeHota(frames, gt.format, options, &r);
  return r;
}

}  // namespace aviary
