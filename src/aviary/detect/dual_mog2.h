// One adaptive Gaussian-mixture background model (Zivkovic 2004, 2006: OpenCV's MOG2) that
// classifies every pixel at two foreground thresholds in the same pass.
//
// Why by hand: the detector's hysteresis (MotionDetectorOptions::weak_var_threshold) needs
// MOG2's foreground at a strict and at a weak threshold. In MOG2 the threshold (varThreshold,
// Tb) decides only the pixel's label; how the mixture learns depends on the generation
// threshold (varThresholdGen, Tg), the background ratio and the learning rate, which the two
// models share. Two cv::BackgroundSubtractorMOG2 therefore hold the same mixture, updated
// twice per frame, in twice the memory (5 modes x 5 floats per pixel and model: 58 MB per
// 960x600 colour view). OpenCV exposes neither the mixture nor the per-pixel distances, so
// the one update with both labels is written here. It follows OpenCV 4's CPU update rule
// step for step (mode order, pruning, renormalisation, the shadow test of Prati et al. 2003)
// with OpenCV's default parameters, so that each label equals the one a
// cv::BackgroundSubtractorMOG2 with that threshold gives (tested pixel for pixel on real
// video, dual_mog2_test.cc). Where the CPU has AVX2 the update runs on eight neighbouring
// pixels at once, with the same float operations in the same order, so the labels are the
// same bits either way (both paths are tested against OpenCV): about twice as fast as the
// scalar update and as OpenCV's one MOG2 (1.9-2.4x measured, docs/detect.md "Cost").
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aviary/detect/masks.h"

namespace aviary {

class DualThresholdMog2 {
 public:
  // history and the two thresholds (squared Mahalanobis distances, weak <= strict) as
  // cv::createBackgroundSubtractorMOG2's history and varThreshold; shadows labelled 127 when
  // detect_shadows, as MOG2 does.
  DualThresholdMog2(int history, double strict_threshold, double weak_threshold,
                    bool detect_shadows);

  // Updates the model with a CV_8UC1 or CV_8UC3 frame and writes both labels (CV_8UC1: 0
  // background, 127 shadow, 255 foreground). learning_rate < 0: MOG2's automatic rate,
  // 1 / min(2 * frames seen, history); 1 or a change of size or type starts a new model.
  void Apply(const cv::Mat& image, double learning_rate, cv::Mat* strict, cv::Mat* weak);

  // The strongest mode's mean, rounded, at every pixel of `box` (inside the model's frame), as
  // an image of the frames' type: what the model takes for the background there. Empty
  // before the first frame.
  void StrongestMeans(const cv::Rect& box, cv::Mat* out) const;
  // Forgets the mixture at the pixels of `runs` (inside the model's frame) and starts it
  // again from `image` (the frame last applied) there, as MOG2 does on its first frame: one
  // mode of weight 1 at the pixel's value, with the initial variance. The next frame labels
  // them background where they keep that value (MotionDetectorOptions::ghost_still_frames).
  void Restart(const std::vector<MaskRun>& runs, const cv::Mat& image);

  // Whether this CPU runs the eight-pixel AVX2 update (checked once, at run time), and whether
  // this model uses it (by default where the CPU has it). The two paths give the same bits
  // (the same float operations in the same order, no fused multiply-adds): tests and the
  // benchmark switch it off to compare.
  static bool VectorisedAvailable();
  void set_vectorised(bool on) { vectorised_ = on && VectorisedAvailable(); }
  bool vectorised() const { return vectorised_; }

 private:
  void Initialize(const cv::Mat& image);
  template <int channels>
  void UpdateRows(const cv::Mat& image, int row_begin, int row_end, float alpha, float prune,
                  cv::Mat* strict, cv::Mat* weak);

  int history_;
  float strict_, weak_;
  bool detect_shadows_;
  bool vectorised_;
  long frames_ = 0;
  cv::Size size_;
  int type_ = -1;
  // The mixture as planes of floats, one per mode and field: for mode m (strongest first) the
  // plane of every pixel's weight, then of its variance, then one per channel of its mean
  // (plane (m * (2 + channels) + field) * pixels + pixel). Planes, not a struct per mode, so
  // that eight neighbouring pixels' same field is one vector load.
  std::vector<float> model_;
  std::vector<std::uint8_t> used_;  // modes in use per pixel
  cv::Mat channels_[3];             // a colour frame split into its channels (vector loads)
};

}  // namespace aviary
