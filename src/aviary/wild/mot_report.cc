#include "aviary/wild/mot_report.h"

#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace aviary {
namespace {

std::string Fixed(double value) { return std::isnan(value) ? "-" : fmt::format("{:.4f}", value); }

// nlohmann would write NaN as null too, but saying so here keeps the rule visible.
nlohmann::json Number(double value) {
  return std::isnan(value) ? nlohmann::json(nullptr) : nlohmann::json(value);
}

std::string MatchRule(MotFormat format, const MotMatchOptions& options) {
  return format == MotFormat::kMot2d ? fmt::format("IoU >= {}", options.iou)
                                     : fmt::format("distance <= {} m", options.dist);
}

}  // namespace

std::string MotMetricsTable(const MotMetrics& m, const MotReportInputs& in) {
  const bool is_3d = m.format == MotFormat::kMot3d;
  std::string t;
  t += fmt::format("ground truth  {}: {} rows, {} ids{}\n", in.gt, m.gt_detections, m.gt_ids,
                   in.gt_ignored_rows > 0
                       ? fmt::format(" ({} rows with conf 0 ignored)", in.gt_ignored_rows)
                       : "");
  t += fmt::format("prediction    {}: {} rows, {} ids\n", in.pred, m.pred_detections, m.pred_ids);
  t += fmt::format("frames        {}   format {}   match {}\n\n", m.frames, ToString(m.format),
                   MatchRule(m.format, in.options));
  t += "CLEAR MOT (as py-motmetrics)\n";
  t += fmt::format("  MOTA       {:>8}   1 - (FN + FP + IDSW) / GT\n", Fixed(m.mota));
  t += fmt::format("  MOTP       {:>8}   {}\n", Fixed(m.motp),
                   is_3d ? "mean distance of matches, m" : "mean 1 - IoU of matches");
  t += fmt::format("  recall     {:>8}   TP / GT\n", Fixed(m.recall));
  t += fmt::format("  precision  {:>8}   TP / (TP + FP)\n", Fixed(m.precision));
  t += fmt::format("  GT {}  TP {}  FP {}  FN {}  IDSW {}  Frag {}\n", m.gt_detections, m.tp, m.fp,
                   m.fn, m.id_switches, m.fragmentations);
  t += fmt::format("  MT {}  PT {}  ML {}   of {} ground-truth trajectories\n\n", m.mostly_tracked,
                   m.partially_tracked, m.mostly_lost, m.gt_ids);
  t += "Identity (Ristani et al. 2016)\n";
  t += fmt::format("  IDF1       {:>8}\n  IDP        {:>8}\n  IDR        {:>8}\n", Fixed(m.idf1),
                   Fixed(m.idp), Fixed(m.idr));
  t += fmt::format("  IDTP {}  IDFP {}  IDFN {}\n\n", m.idtp, m.idfp, m.idfn);
  t += "HOTA (as TrackEval; means over alpha = 0.05 ... 0.95)\n";
  t += fmt::format("  HOTA {}  DetA {}  AssA {}  LocA {}\n", Fixed(m.hota), Fixed(m.det_a),
                   Fixed(m.ass_a), Fixed(m.loc_a));
  t += fmt::format("  DetRe {}  DetPr {}  AssRe {}  AssPr {}\n", Fixed(m.det_re), Fixed(m.det_pr),
                   Fixed(m.ass_re), Fixed(m.ass_pr));
  t += "  alpha    HOTA    DetA    AssA    LocA      TP      FN      FP\n";
  for (const HotaAtAlpha& h : m.hota_per_alpha) {
    t += fmt::format("  {:>5.2f}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}\n", h.alpha,
                     Fixed(h.hota), Fixed(h.det_a), Fixed(h.ass_a), Fixed(h.loc_a), h.tp, h.fn,
                     h.fp);
  }
  return t;
}

std::string MotMetricsJson(const MotMetrics& m, const MotReportInputs& in) {
  nlohmann::json j;
  j["version"] = 1;
  j["gt"] = in.gt;
  j["pred"] = in.pred;
  j["format"] = ToString(m.format);
  if (m.format == MotFormat::kMot2d) {
    j["iou"] = in.options.iou;
  } else {
    j["dist"] = in.options.dist;
  }
  j["counts"] = {{"frames", m.frames},
                 {"gt_rows", m.gt_detections},
                 {"gt_ignored_rows", in.gt_ignored_rows},
                 {"gt_ids", m.gt_ids},
                 {"pred_rows", m.pred_detections},
                 {"pred_ids", m.pred_ids}};
  j["clear"] = {{"mota", Number(m.mota)},
                {"motp", Number(m.motp)},
                {"recall", Number(m.recall)},
                {"precision", Number(m.precision)},
                {"tp", m.tp},
                {"fp", m.fp},
                {"fn", m.fn},
                {"id_switches", m.id_switches},
                {"fragmentations", m.fragmentations},
                {"mostly_tracked", m.mostly_tracked},
                {"partially_tracked", m.partially_tracked},
                {"mostly_lost", m.mostly_lost}};
  j["identity"] = {{"idf1", Number(m.idf1)}, {"idp", Number(m.idp)}, {"idr", Number(m.idr)},
                   {"idtp", m.idtp},         {"idfp", m.idfp},       {"idfn", m.idfn}};
  nlohmann::json per_alpha = nlohmann::json::array();
  for (const HotaAtAlpha& h : m.hota_per_alpha) {
    per_alpha.push_back({{"alpha", h.alpha},
                         {"hota", h.hota},
                         {"det_a", h.det_a},
                         {"ass_a", h.ass_a},
                         {"loc_a", h.loc_a},
                         {"det_re", h.det_re},
                         {"det_pr", h.det_pr},
                         {"ass_re", h.ass_re},
                         {"ass_pr", h.ass_pr},
                         {"tp", h.tp},
                         {"fn", h.fn},
                         {"fp", h.fp}});
  }
  j["hota"] = {{"hota", m.hota},     {"det_a", m.det_a},   {"ass_a", m.ass_a},
               {"loc_a", m.loc_a},   {"det_re", m.det_re}, {"det_pr", m.det_pr},
               {"ass_re", m.ass_re}, {"ass_pr", m.ass_pr}, {"per_alpha", per_alpha}};
  return j.dump(2) + "\n";
}

}  // namespace aviary
