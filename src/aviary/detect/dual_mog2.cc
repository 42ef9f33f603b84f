#include "aviary/detect/dual_mog2.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <utility>

#include <opencv2/core.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define AVIARY_MOG2_AVX2 1
#else
#define AVIARY_MOG2_AVX2 0
#endif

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

// One pixel's modes in the planes (DualThresholdMog2::model_): field f of mode m is
// base[(m * (2 + channels) + f) * pixels].
template <int channels>
struct PixelModes {
  static constexpr int kFields = 2 + channels;
  float* base;
  std::size_t pixels;
  float& weight(int m) const { return base[static_cast<std::size_t>(m * kFields) * pixels]; }
  float& variance(int m) const {
    return base[static_cast<std::size_t>(m * kFields + 1) * pixels];
  }
  float& mean(int m, int c) const {
    return base[static_cast<std::size_t>(m * kFields + 2 + c) * pixels];
  }
  void Swap(int a, int b) const {
    for (int f = 0; f < kFields; ++f) {
      std::swap(base[static_cast<std::size_t>(a * kFields + f) * pixels],
                base[static_cast<std::size_t>(b * kFields + f) * pixels]);
    }
  }
};

// Prati et al.'s test, as MOG2 makes it: the pixel is a darker version (brightness ratio a in
// [tau, 1]) of one of the background modes with small colour distortion for threshold tb.
template <int channels>
bool IsShadow(const float* data, int modes, const PixelModes<channels>& g, float tb) {
  float weight_sum = 0;
  for (int m = 0; m < modes; ++m) {
    float numerator = 0, denominator = 0;
    for (int c = 0; c < channels; ++c) {
      numerator += data[c] * g.mean(m, c);
      denominator += g.mean(m, c) * g.mean(m, c);
    }
    if (denominator == 0) return false;
    if (numerator <= denominator && numerator >= kShadowTau * denominator) {
      const float a = numerator / denominator;
      float distortion = 0;
      for (int c = 0; c < channels; ++c) {
        const float d = a * g.mean(m, c) - data[c];
        distortion += d * d;
      }
      if (distortion < tb * g.variance(m) * a * a) return true;
    }
    weight_sum += g.weight(m);
    if (weight_sum > kBackgroundRatio) return false;
  }
  return false;
}

// A new mode for a sample no mode fits: in place of the weakest, or added. Returns the modes
// in use after it.
template <int channels>
int AddMode(const PixelModes<channels>& g, int modes, const float* data, float alpha,
            float keep) {
  const int m = modes == kModes ? kModes - 1 : modes++;
  if (modes == 1) {
    g.weight(m) = 1.f;
  } else {
    g.weight(m) = alpha;
    for (int i = 0; i < modes - 1; ++i) g.weight(i) *= keep;
  }
  for (int c = 0; c < channels; ++c) g.mean(m, c) = data[c];
  g.variance(m) = kVarianceInit;
  for (int i = modes - 1; i > 0; --i) {
    if (alpha < g.weight(i - 1)) break;
    g.Swap(i, i - 1);
  }
  return modes;
}

struct Rates {
  float alpha, keep, prune, strict, weak;
  bool shadows;
};

template <int channels>
std::uint8_t Label(bool background, const float* data, int modes,
                   const PixelModes<channels>& g, float tb, bool shadows) {
  if (background) return 0;
  return shadows && IsShadow<channels>(data, modes, g, tb) ? kShadowValue : 255;
}

