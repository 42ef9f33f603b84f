// InstancesFromMaps, InstancesFromCentres: the post-processing of the network's maps (no
// libtorch here).
#include <limits>
#include <opencv2/imgproc.hpp>

#include "aviary/detect/learned/learned_segmenter.h"
#include "aviary/util/error.h"

namespace aviary {

namespace {

// Run-length instance masks of a label image (CV_32S, 0: no instance, 1..labels-1), each
// scored by the mean bird probability over its pixels; those under min_area are dropped.
std::vector<InstanceMask> MasksFromLabels(const cv::Mat& label_image, int labels,
                                          const cv::Mat& bird, const LearnedModelInfo& info,
                                          camera_t camera, frame_t frame) {
  std::vector<InstanceMask> masks(labels);
  std::vector<double> score_sum(labels, 0);
  for (int r = 0; r < bird.rows; ++r) {
    const int* l = label_image.ptr<int>(r);
    const float* p = bird.ptr<float>(r);
    int run_label = 0, run_begin = 0;
    for (int col = 0; col <= bird.cols; ++col) {
      const int label = col < bird.cols ? l[col] : 0;
      if (label != 0) score_sum[label] += p[col];
      if (label != run_label) {
        if (run_label != 0) masks[run_label].runs.push_back({r, run_begin, col});
        run_label = label;
        run_begin = col;
      }
    }
  }
  std::vector<InstanceMask> out;
  for (int k = 1; k < labels; ++k) {
    InstanceMask& mask = masks[k];
    const int area = mask.area();
    if (area < std::max(1, info.min_area)) continue;
    mask.camera = camera;
    mask.frame = frame;
    mask.source = InstanceMask::kCnn;
    mask.score = static_cast<float>(std::clamp(score_sum[k] / area, 0.0, 1.0));
    out.push_back(std::move(mask));
  }
  return out;
}

}  // namespace

std::vector<InstanceMask> InstancesFromMaps(const cv::Mat& bird, const cv::Mat& core,
                                            const LearnedModelInfo& info, camera_t camera,
                                            frame_t frame) {
  AVIARY_CHECK(bird.type() == CV_32F && core.type() == CV_32F && bird.size() == core.size());
  const cv::Mat bird_mask = bird > info.threshold;
  const cv::Mat core_mask = (core > info.core_threshold) & bird_mask;
  cv::Mat core_labels, bird_labels;
  const int cores = cv::connectedComponents(core_mask, core_labels, 8, CV_32S);
  const int components = cv::connectedComponents(bird_mask, bird_labels, 8, CV_32S);

  // Nearest seed of every pixel: distanceTransform's label of the nearest zero pixel of
  // (not core), one label per core pixel, mapped back to the core's component.
  cv::Mat nearest;
  std::vector<int> seed_of_label;
  if (cores > 1) {
    cv::Mat distance;
    cv::distanceTransform(~core_mask, distance, nearest, cv::DIST_L2, cv::DIST_MASK_5,
                          cv::DIST_LABEL_PIXEL);
    for (int r = 0; r < core_mask.rows; ++r) {
      const int* c = core_labels.ptr<int>(r);
      const int* n = nearest.ptr<int>(r);
      for (int col = 0; col < core_mask.cols; ++col) {
        if (c[col] == 0) continue;
        if (n[col] >= static_cast<int>(seed_of_label.size())) seed_of_label.resize(n[col] + 1, 0);
        seed_of_label[n[col]] = c[col];
      }
    }
  }
  // Bird components that hold a seed; the others become instances of their own, labelled
  // after the seeds.
  std::vector<int> own_label(components, 0);
  for (int r = 0; r < core_mask.rows; ++r) {
    const int* c = core_labels.ptr<int>(r);
    const int* b = bird_labels.ptr<int>(r);
    for (int col = 0; col < core_mask.cols; ++col) {
      if (c[col] != 0) own_label[b[col]] = -1;
    }
  }
  int labels = cores;
  for (int k = 1; k < components; ++k) {
    if (own_label[k] == 0) own_label[k] = labels++;
  }

  cv::Mat label_image = cv::Mat::zeros(bird.size(), CV_32S);
  for (int r = 0; r < bird.rows; ++r) {
    const int* b = bird_labels.ptr<int>(r);
    const int* n = cores > 1 ? nearest.ptr<int>(r) : nullptr;
    int* out = label_image.ptr<int>(r);
    for (int col = 0; col < bird.cols; ++col) {
      if (b[col] == 0) continue;
      out[col] = own_label[b[col]] > 0 ? own_label[b[col]] : seed_of_label[n[col]];
      AVIARY_CHECK(out[col] > 0);
    }
  }
  return MasksFromLabels(label_image, labels, bird, info, camera, frame);
}

std::vector<InstanceMask> InstancesFromCentres(const LearnedMaps& maps,
                                               const LearnedModelInfo& info, camera_t camera,
                                               frame_t frame) {
  const cv::Mat& bird = maps.bird;
  const cv::Mat& heat = maps.core;
  AVIARY_CHECK(bird.type() == CV_32F && heat.type() == CV_32F && bird.size() == heat.size());
  const bool offsets = !maps.offset_x.empty();
  if (offsets) {
    AVIARY_CHECK(maps.offset_x.type() == CV_32F && maps.offset_y.type() == CV_32F &&
                 maps.offset_x.size() == bird.size() && maps.offset_y.size() == bird.size());
  }
  const cv::Mat bird_mask = bird > info.threshold;
  cv::Mat bird_labels;
  const int components = cv::connectedComponents(bird_mask, bird_labels, 8, CV_32S);

  // Seeds: pixels equal to the maximum of their window, above the threshold, on a bird pixel;
  // touching seed pixels (a plateau) are one seed at their centroid.
  const int r = std::max(1, maps.peak_radius);
  cv::Mat window_max;
  cv::dilate(heat, window_max,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1)));
  const cv::Mat peak_mask = (heat >= window_max) & (heat > info.core_threshold) & bird_mask;
  cv::Mat peak_labels, peak_stats, peak_centroids;
  const int peaks = cv::connectedComponentsWithStats(peak_mask, peak_labels, peak_stats,
                                                     peak_centroids, 8, CV_32S);
  // Seeds per bird component (a plateau lies inside one component: it is connected and on
  // bird pixels).
  std::vector<std::vector<int>> seeds_of(components);
  for (int p = 1; p < peaks; ++p) {
    const int x = peak_stats.at<int>(p, cv::CC_STAT_LEFT),
              y = peak_stats.at<int>(p, cv::CC_STAT_TOP);
    // Any pixel of the plateau names its component: find one in its bounding box.
    int component = 0;
    for (int yy = y; yy < y + peak_stats.at<int>(p, cv::CC_STAT_HEIGHT) && !component; ++yy) {
      for (int xx = x; xx < x + peak_stats.at<int>(p, cv::CC_STAT_WIDTH); ++xx) {
        if (peak_labels.at<int>(yy, xx) == p) {
          component = bird_labels.at<int>(yy, xx);
          break;
        }
      }
    }
    AVIARY_CHECK(component > 0);
    seeds_of[component].push_back(p);
  }
  // Instance labels: a component with no seed or one is one instance; one with k seeds, k.
  std::vector<int> first_label(components, 0);
  int labels = 1;
  for (int k = 1; k < components; ++k) {
    first_label[k] = labels;
    labels += std::max<int>(1, static_cast<int>(seeds_of[k].size()));
  }
  cv::Mat label_image = cv::Mat::zeros(bird.size(), CV_32S);
  for (int row = 0; row < bird.rows; ++row) {
    const int* b = bird_labels.ptr<int>(row);
    const float* dx = offsets ? maps.offset_x.ptr<float>(row) : nullptr;
    const float* dy = offsets ? maps.offset_y.ptr<float>(row) : nullptr;
    int* out = label_image.ptr<int>(row);
    for (int col = 0; col < bird.cols; ++col) {
      if (b[col] == 0) continue;
      const auto& seeds = seeds_of[b[col]];
      int label = first_label[b[col]];
      if (seeds.size() > 1) {
        // The seed nearest to where this pixel's offset points.
        const double x = col + (offsets ? dx[col] : 0.0), y = row + (offsets ? dy[col] : 0.0);
        double best = std::numeric_limits<double>::max();
        for (std::size_t s = 0; s < seeds.size(); ++s) {
          const double ex = peak_centroids.at<double>(seeds[s], 0) - x;
          const double ey = peak_centroids.at<double>(seeds[s], 1) - y;
          if (ex * ex + ey * ey < best) {
            best = ex * ex + ey * ey;
            label = first_label[b[col]] + static_cast<int>(s);
          }
        }
      }
      out[col] = label;
    }
  }
  return MasksFromLabels(label_image, labels, bird, info, camera, frame);
}

}  // namespace aviary
