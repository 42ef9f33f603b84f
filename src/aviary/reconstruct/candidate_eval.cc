#include "aviary/reconstruct/candidate_eval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Core>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "aviary/io/instance_io.h"
#include "aviary/reconstruct/candidates.h"
#include "aviary/util/csv.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

struct TruthBird {
  int bird = 0;
  Eigen::Vector3d centre;
  bool flying = false;
};

std::map<long, std::vector<TruthBird>> ReadTruth(const fs::path& path) {
  if (!fs::exists(path)) {
    ThrowInput("{} does not exist: eval candidates needs a simulated dataset's truth", path.string());
  }
  CsvReader csv(path, {"frame", "bird_id", "head_x", "head_y", "head_z", "tail_x", "tail_y",
                       "tail_z", "state"});
  int col[9];
  const char* names[] = {"frame", "bird_id", "head_x", "head_y", "head_z", "tail_x", "tail_y", "tail_z", "state"};
  for (int k = 0; k < 9; ++k) col[k] = csv.Column(names[k]);
  std::map<long, std::vector<TruthBird>> out;
  while (csv.Next()) {
    TruthBird b;
    b.bird = static_cast<int>(csv.Int(col[1]));
    const Eigen::Vector3d head(csv.Double(col[2]), csv.Double(col[3]), csv.Double(col[4]));
    const Eigen::Vector3d tail(csv.Double(col[5]), csv.Double(col[6]), csv.Double(col[7]));
    b.centre = 0.5 * (head + tail);
    const std::string_view state = csv.Text(col[8]);
    if (state == "flying") {
      b.flying = true;
    } else if (state != "perched" && state != "hopping" && state != "floor") {
      ThrowInput("{}unknown state '{}' (perched, hopping, floor or flying)", csv.Where(), state);
    }
    out[csv.Int(col[0])].push_back(b);
  }
  return out;
}

// The index of the candidate nearest to `x` (the first of equals; -1: none).
int NearestCandidate(const std::vector<Candidate>& cs, const Eigen::Vector3d& x) {
  double best = std::numeric_limits<double>::infinity();
  int best_c = -1;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    const double d = (cs[k].position_in_world - x).norm();
    if (d < best) {
      best = d;
      best_c = static_cast<int>(k);
    }
  }
  return best_c;
}

}  // namespace

void CandidateEvalOptions::Check() const {
  if (min_pixels < 1) ThrowInput("--min-pixels is {}; expected >= 1", min_pixels);
  if (min_views < 1) ThrowInput("--min-views is {}; expected >= 1", min_views);
  if (!(match_radius > 0) || !std::isfinite(match_radius)) {
    ThrowInput("--match-radius is {}; expected > 0", match_radius);
  }
}

CandidateEvalReport EvaluateCandidates(const fs::path& dataset, const fs::path& candidates,
                                       const CandidateEvalOptions& options) {
  options.Check();
  if (!fs::is_directory(dataset)) ThrowInput("{}: dataset directory does not exist", dataset.string());
  const fs::path instances = dataset / "truth" / "instances";
  if (!fs::is_directory(instances)) {
    ThrowInput("{} does not exist: the dataset has no truth instance maps (simulated with "
               "--no-render?)",
               instances.string());
  }
  const std::vector<std::string> cameras = InstanceFileCameras(instances);
  if (cameras.empty()) ThrowInput("{}: no .inst files", instances.string());
  std::vector<InstanceReader> readers;
  for (const auto& c : cameras) readers.emplace_back(InstanceFilePath(instances, c));
  const auto truth = ReadTruth(dataset / "truth" / "trajectories.csv");

  CandidatesReader reader(candidates);
  CandidateEvalReport report;
  std::vector<long> next(readers.size(), 0);
  cv::Mat ids;
  CandidateFrame frame;
  std::vector<int> views_seeing(256);
  std::vector<int> pixels(256);
  while (reader.Read(&frame)) {
    const long f = frame.frame.value();
    std::fill(views_seeing.begin(), views_seeing.end(), 0);
    for (std::size_t v = 0; v < readers.size(); ++v) {
      if (f >= readers[v].frame_count()) {
        ThrowInput("{}: frame {} is beyond the {} frames of {}", candidates.string(), f,
                   readers[v].frame_count(), InstanceFilePath(instances, cameras[v]).string());
      }
      while (next[v] <= f) {
        AVIARY_CHECK(readers[v].Read(&ids));
        ++next[v];
      }
      std::fill(pixels.begin(), pixels.end(), 0);
      for (int r = 0; r < ids.rows; ++r) {
        const std::uint8_t* row = ids.ptr<std::uint8_t>(r);
        for (int c = 0; c < ids.cols; ++c) ++pixels[row[c]];
      }
      for (int id = 1; id < 256; ++id) views_seeing[id] += pixels[id] >= options.min_pixels;
    }
    const auto it = truth.find(f);
    static const std::vector<TruthBird> kNone;
    const std::vector<TruthBird>& birds = it == truth.end() ? kNone : it->second;
    const auto& cs = frame.candidates;
    ++report.frames;
    report.candidates += static_cast<long>(cs.size());
    // Ghosts: no present bird within the radius. Duplicates: a present bird within it, but
    // every such bird has another candidate nearer (the nearest candidate of no bird).
    std::vector<char> near(cs.size(), 0), nearest_of_some(cs.size(), 0);
    for (std::size_t k = 0; k < cs.size(); ++k) {
      for (const TruthBird& b : birds) {
        if ((cs[k].position_in_world - b.centre).norm() <= options.match_radius) near[k] = 1;
      }
      report.ghosts += !near[k];
    }
    std::vector<int> claimed(cs.size(), 0);
    for (const TruthBird& b : birds) {
      const int best_c = NearestCandidate(cs, b.centre);
      const double best = best_c < 0 ? std::numeric_limits<double>::infinity()
                                     : (cs[best_c].position_in_world - b.centre).norm();
      const bool within = best_c >= 0 && best <= options.match_radius;
      if (within) nearest_of_some[best_c] = 1;  // every present bird, scored or not
      if (b.bird + 1 >= 256 || views_seeing[b.bird + 1] < options.min_views) continue;
      if (within) ++claimed[best_c];
      if (static_cast<std::size_t>(b.bird) >= report.per_bird.size()) {
        report.per_bird.resize(b.bird + 1);
      }
      BirdRecall& bird = report.per_bird[b.bird];
      bird.views_seeing += views_seeing[b.bird + 1];
      bird.perched += !b.flying;
      for (RecallCounts* counts :
           {&report.all, b.flying ? &report.flying : &report.perched, &bird.counts}) {
        ++counts->birds;
        counts->within_005 += best <= 0.05;
        counts->within_010 += best <= 0.1;
      }
    }
    for (int n : claimed) report.merges += n >= 2;
    for (std::size_t k = 0; k < cs.size(); ++k) {
      report.duplicates += near[k] && !nearest_of_some[k];
    }
  }
  return report;
}