// One pixel's update and labels, OpenCV 4's CPU rule step for step.
template <int channels>
void UpdatePixel(const PixelModes<channels>& g, std::uint8_t* used, const float* data,
                 const Rates& r, std::uint8_t* out_strict, std::uint8_t* out_weak) {
  bool background_strict = false, background_weak = false, fits = false;
  int modes = *used;
  float total = 0;
  // The modes strongest first: the first one the sample fits is updated and moves up to its
  // weight's place; every weight decays and the weakest may be pruned. (The loop bound
  // shrinks with a pruned mode, as in MOG2.)
  for (int m = 0; m < modes; ++m) {
    float weight = r.keep * g.weight(m) + r.prune;
    int moved = 0;
    if (!fits) {
      const float var = g.variance(m);
      float diff[channels];
      float dist2 = 0;  // (0 + d0^2) + d1^2 + d2^2: the same bits as MOG2's sum
      for (int c = 0; c < channels; ++c) {
        diff[c] = g.mean(m, c) - data[c];
        dist2 += diff[c] * diff[c];
      }
      // The two labels: the only place the thresholds enter (and the shadow test).
      if (total < kBackgroundRatio) {
        background_strict |= dist2 < r.strict * var;
        background_weak |= dist2 < r.weak * var;
      }
      if (dist2 < kGenerateThreshold * var) {
        fits = true;
        weight += r.alpha;
        const float k = r.alpha / weight;
        for (int c = 0; c < channels; ++c) g.mean(m, c) -= k * diff[c];
        float updated = var + k * (dist2 - var);
        updated = std::max(updated, kVarianceMin);
        updated = std::min(updated, kVarianceMax);
        g.variance(m) = updated;
        for (int i = m; i > 0; --i) {
          if (weight < g.weight(i - 1)) break;
          ++moved;
          g.Swap(i, i - 1);
        }
      }
    }
    if (weight < -r.prune) {
      weight = 0;
      --modes;
    }
    g.weight(m - moved) = weight;
    total += weight;
  }
  const float inverse = std::abs(total) > FLT_EPSILON ? 1.f / total : 0.f;
  for (int m = 0; m < modes; ++m) g.weight(m) *= inverse;
  if (!fits && r.alpha > 0.f) modes = AddMode(g, modes, data, r.alpha, r.keep);
  *used = static_cast<std::uint8_t>(modes);
  *out_strict = Label(background_strict, data, modes, g, r.strict, r.shadows);
  *out_weak = Label(background_weak, data, modes, g, r.weak, r.shadows);
}

#if AVIARY_MOG2_AVX2
// The same update for eight neighbouring pixels at once (AVX2, eight floats a register): each
// step of UpdatePixel as one vector operation over the pixels it applies to (masks for the
// pixels whose mode count, fit or prune differ), with the same operations in the same order
// (multiplications and additions apart: no FMA), so every bit of the model and the labels is
// UpdatePixel's. Why by hand: the update is one data-dependent loop per pixel that no
// library provides and compilers do not vectorise; it was half of the detector's time. The
// rare step, a new mode, runs per pixel through the scalar code; the shadow test, which the
// weak threshold's foreground needs at every frame, eight pixels at a time (ShadowEight).
__attribute__((target("avx2"))) inline int AnyLane(__m256 mask) {
  return _mm256_movemask_ps(mask);
}

