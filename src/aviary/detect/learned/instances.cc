// InstancesFromMaps: the post-processing of the network's two maps (no libtorch here).
#include <opencv2/imgproc.hpp>

#include "aviary/detect/learned/learned_segmenter.h"
#include "aviary/util/error.h"

namespace aviary {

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

  std::vector<InstanceMask> masks(labels);
  std::vector<double> score_sum(labels, 0);
  for (int r = 0; r < bird.rows; ++r) {
    const int* b = bird_labels.ptr<int>(r);
    const float* p = bird.ptr<float>(r);
    const int* n = cores > 1 ? nearest.ptr<int>(r) : nullptr;
    int run_label = 0, run_begin = 0;
    for (int col = 0; col <= bird.cols; ++col) {
      int label = 0;
      if (col < bird.cols && b[col] != 0) {
        label = own_label[b[col]] > 0 ? own_label[b[col]] : seed_of_label[n[col]];
        AVIARY_CHECK(label > 0);
        score_sum[label] += p[col];
      }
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

}  // namespace aviary