std::string CandidateEvalTable(const CandidateEvalReport& r, bool per_bird) {
  std::string out = fmt::format(
      "{} frames, {} candidates ({:.2f} per frame); birds scored where >= 2 views see them\n",
      r.frames, r.candidates, r.frames ? double(r.candidates) / r.frames : 0.0);
  out += fmt::format("{:<10} {:>10} {:>12} {:>11}\n", "", "birds", "recall@0.05", "recall@0.1");
  const auto row = [&](const char* name, const RecallCounts& c) {
    out += fmt::format("{:<10} {:>10} {:>12.3f} {:>11.3f}\n", name, c.birds, c.recall_005(),
                       c.recall_010());
  };
  row("overall", r.all);
  row("perched", r.perched);
  row("flying", r.flying);
  out += fmt::format(
      "ghosts per frame {:.3f}, merges per frame {:.3f}, duplicates per frame {:.3f}\n",
      r.ghosts_per_frame(), r.merges_per_frame(), r.duplicates_per_frame());
  if (per_bird) {
    out += fmt::format("{:<6} {:>8} {:>8} {:>12} {:>11} {:>11}\n", "bird", "frames", "perched",
                       "recall@0.05", "recall@0.1", "mean views");
    for (std::size_t b = 0; b < r.per_bird.size(); ++b) {
      const BirdRecall& bird = r.per_bird[b];
      if (bird.counts.birds == 0) continue;
      const double n = static_cast<double>(bird.counts.birds);
      out += fmt::format("{:<6} {:>8} {:>8.2f} {:>12.3f} {:>11.3f} {:>11.2f}\n", b,
                         bird.counts.birds, bird.perched / n, bird.counts.recall_005(),
                         bird.counts.recall_010(), bird.views_seeing / n);
    }
  }
  return out;
}

std::string CandidateEvalJson(const CandidateEvalReport& r, const CandidateEvalOptions& options) {
  const auto counts = [](const RecallCounts& c) {
    return nlohmann::json{{"recall_0.05", c.recall_005()}, {"recall_0.1", c.recall_010()}, {"birds", c.birds}};
  };
  nlohmann::json j = {{"recall_0.05", r.all.recall_005()},
                      {"recall_0.1", r.all.recall_010()},
                      {"ghosts_per_frame", r.ghosts_per_frame()},
                      {"merges_per_frame", r.merges_per_frame()},
                      {"duplicates_per_frame", r.duplicates_per_frame()},
                      {"frames", r.frames},
                      {"candidates", r.candidates},
                      {"birds", r.all.birds},
                      {"ghosts", r.ghosts},
                      {"merges", r.merges},
                      {"duplicates", r.duplicates},
                      {"perched", counts(r.perched)},
                      {"flying", counts(r.flying)},
                      {"min_pixels", options.min_pixels},
                      {"min_views", options.min_views},
                      {"match_radius", options.match_radius},
                      {"per_bird", nlohmann::json::array()}};
  for (std::size_t b = 0; b < r.per_bird.size(); ++b) {
    const BirdRecall& bird = r.per_bird[b];
    if (bird.counts.birds == 0) continue;
    nlohmann::json row = counts(bird.counts);
    row["bird"] = b;
    row["mean_views_seeing"] = double(bird.views_seeing) / bird.counts.birds;
    row["perched"] = bird.perched;
    j["per_bird"].push_back(std::move(row));
  }
  return j.dump(2) + "\n";
}

}  // namespace aviary