// IsShadow for the eight pixels at `base` (the lanes set in `lanes`), at both thresholds at
// once: bit l of *strict (*weak) is IsShadow's answer for pixel l with the strict (weak)
// threshold. The same float operations in the same order as IsShadow, per lane: a lane stops
// where IsShadow returns false (a mode of zero brightness, or the background's weight share
// reached), and once IsShadow would have returned true at a mode the lane's bit stays set.
// Measured: the scalar test per pixel was 5.7% of `aviary detect`'s CPU time on s8 (the weak
// threshold's foreground is tested at every frame).
template <int channels>
__attribute__((target("avx2"))) void ShadowEight(float* base, std::size_t pixels, const __m256* x,
                                                 const std::uint8_t* used8, int lanes,
                                                 const Rates& r, int* strict, int* weak) {
  constexpr int kFields = 2 + channels;
  const auto plane = [base, pixels](int m, int f) {
    return base + static_cast<std::size_t>(m * kFields + f) * pixels;
  };
  const __m256i modes =
      _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(used8)));
  int most = 0;
  for (int l = 0; l < 8; ++l) {
    if (lanes >> l & 1) most = std::max<int>(most, used8[l]);
  }
  const __m256i lane_bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  __m256 alive = _mm256_castsi256_ps(
      _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(lanes), lane_bits), lane_bits));
  const __m256 zero = _mm256_setzero_ps(), tau = _mm256_set1_ps(kShadowTau),
               ratio = _mm256_set1_ps(kBackgroundRatio), tb_strict = _mm256_set1_ps(r.strict),
               tb_weak = _mm256_set1_ps(r.weak);
  __m256 weight_sum = zero, found_strict = zero, found_weak = zero;
  for (int m = 0; m < most; ++m) {
    const __m256 active =
        _mm256_and_ps(alive, _mm256_castsi256_ps(_mm256_cmpgt_epi32(modes, _mm256_set1_epi32(m))));
    if (!AnyLane(active)) break;
    __m256 mean[channels];
    __m256 numerator = zero, denominator = zero;
    for (int c = 0; c < channels; ++c) {
      mean[c] = _mm256_loadu_ps(plane(m, 2 + c));
      numerator = _mm256_add_ps(numerator, _mm256_mul_ps(x[c], mean[c]));
      denominator = _mm256_add_ps(denominator, _mm256_mul_ps(mean[c], mean[c]));
    }
    const __m256 dark = _mm256_cmp_ps(denominator, zero, _CMP_EQ_OQ);  // IsShadow: false
    alive = _mm256_andnot_ps(_mm256_and_ps(active, dark), alive);
    const __m256 testing = _mm256_and_ps(
        _mm256_andnot_ps(dark, active),
        _mm256_and_ps(_mm256_cmp_ps(numerator, denominator, _CMP_LE_OQ),
                      _mm256_cmp_ps(numerator, _mm256_mul_ps(tau, denominator), _CMP_GE_OQ)));
    if (AnyLane(testing)) {
      const __m256 a = _mm256_div_ps(numerator, denominator);
      __m256 distortion = zero;
      for (int c = 0; c < channels; ++c) {
        const __m256 d = _mm256_sub_ps(_mm256_mul_ps(a, mean[c]), x[c]);
        distortion = _mm256_add_ps(distortion, _mm256_mul_ps(d, d));
      }
      const __m256 var = _mm256_loadu_ps(plane(m, 1));
      // tb * variance * a * a, left to right (no lambda: it would not be compiled for AVX2)
      const __m256 var_a_strict = _mm256_mul_ps(_mm256_mul_ps(tb_strict, var), a);
      const __m256 var_a_weak = _mm256_mul_ps(_mm256_mul_ps(tb_weak, var), a);
      found_strict = _mm256_or_ps(
          found_strict, _mm256_and_ps(testing, _mm256_cmp_ps(distortion,
                                                             _mm256_mul_ps(var_a_strict, a),
                                                             _CMP_LT_OQ)));
      found_weak = _mm256_or_ps(
          found_weak, _mm256_and_ps(testing, _mm256_cmp_ps(distortion,
                                                           _mm256_mul_ps(var_a_weak, a),
                                                           _CMP_LT_OQ)));
    }
    const __m256 live = _mm256_andnot_ps(dark, active);
    weight_sum =
        _mm256_blendv_ps(weight_sum, _mm256_add_ps(weight_sum, _mm256_loadu_ps(plane(m, 0))), live);
    alive =
        _mm256_andnot_ps(_mm256_and_ps(live, _mm256_cmp_ps(weight_sum, ratio, _CMP_GT_OQ)), alive);
  }
  *strict = AnyLane(found_strict) & lanes;
  *weak = AnyLane(found_weak) & lanes;
}

