#include "aviary/detect/detection_eval.h"

#include <algorithm>
#include <unordered_map>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "aviary/detect/masks.h"
#include "aviary/io/instance_io.h"
#include "aviary/util/csv.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

// States of every bird at every frame, keyed by (frame, bird).
class BirdStates {
 public:
  explicit BirdStates(const fs::path& path) : path_(path) {
    if (!fs::exists(path)) {
      ThrowInput("{} does not exist: eval detections needs a simulated dataset's truth",
                 path.string());
    }
    CsvReader csv(path, {"frame", "bird_id", "state"});
    const int frame = csv.Column("frame"), bird = csv.Column("bird_id"),
              state = csv.Column("state");
    while (csv.Next()) {
      const std::string_view text = csv.Text(state);
      BirdState value;
      if (text == "flying") {
        value = BirdState::kFlying;
      } else if (text == "perched" || text == "hopping" || text == "floor") {
        value = BirdState::kPerched;
      } else {
        ThrowInput("{}unknown state '{}' (perched, hopping, floor or flying)", csv.Where(),
                   text);
      }
      states_[Key(csv.Int(frame), csv.Int(bird))] = value;
    }
  }
  BirdState Get(long frame, int bird, const std::string& camera) const {
    const auto it = states_.find(Key(frame, bird));
    if (it == states_.end()) {
      ThrowInput("{}: no row for bird {} at frame {}, but it is in {}'s instance map",
                 path_.string(), bird, frame, camera);
    }
    return it->second;
  }

 private:
  static long long Key(long frame, long bird) { return frame * 4096LL + bird; }
  fs::path path_;
  std::unordered_map<long long, BirdState> states_;
};

// The fewest visible pixels of a truth in size bin `bin`: the bin's edge or --min-pixels.
long SizeBinLow(int bin, int min_pixels) {
  return std::max<long>(bin == 0 ? 0 : kSizeBinEdges[bin - 1], min_pixels);
}

// "20-49 px", "1600+ px".
std::string SizeBinName(int bin, int min_pixels) {
  const long lo = SizeBinLow(bin, min_pixels);
  return bin + 1 < kSizeBins ? fmt::format("{}-{} px", lo, kSizeBinEdges[bin] - 1)
                             : fmt::format("{}+ px", lo);
}

nlohmann::json MissesJson(const MissCounts& m) {
  return {{"unseen", m.unseen},
          {"taken", m.taken},
          {"merged", m.merged},
          {"fragment", m.fragment},
          {"oversized", m.oversized}};
}

nlohmann::json CountsJson(const DetectionCounts& c) {
  return {{"precision", c.precision()},
          {"recall", c.recall()},
          {"truths", c.truths},
          {"found", c.found},
          {"masks", c.masks},
          {"matched", c.matched},
          {"misses", MissesJson(c.misses)}};
}

}  // namespace

