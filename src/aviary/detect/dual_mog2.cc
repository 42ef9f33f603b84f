#include "aviary/detect/dual_mog2.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "aviary/util/error.h"

namespace aviary {
namespace {

// OpenCV's defaults for MOG2 (the parameters the detector leaves as they are).
constexpr int kModes = 5;                  // nmixtures
constexpr float kBackgroundRatio = 0.9f;   // TB: weight share of the modes that are background
constexpr float kGenerateThreshold = 9.f;  // Tg: a sample within it updates a mode
constexpr float kVarianceInit = 15.f;
constexpr float kVarianceMin = 4.f;
constexpr float kVarianceMax = 5 * kVarianceInit;
constexpr float kComplexityPrior = 0.05f;  // CT: prunes modes with too little support
constexpr float kShadowTau = 0.5f;         // a shadow is at most this much darker
constexpr std::uint8_t kShadowValue = 127;

// Prati et al.'s test, as MOG2 makes it: the pixel is a darker version (brightness ratio a in
// [tau, 1]) of one of the background modes with small colour distortion for threshold tb.
// `mode(m)` is the pixel's m-th mode.
template <int channels, typename ModeAt>
bool IsShadow(const float* data, int modes, const ModeAt& mode, float tb) {
  float weight_sum = 0;
  for (int m = 0; m < modes; ++m) {
    const auto& g = mode(m);
    float numerator = 0, denominator = 0;
    for (int c = 0; c < channels; ++c) {
      numerator += data[c] * g.mean[c];
      denominator += g.mean[c] * g.mean[c];
    }
    if (denominator == 0) return false;
    if (numerator <= denominator && numerator >= kShadowTau * denominator) {
      const float a = numerator / denominator;
      float distortion = 0;
      for (int c = 0; c < channels; ++c) {
        const float d = a * g.mean[c] - data[c];
        distortion += d * d;
      }
      if (distortion < tb * g.variance * a * a) return true;
    }
    weight_sum += g.weight;
    if (weight_sum > kBackgroundRatio) return false;
  }
  return false;
}

}  // namespace

DualThresholdMog2::DualThresholdMog2(int history, double strict_threshold,
                                     double weak_threshold, bool detect_shadows)
    : history_(history),
      strict_(static_cast<float>(strict_threshold)),
      weak_(static_cast<float>(weak_threshold)),
      detect_shadows_(detect_shadows) {
  AVIARY_CHECK(history >= 1 && weak_threshold > 0 && weak_threshold < strict_threshold);
}

void DualThresholdMog2::Initialize(const cv::Mat& image) {
  size_ = image.size();
  type_ = image.type();
  frames_ = 0;
  const std::size_t pixels = image.total();
  grey_.clear();
  colour_.clear();
  if (image.channels() == 3) {
    colour_.assign(pixels * kModes, Mode<3>{});
  } else {
    grey_.assign(pixels * kModes, Mode<1>{});
  }
  used_.assign(pixels, 0);
}

void DualThresholdMog2::Apply(const cv::Mat& image, double learning_rate, cv::Mat* strict,
                              cv::Mat* weak) {
  AVIARY_CHECK(image.type() == CV_8UC1 || image.type() == CV_8UC3);
  AVIARY_CHECK(strict != nullptr && weak != nullptr && strict != weak);
  if (frames_ == 0 || learning_rate >= 1 || image.size() != size_ || image.type() != type_) {
    Initialize(image);
  }
  strict->create(image.size(), CV_8UC1);
  weak->create(image.size(), CV_8UC1);
  ++frames_;
  // As MOG2: the automatic rate (and any rate on the first frame) in double, then float.
  const double rate = learning_rate >= 0 && frames_ > 1
                          ? learning_rate
                          : 1. / static_cast<double>(std::min<long>(2 * frames_, history_));
  const float alpha = static_cast<float>(rate);
  const float prune = static_cast<float>(-rate * static_cast<double>(kComplexityPrior));
  const bool colour = image.channels() == 3;
  tbb::parallel_for(tbb::blocked_range<int>(0, image.rows, 16),
                    [&](const tbb::blocked_range<int>& rows) {
                      if (colour) {
                        UpdateRows<3>(image, rows.begin(), rows.end(), alpha, prune, strict, weak);
                      } else {
                        UpdateRows<1>(image, rows.begin(), rows.end(), alpha, prune, strict, weak);
                      }
                    });
}

// The channel count a compile-time constant: its loops unrolled (a quarter faster in colour).
template <int channels>
void DualThresholdMog2::UpdateRows(const cv::Mat& image, int row_begin, int row_end,
                                   float alpha, float prune, cv::Mat* strict, cv::Mat* weak) {
  const int cols = image.cols;
  const float keep = 1.f - alpha;
  const float strict_threshold = strict_, weak_threshold = weak_;  // (not reloaded per store)
  const std::size_t pixels = used_.size();
  Mode<channels>* planes;
  if constexpr (channels == 3) {
    planes = colour_.data();
  } else {
    planes = grey_.data();
  }
  std::vector<float> row(static_cast<std::size_t>(cols) * channels);
  float diff[channels];
  for (int y = row_begin; y < row_end; ++y) {
    const std::uint8_t* src = image.ptr<std::uint8_t>(y);
    for (std::size_t i = 0; i < row.size(); ++i) row[i] = src[i];
    const float* data = row.data();
    std::uint8_t* out_strict = strict->ptr<std::uint8_t>(y);
    std::uint8_t* out_weak = weak->ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x, data += channels) {
      const std::size_t p = static_cast<std::size_t>(y) * cols + x;
      Mode<channels>* const pixel = planes + p;
      const auto mode = [pixel, pixels](int m) -> Mode<channels>& { return pixel[m * pixels]; };
      bool background_strict = false, background_weak = false, fits = false;
      int modes = used_[p];
      float total = 0;
      // The modes strongest first: the first one the sample fits is updated and moves up to
      // its weight's place; every weight decays and the weakest may be pruned. (The loop
      // bound shrinks with a pruned mode, as in MOG2.)
      for (int m = 0; m < modes; ++m) {
        Mode<channels>& g = mode(m);
        float weight = keep * g.weight + prune;
        int moved = 0;
        if (!fits) {
          const float var = g.variance;
          float dist2;
          if constexpr (channels == 3) {
            diff[0] = g.mean[0] - data[0];
            diff[1] = g.mean[1] - data[1];
            diff[2] = g.mean[2] - data[2];
            dist2 = diff[0] * diff[0] + diff[1] * diff[1] + diff[2] * diff[2];
          } else {
            diff[0] = g.mean[0] - data[0];
            dist2 = 0.f + diff[0] * diff[0];
          }
          // The two labels: the only place the thresholds enter (and the shadow test below).
          if (total < kBackgroundRatio) {
            background_strict |= dist2 < strict_threshold * var;
            background_weak |= dist2 < weak_threshold * var;
          }
          if (dist2 < kGenerateThreshold * var) {
            fits = true;
            weight += alpha;
            const float k = alpha / weight;
            for (int c = 0; c < channels; ++c) g.mean[c] -= k * diff[c];
            float updated = var + k * (dist2 - var);
            updated = std::max(updated, kVarianceMin);
            updated = std::min(updated, kVarianceMax);
            g.variance = updated;
            for (int i = m; i > 0; --i) {
              if (weight < mode(i - 1).weight) break;
              ++moved;
              std::swap(mode(i), mode(i - 1));
            }
          }
        }
        if (weight < -prune) {
          weight = 0;
          --modes;
        }
        mode(m - moved).weight = weight;
        total += weight;
      }
      const float inverse = std::abs(total) > FLT_EPSILON ? 1.f / total : 0.f;
      for (int m = 0; m < modes; ++m) mode(m).weight *= inverse;
      if (!fits && alpha > 0.f) {
        // A new mode for the sample: in place of the weakest, or added.
        const int m = modes == kModes ? kModes - 1 : modes++;
        if (modes == 1) {
          mode(m).weight = 1.f;
        } else {
          mode(m).weight = alpha;
          for (int i = 0; i < modes - 1; ++i) mode(i).weight *= keep;
        }
        for (int c = 0; c < channels; ++c) mode(m).mean[c] = data[c];
        mode(m).variance = kVarianceInit;
        for (int i = modes - 1; i > 0; --i) {
          if (alpha < mode(i - 1).weight) break;
          std::swap(mode(i), mode(i - 1));
        }
      }
      used_[p] = static_cast<std::uint8_t>(modes);
      const auto label = [&](bool background, float tb) -> std::uint8_t {
        if (background) return 0;
        return detect_shadows_ && IsShadow<channels>(data, modes, mode, tb) ? kShadowValue : 255;
      };
      out_strict[x] = label(background_strict, strict_threshold);
      out_weak[x] = label(background_weak, weak_threshold);
    }
  }
}

}  // namespace aviary