template <int channels>
__attribute__((target("avx2"))) void UpdateEight(
    float* model, std::size_t pixels, std::size_t p, const std::uint8_t* const* input,
    std::uint8_t* used, const Rates& r, std::uint8_t* out_strict, std::uint8_t* out_weak) {
  constexpr int kFields = 2 + channels;
  float* const base = model + p;
  const auto plane = [base, pixels](int m, int f) {
    return base + static_cast<std::size_t>(m * kFields + f) * pixels;
  };
  // The two strongest modes' fields eight blocks ahead (64 pixels, 256 bytes a plane): the
  // planes are a dozen streams at once, more than the hardware prefetcher follows; measured
  // on s8's frames 200-399, 4.6-4.9 against 5.4-5.6 ms a view-frame (the strongest mode only
  // 5.0-5.1 ms; four or sixteen blocks ahead about the same as eight).
  constexpr int kAhead = 8 * 8;
  for (int m = 0; m < 2; ++m) {
    for (int f = 0; f < kFields; ++f) {
      _mm_prefetch(reinterpret_cast<const char*>(plane(m, f) + kAhead), _MM_HINT_T0);
    }
  }
  __m256 x[channels];
  for (int c = 0; c < channels; ++c) {
    x[c] = _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(
        _mm_loadl_epi64(reinterpret_cast<const __m128i*>(input[c]))));
  }
  std::uint8_t* const used8 = used + p;
  __m256i modes =
      _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(used8)));
  int most = 0;
  for (int l = 0; l < 8; ++l) most = std::max<int>(most, used8[l]);
  const __m256 alpha = _mm256_set1_ps(r.alpha), keep = _mm256_set1_ps(r.keep),
               prune = _mm256_set1_ps(r.prune), unprune = _mm256_set1_ps(-r.prune),
               strict = _mm256_set1_ps(r.strict), weak = _mm256_set1_ps(r.weak),
               generate = _mm256_set1_ps(kGenerateThreshold),
               ratio = _mm256_set1_ps(kBackgroundRatio);
  const __m256 zero = _mm256_setzero_ps();
  __m256 fits = zero, background_strict = zero, background_weak = zero, total = zero;
  for (int m = 0; m < most; ++m) {
    const __m256 active =
        _mm256_castsi256_ps(_mm256_cmpgt_epi32(modes, _mm256_set1_epi32(m)));
    if (!AnyLane(active)) break;
    const __m256 old_weight = _mm256_loadu_ps(plane(m, 0));
    __m256 weight = _mm256_add_ps(_mm256_mul_ps(keep, old_weight), prune);
    const __m256 testing = _mm256_andnot_ps(fits, active);
    __m256 fit = zero;
    __m256 now[kFields] = {};  // the fitting pixels' updated mode (weight, variance, mean)
    if (AnyLane(testing)) {
      const __m256 var = _mm256_loadu_ps(plane(m, 1));
      __m256 mean[channels], diff[channels];
      for (int c = 0; c < channels; ++c) {
        mean[c] = _mm256_loadu_ps(plane(m, 2 + c));
        diff[c] = _mm256_sub_ps(mean[c], x[c]);
      }
      __m256 dist2 = _mm256_mul_ps(diff[0], diff[0]);
      if constexpr (channels == 3) {
        dist2 = _mm256_add_ps(_mm256_add_ps(dist2, _mm256_mul_ps(diff[1], diff[1])),
                              _mm256_mul_ps(diff[2], diff[2]));
      }
      const __m256 below =
          _mm256_and_ps(testing, _mm256_cmp_ps(total, ratio, _CMP_LT_OQ));
      background_strict = _mm256_or_ps(
          background_strict,
          _mm256_and_ps(below, _mm256_cmp_ps(dist2, _mm256_mul_ps(strict, var), _CMP_LT_OQ)));
      background_weak = _mm256_or_ps(
          background_weak,
          _mm256_and_ps(below, _mm256_cmp_ps(dist2, _mm256_mul_ps(weak, var), _CMP_LT_OQ)));
      fit = _mm256_and_ps(testing,
                          _mm256_cmp_ps(dist2, _mm256_mul_ps(generate, var), _CMP_LT_OQ));
      if (AnyLane(fit)) {
        weight = _mm256_blendv_ps(weight, _mm256_add_ps(weight, alpha), fit);
        // k for every pixel (the others' unused: a weight of 0 gives inf, blended away).
        const __m256 k = _mm256_div_ps(alpha, weight);
        for (int c = 0; c < channels; ++c) {
          now[2 + c] = _mm256_blendv_ps(
              mean[c], _mm256_sub_ps(mean[c], _mm256_mul_ps(k, diff[c])), fit);
          _mm256_storeu_ps(plane(m, 2 + c), now[2 + c]);
        }
        __m256 updated = _mm256_add_ps(var, _mm256_mul_ps(k, _mm256_sub_ps(dist2, var)));
        updated = _mm256_max_ps(updated, _mm256_set1_ps(kVarianceMin));
        updated = _mm256_min_ps(updated, _mm256_set1_ps(kVarianceMax));
        now[1] = _mm256_blendv_ps(var, updated, fit);
        _mm256_storeu_ps(plane(m, 1), now[1]);
        fits = _mm256_or_ps(fits, fit);
      }
    }
    // Pruning (never the mode just fitted: its weight is above alpha).
    const __m256 pruned = _mm256_and_ps(active, _mm256_cmp_ps(weight, unprune, _CMP_LT_OQ));
    weight = _mm256_andnot_ps(pruned, weight);
    modes = _mm256_add_epi32(modes, _mm256_castps_si256(pruned));  // -1 where pruned
    _mm256_storeu_ps(plane(m, 0), _mm256_blendv_ps(old_weight, weight, active));
    total = _mm256_blendv_ps(total, _mm256_add_ps(total, weight), active);
    // The fitted mode moves up past the modes no heavier than it, one swap at a time.
    if (m > 0 && AnyLane(fit)) {
      now[0] = weight;
      __m256 moving = fit;
      for (int i = m; i > 0; --i) {
        const __m256 above = _mm256_loadu_ps(plane(i - 1, 0));
        moving = _mm256_and_ps(moving, _mm256_cmp_ps(weight, above, _CMP_NLT_UQ));
        if (!AnyLane(moving)) break;
        for (int f = 0; f < kFields; ++f) {
          const __m256 up = f == 0 ? above : _mm256_loadu_ps(plane(i - 1, f));
          _mm256_storeu_ps(plane(i, f),
                           _mm256_blendv_ps(_mm256_loadu_ps(plane(i, f)), up, moving));
          _mm256_storeu_ps(plane(i - 1, f), _mm256_blendv_ps(up, now[f], moving));
        }
      }
    }
  }
  const __m256 magnitude = _mm256_andnot_ps(_mm256_set1_ps(-0.f), total);
  const __m256 inverse =
      _mm256_and_ps(_mm256_cmp_ps(magnitude, _mm256_set1_ps(FLT_EPSILON), _CMP_GT_OQ),
                    _mm256_div_ps(_mm256_set1_ps(1.f), total));
  for (int m = 0; m < most; ++m) {
    const __m256 active =
        _mm256_castsi256_ps(_mm256_cmpgt_epi32(modes, _mm256_set1_epi32(m)));
    if (!AnyLane(active)) break;
    const __m256 w = _mm256_loadu_ps(plane(m, 0));
    _mm256_storeu_ps(plane(m, 0), _mm256_blendv_ps(w, _mm256_mul_ps(w, inverse), active));
  }
  alignas(32) int counts[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(counts), modes);
  const int unfit = r.alpha > 0.f ? ~AnyLane(fits) & 0xff : 0;
  const int strict_foreground = ~AnyLane(background_strict) & 0xff;
  const int weak_foreground = ~AnyLane(background_weak) & 0xff;
  for (int l = 0; l < 8; ++l) used8[l] = static_cast<std::uint8_t>(counts[l]);
  if ((unfit | strict_foreground | weak_foreground) == 0) {
    std::memset(out_strict, 0, 8);
    std::memset(out_weak, 0, 8);
    return;
  }
  for (int l = 0; l < 8; ++l) {
    if (!(unfit >> l & 1)) continue;
    const PixelModes<channels> g{base + l, pixels};
    float data[channels];
    for (int c = 0; c < channels; ++c) data[c] = input[c][l];
    used8[l] = static_cast<std::uint8_t>(AddMode(g, counts[l], data, r.alpha, r.keep));
  }
  int shadow_strict = 0, shadow_weak = 0;
  if (r.shadows && (strict_foreground | weak_foreground) != 0) {
    ShadowEight<channels>(base, pixels, x, used8, strict_foreground | weak_foreground, r,
                          &shadow_strict, &shadow_weak);
  }
  for (int l = 0; l < 8; ++l) {
    out_strict[l] = !(strict_foreground >> l & 1) ? 0
                    : (shadow_strict >> l & 1)    ? kShadowValue
                                                  : 255;
    out_weak[l] = !(weak_foreground >> l & 1) ? 0 : (shadow_weak >> l & 1) ? kShadowValue : 255;
  }
}
#endif

}  // namespace