DetectionEvalReport EvaluateDetectionsOnDataset(const fs::path& dataset,
                                                const fs::path& detections,
                                                const DetectionEvalOptions& options) {
  options.Check();
  if (!fs::is_directory(dataset)) {
    ThrowInput("{}: dataset directory does not exist", dataset.string());
  }
  const fs::path instances_dir = dataset / "truth" / "instances";
  if (!fs::is_directory(instances_dir)) {
    ThrowInput("{} does not exist: the dataset has no truth instance maps (simulated with "
               "--no-render?)",
               instances_dir.string());
  }
  DetectionsReader reader(detections);
  const BirdStates states(dataset / "truth" / "trajectories.csv");
  DetectionEvalReport report;
  report.sources = options.sources;
  report.join_shadows = options.join_shadows;
  report.min_pixels = options.min_pixels;
  const auto scored = options.ScoredSources();
  std::vector<InstanceReader> truth;
  for (const auto& camera : reader.cameras()) {
    const fs::path file = InstanceFilePath(instances_dir, camera.name);
    if (!fs::exists(file)) {
      ThrowInput("{}: camera {} of {} has no truth instance file", file.string(), camera.name,
                 detections.string());
    }
    truth.emplace_back(file);
    if (truth.back().width() != camera.width || truth.back().height() != camera.height) {
      ThrowInput("{}: {}x{} instance maps, but {} says camera {} is {}x{}", file.string(),
                 truth.back().width(), truth.back().height(), detections.string(), camera.name,
                 camera.width, camera.height);
    }
    report.cameras.push_back(camera.name);
  }
  const int views = static_cast<int>(truth.size());
  DetectionEvaluator evaluator(options, views);
  std::vector<long> next(views, 0);  // next frame each InstanceReader yields
  cv::Mat ids;
  DetectionFrame frame;
  while (reader.Read(&frame)) {
    const long f = frame.frame.value();
    for (int v = 0; v < views; ++v) {
      if (f >= truth[v].frame_count()) {
        ThrowInput("{}: frame {} is beyond the {} frames of the truth of camera {}",
                   detections.string(), f, truth[v].frame_count(), report.cameras[v]);
      }
      while (next[v] <= f) {
        AVIARY_CHECK(truth[v].Read(&ids));
        ++next[v];
      }
      std::vector<InstanceMask>& masks = frame.views[v];
      if (options.join_shadows) JoinShadowMasks(&masks, kShadowJoinGap);
      std::erase_if(masks, [&](const InstanceMask& m) { return !scored[m.source]; });
      evaluator.Add(v, ids, masks, [&](int bird) {
        return states.Get(f, bird, report.cameras[v]);
      });
    }
    ++report.frames;
  }
  report.evaluation = evaluator.result();
  return report;
}

std::string DetectionEvalTable(const DetectionEvalReport& report, int bird_views) {
  const DetectionEvaluation& e = report.evaluation;
  std::string out = fmt::format(
      "{} frames x {} views; masks matched to truth instances at mask IoU >= threshold\n",
      report.frames, report.cameras.size());
  if (report.join_shadows) {
    out += "shadow masks merged into the motion masks they touch (as the 3D stage sees them)\n";
  }
  if (report.sources != DetectionEvalOptions{}.sources) {
    out += fmt::format("masks of sources {} only\n", report.sources);
  }
  out += fmt::format("{:<10} {:>9} {:>7} {:>8} {:>8} {:>8}\n", "", "precision", "recall",
                     "truths", "found", "masks");
  auto row = [&](const std::string& name, const DetectionCounts& c) {
    out += fmt::format("{:<10} {:>9.3f} {:>7.3f} {:>8} {:>8} {:>8}\n", name, c.precision(),
                       c.recall(), c.truths, c.found, c.masks);
  };
  row("overall", e.overall);
  row("perched", e.perched);
  row("flying", e.flying);
  for (std::size_t v = 0; v < report.cameras.size(); ++v) row(report.cameras[v], e.per_view[v]);
  out += "birds missed, by the mask that overlaps each most (shares of the truths; "
         "docs/detect.md, \"Metrics\"):\n";
  out += fmt::format("{:<10} {:>7} {:>7} {:>7} {:>8} {:>9} {:>7}\n", "", "missed", "unseen",
                     "merged", "fragment", "oversized", "taken");
  auto misses = [&](const std::string& name, const DetectionCounts& c) {
    const double n = c.truths > 0 ? static_cast<double>(c.truths) : 1;
    const MissCounts& m = c.misses;
    out += fmt::format("{:<10} {:>7.3f} {:>7.3f} {:>7.3f} {:>8.3f} {:>9.3f} {:>7.3f}\n", name,
                       m.total() / n, m.unseen / n, m.merged / n, m.fragment / n,
                       m.oversized / n, m.taken / n);
  };
  misses("perched", e.perched);
  misses("flying", e.flying);
  out += "by the bird's visible pixels in the view (recall, and the misses' reasons as above):\n";
  out += fmt::format("{:<19} {:>8} {:>7} {:>7} {:>7} {:>8} {:>9}\n", "", "truths", "recall",
                     "unseen", "merged", "fragment", "oversized");
  for (int b = 0; b < kSizeBins; ++b) {
    const std::string range = SizeBinName(b, report.min_pixels);
    const SizeBinCounts& bin = e.by_size[b];
    for (const auto& [state, c] : {std::pair{"perched", &bin.perched}, {"flying", &bin.flying}}) {
      if (c->truths == 0) continue;
      const double n = static_cast<double>(c->truths);
      const MissCounts& m = c->misses;
      out += fmt::format("{:<19} {:>8} {:>7.3f} {:>7.3f} {:>7.3f} {:>8.3f} {:>9.3f}\n",
                         fmt::format("{} {}", state, range), c->truths, c->recall(),
                         m.unseen / n, m.merged / n, m.fragment / n, m.oversized / n);
    }
  }
  if (bird_views > 0) {
    std::vector<const BirdViewCounts*> worst;
    for (const auto& c : e.per_bird_view) worst.push_back(&c);
    std::stable_sort(worst.begin(), worst.end(), [](const auto* a, const auto* b) {
      return a->misses.total() > b->misses.total();
    });
    worst.resize(std::min<std::size_t>(worst.size(), bird_views));
    out += fmt::format("the {} bird-views with the most misses (the reasons as shares of the "
                       "bird-view's truths):\n",
                       worst.size());
    out += fmt::format("{:<8} {:>4} {:>7} {:>7} {:>7} {:>6} {:>6} {:>6} {:>8} {:>9}\n", "view",
                       "bird", "truths", "perched", "mean px", "recall", "unseen", "merged",
                       "fragment", "oversized");
    for (const BirdViewCounts* c : worst) {
      const double n = static_cast<double>(c->truths);
      const MissCounts& m = c->misses;
      out += fmt::format(
          "{:<8} {:>4} {:>7} {:>7.2f} {:>7.0f} {:>6.3f} {:>6.3f} {:>6.3f} {:>8.3f} {:>9.3f}\n",
          report.cameras[c->view], c->bird, c->truths, c->perched / n, c->visible_pixels / n,
          c->found / n, m.unseen / n, m.merged / n, m.fragment / n, m.oversized / n);
    }
  }
  if (e.ignored_masks > 0) {
    out += fmt::format("{} masks on birds below --min-pixels were not scored\n", e.ignored_masks);
  }
  return out;
}

