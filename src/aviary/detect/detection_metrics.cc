#include "aviary/detect/detection_metrics.h"

#include <algorithm>
#include <array>
#include <tuple>

#include "aviary/util/error.h"

namespace aviary {

void DetectionEvalOptions::Check() const {
  if (!(iou > 0 && iou <= 1)) ThrowInput("--iou must be in (0, 1] (got {})", iou);
  if (min_pixels < 1) ThrowInput("--min-pixels must be >= 1 (got {})", min_pixels);
  ScoredSources();
}

std::array<bool, std::size(kMaskSources)> DetectionEvalOptions::ScoredSources() const {
  std::array<bool, std::size(kMaskSources)> scored{};
  // Every comma-separated name (an empty list is one empty name) must be a source.
  for (std::size_t begin = 0; begin <= sources.size();) {
    const std::size_t end = std::min(sources.find(',', begin), sources.size());
    const std::string name = sources.substr(begin, end - begin);
    const auto source = ParseMaskSource(name);
    if (!source) {
      ThrowInput("--sources {}: '{}' is not a mask source (motion, cnn, shadow, held)", sources, name);
    }
    scored[*source] = true;
    begin = end + 1;
  }
  return scored;
}

int SizeBin(long visible_pixels) {
  return static_cast<int>(
      std::upper_bound(kSizeBinEdges.begin(), kSizeBinEdges.end(), visible_pixels) -
      kSizeBinEdges.begin());
}

MissCounts& MissCounts::operator+=(const MissCounts& other) {
  unseen += other.unseen;
  taken += other.taken;
  merged += other.merged;
  fragment += other.fragment;
  oversized += other.oversized;
  return *this;
}

DetectionCounts& DetectionCounts::operator+=(const DetectionCounts& other) {
  misses += other.misses;
  truths += other.truths;
  found += other.found;
  masks += other.masks;
  matched += other.matched;
  return *this;
}

MaskOverlap OverlapWithInstances(const InstanceMask& mask, const cv::Mat& ids) {
  AVIARY_CHECK(ids.type() == CV_8UC1);
  std::array<long, 256> counts{};
  MaskOverlap overlap;
  const int s = mask.step;
  for (const auto& run : mask.runs) {
    AVIARY_CHECK(run.row >= 0 && run.row < ids.rows && run.col_end <= ids.cols);
    const int row_end = std::min(ids.rows, run.row + s);
    for (int r = run.row; r < row_end; ++r) {
      const std::uint8_t* row = ids.ptr<std::uint8_t>(r);
      // Kept pixels of a subsampled mask are single-pixel runs standing for s x s blocks;
      // a dense mask (s = 1) is its runs.
      const int col_end = std::min(ids.cols, s == 1 ? run.col_end : run.col_begin + s);
      for (int c = run.col_begin; c < col_end; ++c) ++counts[row[c]];
      overlap.area += col_end - run.col_begin;
    }
  }
  for (int id = 1; id < 256; ++id) {
    if (counts[id] > 0) overlap.by_id.emplace_back(id, counts[id]);
  }
  return overlap;
}

DetectionEvaluator::DetectionEvaluator(const DetectionEvalOptions& options, int views)
    : options_(options) {
  options_.Check();
  result_.per_view.resize(views);
}

BirdViewCounts& DetectionEvaluator::BirdView(int view, int bird) {
  auto& all = result_.per_bird_view;
  const auto it = std::lower_bound(all.begin(), all.end(), std::pair{view, bird},
                                   [](const BirdViewCounts& c, const std::pair<int, int>& key) {
                                     return std::pair{c.view, c.bird} < key;
                                   });
  if (it != all.end() && it->view == view && it->bird == bird) return *it;
  return *all.insert(it, BirdViewCounts{.view = view, .bird = bird});
}

void DetectionEvaluator::Add(int view, const cv::Mat& ids, const std::vector<InstanceMask>& masks,
                             const std::function<BirdState(int bird)>& state) {
  AVIARY_CHECK(view >= 0 && view < static_cast<int>(result_.per_view.size()));
  AVIARY_CHECK(ids.type() == CV_8UC1);
  std::array<long, 256> truth_area{};
  for (int r = 0; r < ids.rows; ++r) {
    const std::uint8_t* row = ids.ptr<std::uint8_t>(r);
    for (int c = 0; c < ids.cols; ++c) ++truth_area[row[c]];
  }
  std::array<BirdState, 256> state_of{};  // asked once per bird of the map
  for (int id = 1; id < 256; ++id) {
    if (truth_area[id] > 0) state_of[id] = state(id - 1);
  }
  auto counts_of = [&](int id) -> DetectionCounts& {
    return state_of[id] == BirdState::kPerched ? result_.perched : result_.flying;
  };
  auto size_counts_of = [&](int id) -> DetectionCounts& {
    SizeBinCounts& bin = result_.by_size[SizeBin(truth_area[id])];
    return state_of[id] == BirdState::kPerched ? bin.perched : bin.flying;
  };
  DetectionCounts& per_view = result_.per_view[view];
  for (int id = 1; id < 256; ++id) {
    if (truth_area[id] >= options_.min_pixels) {
      ++counts_of(id).truths;
      ++size_counts_of(id).truths;
      BirdViewCounts& bird_view = BirdView(view, id - 1);
      ++bird_view.truths;
      bird_view.perched += state_of[id] == BirdState::kPerched;
      bird_view.visible_pixels += truth_area[id];
      ++per_view.truths;
      ++result_.overall.truths;
    }
  }

  // Candidate pairs (IoU, mask, id), best first.
  std::vector<std::tuple<double, int, int>> pairs;
  std::vector<int> most_overlapped(masks.size(), 0);  // id a mask overlaps most, 0 = none
  // Per bird, the mask that overlaps it most (the first of equal overlaps), for the misses:
  // its overlap with the bird, its pixels on other birds and its area.
  std::array<long, 256> best_on_bird{}, best_on_others{}, best_area{};
  for (std::size_t m = 0; m < masks.size(); ++m) {
    const MaskOverlap overlap = OverlapWithInstances(masks[m], ids);
    long on_birds = 0;
    for (const auto& [id, pixels] : overlap.by_id) on_birds += pixels;
    for (const auto& [id, pixels] : overlap.by_id) {
      if (pixels > best_on_bird[id]) {
        best_on_bird[id] = pixels;
        best_on_others[id] = on_birds - pixels;
        best_area[id] = overlap.area;
      }
    }
    long best = 0;
    for (const auto& [id, pixels] : overlap.by_id) {
      if (pixels > best) {
        best = pixels;
        most_overlapped[m] = id;
      }
      if (truth_area[id] < options_.min_pixels) continue;
      const double iou = double(pixels) / double(overlap.area + truth_area[id] - pixels);
      if (iou >= options_.iou) pairs.emplace_back(iou, static_cast<int>(m), id);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) {
    return std::get<0>(a) != std::get<0>(b) ? std::get<0>(a) > std::get<0>(b) : a < b;
  });
  std::vector<int> match(masks.size(), 0);
  std::array<bool, 256> id_taken{};
  for (const auto& [iou, m, id] : pairs) {
    if (match[m] != 0 || id_taken[id]) continue;
    match[m] = id;
    id_taken[id] = true;
  }

  // Each missed bird, by the mask that overlaps it most.
  for (int id = 1; id < 256; ++id) {
    if (truth_area[id] < options_.min_pixels) continue;
    if (id_taken[id]) {
      ++BirdView(view, id - 1).found;
      continue;
    }
    const long best = best_on_bird[id], others = best_on_others[id], mask_area = best_area[id];
    const double area = static_cast<double>(truth_area[id]);
    const double iou = best / (mask_area + area - best);  // 0 where no mask overlaps
    MissCounts* misses[] = {&counts_of(id).misses, &size_counts_of(id).misses,
                            &BirdView(view, id - 1).misses, &per_view.misses,
                            &result_.overall.misses};
    for (MissCounts* miss : misses) {
      if (best < 0.1 * area) {
        ++miss->unseen;
      } else if (iou >= options_.iou) {
        ++miss->taken;
      } else if (others >= 0.2 * mask_area) {
        ++miss->merged;
      } else if (best < 0.5 * area) {
        ++miss->fragment;
      } else {
        ++miss->oversized;
      }
    }
  }

  ++result_.view_frames;
  for (std::size_t m = 0; m < masks.size(); ++m) {
    const int id = match[m] != 0 ? match[m] : most_overlapped[m];
    if (match[m] == 0 && id != 0 && truth_area[id] < options_.min_pixels) {
      ++result_.ignored_masks;
      continue;
    }
    const bool matched = match[m] != 0;
    for (DetectionCounts* counts : {&result_.overall, &per_view}) {
      ++counts->masks;
      counts->matched += matched;
      counts->found += matched;
    }
    if (id != 0) {
      for (DetectionCounts* counts : {&counts_of(id), &size_counts_of(id)}) {
        ++counts->masks;
        counts->matched += matched;
        counts->found += matched;
      }
    }
  }
}

}  // namespace aviary