bool DualThresholdMog2::VectorisedAvailable() {
#if AVIARY_MOG2_AVX2
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
#else
  return false;
#endif
}

DualThresholdMog2::DualThresholdMog2(int history, double strict_threshold,
                                     double weak_threshold, bool detect_shadows)
    : history_(history),
      strict_(static_cast<float>(strict_threshold)),
      weak_(static_cast<float>(weak_threshold)),
      detect_shadows_(detect_shadows),
      vectorised_(VectorisedAvailable()) {
  AVIARY_CHECK(history >= 1 && weak_threshold > 0 && weak_threshold <= strict_threshold);
}

void DualThresholdMog2::Initialize(const cv::Mat& image) {
  size_ = image.size();
  type_ = image.type();
  frames_ = 0;
  const std::size_t pixels = image.total();
  model_.assign(pixels * kModes * (2 + image.channels()), 0.f);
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
  if (colour && vectorised_) cv::split(image, channels_);
  tbb::parallel_for(tbb::blocked_range<int>(0, image.rows, 16),
                    [&](const tbb::blocked_range<int>& rows) {
                      if (colour) {
                        UpdateRows<3>(image, rows.begin(), rows.end(), alpha, prune, strict, weak);
                      } else {
                        UpdateRows<1>(image, rows.begin(), rows.end(), alpha, prune, strict, weak);
                      }
                    });
}