std::string DetectionEvalJson(const DetectionEvalReport& report,
                              const DetectionEvalOptions& options) {
  const DetectionEvaluation& e = report.evaluation;
  nlohmann::json json = {{"overall", CountsJson(e.overall)},
                         {"perched", CountsJson(e.perched)},
                         {"flying", CountsJson(e.flying)},
                         {"per_view", nlohmann::json::array()},
                         {"frames", report.frames},
                         {"ignored_masks", e.ignored_masks},
                         {"iou", options.iou},
                         {"min_pixels", options.min_pixels},
                         {"sources", options.sources},
                         {"join_shadows", options.join_shadows}};
  for (std::size_t v = 0; v < report.cameras.size(); ++v) {
    nlohmann::json view = CountsJson(e.per_view[v]);
    view["camera"] = report.cameras[v];
    json["per_view"].push_back(std::move(view));
  }
  json["per_bird_view"] = nlohmann::json::array();
  for (const BirdViewCounts& c : e.per_bird_view) {
    const double n = static_cast<double>(c.truths);
    json["per_bird_view"].push_back({{"camera", report.cameras[c.view]},
                                     {"bird", c.bird},
                                     {"truths", c.truths},
                                     {"perched", c.perched},
                                     {"found", c.found},
                                     {"recall", c.found / n},
                                     {"mean_visible_pixels", c.visible_pixels / n},
                                     {"misses", MissesJson(c.misses)}});
  }
  json["by_size"] = nlohmann::json::array();
  for (int b = 0; b < kSizeBins; ++b) {
    json["by_size"].push_back(
        {{"min_pixels", SizeBinLow(b, options.min_pixels)},
         {"max_pixels", b + 1 < kSizeBins ? nlohmann::json(kSizeBinEdges[b] - 1) : nullptr},
         {"perched", CountsJson(e.by_size[b].perched)},
         {"flying", CountsJson(e.by_size[b].flying)}});
  }
  return json.dump(2) + "\n";
}

}  // namespace aviary