void DualThresholdMog2::StrongestMeans(const cv::Rect& box, cv::Mat* out) const {
  out->release();
  if (frames_ == 0) return;
  AVIARY_CHECK((box & cv::Rect(cv::Point(), size_)) == box);
  const int channels = CV_MAT_CN(type_);
  const std::size_t pixels = used_.size();
  out->create(box.size(), type_);
  for (int y = 0; y < box.height; ++y) {
    std::uint8_t* row = out->ptr<std::uint8_t>(y);
    for (int x = 0; x < box.width; ++x) {
      const std::size_t p = static_cast<std::size_t>(box.y + y) * size_.width + box.x + x;
      for (int c = 0; c < channels; ++c) {
        // Mode 0 is the strongest (the update keeps the modes sorted by weight); its mean
        // field c is plane 2 + c.
        row[x * channels + c] = cv::saturate_cast<std::uint8_t>(model_[(2 + c) * pixels + p]);
      }
    }
  }
}

void DualThresholdMog2::Restart(const std::vector<MaskRun>& runs, const cv::Mat& image) {
  AVIARY_CHECK(frames_ > 0 && image.size() == size_ && image.type() == type_);
  const int channels = image.channels();
  const std::size_t pixels = used_.size();
  for (const MaskRun& run : runs) {
    AVIARY_CHECK(run.row >= 0 && run.row < size_.height && run.col_begin >= 0 &&
                 run.col_end <= size_.width);
    const std::uint8_t* src = image.ptr<std::uint8_t>(run.row);
    for (int x = run.col_begin; x < run.col_end; ++x) {
      const std::size_t p = static_cast<std::size_t>(run.row) * size_.width + x;
      model_[p] = 1.f;                       // mode 0's weight
      model_[pixels + p] = kVarianceInit;    // its variance
      for (int c = 0; c < channels; ++c) {  // its mean
        model_[(2 + c) * pixels + p] = src[x * channels + c];
      }
      used_[p] = 1;
    }
  }
}

// The channel count a compile-time constant: its loops unrolled (a quarter faster in colour).
template <int channels>
void DualThresholdMog2::UpdateRows(const cv::Mat& image, int row_begin, int row_end,
                                   float alpha, float prune, cv::Mat* strict, cv::Mat* weak) {
  const int cols = image.cols;
  const Rates rates{alpha, 1.f - alpha, prune, strict_, weak_, detect_shadows_};
  const std::size_t pixels = used_.size();
  float* const model = model_.data();
  for (int y = row_begin; y < row_end; ++y) {
    const std::uint8_t* src = image.ptr<std::uint8_t>(y);
    std::uint8_t* out_strict = strict->ptr<std::uint8_t>(y);
    std::uint8_t* out_weak = weak->ptr<std::uint8_t>(y);
    const std::size_t row = static_cast<std::size_t>(y) * cols;
    int x = 0;
#if AVIARY_MOG2_AVX2
    if (vectorised_) {
      const std::uint8_t* input[channels];
      for (int c = 0; c < channels; ++c) {
        input[c] = channels == 1 ? src : channels_[c].ptr<std::uint8_t>(y);
      }
      for (; x + 8 <= cols; x += 8) {
        UpdateEight<channels>(model, pixels, row + x, input, used_.data(), rates,
                              out_strict + x, out_weak + x);
        for (int c = 0; c < channels; ++c) input[c] += 8;
      }
    }
#endif
    for (; x < cols; ++x) {
      float data[channels];
      for (int c = 0; c < channels; ++c) data[c] = src[x * channels + c];
      const std::size_t p = row + x;
      UpdatePixel<channels>(PixelModes<channels>{model + p, pixels}, &used_[p], data, rates,
                            out_strict + x, out_weak + x);
    }
  }
}

}  // namespace aviary
