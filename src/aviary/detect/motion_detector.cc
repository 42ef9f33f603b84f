#include "aviary/detect/motion_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "aviary/detect/binary_morphology.h"
#include "aviary/detect/dual_mog2.h"
#include "aviary/util/error.h"

namespace aviary {

void MotionDetectorOptions::Check() const {
  if (history < 1) ThrowInput("--history must be >= 1 (got {})", history);
  if (!(var_threshold > 0)) ThrowInput("--var-threshold must be > 0 (got {})", var_threshold);
  if (!(weak_var_threshold >= 0 && weak_var_threshold < var_threshold)) {
    ThrowInput("--weak-var-threshold must be 0 (off) or in (0, --var-threshold = {}) (got {})",
               var_threshold, weak_var_threshold);
  }
  if (!(learning_rate <= 1)) ThrowInput("--learning-rate must be <= 1 (got {})", learning_rate);
  if (open_size < 0 || open_size > 51) {
    ThrowInput("--open-size must be in 0..51 (got {})", open_size);
  }
  if (close_size < 0 || close_size > 51) {
    ThrowInput("--close-size must be in 0..51 (got {})", close_size);
  }
  if (min_area < 1) ThrowInput("--min-area must be >= 1 (got {})", min_area);
  if (max_pixels < 1) ThrowInput("--max-pixels must be >= 1 (got {})", max_pixels);
  if (preroll < 0) ThrowInput("--preroll must be >= 0 (got {})", preroll);
  if (downscale < 1 || downscale > 8) {
    ThrowInput("--motion-downscale must be in 1..8 (1: off) (got {})", downscale);
  }
  if (!(shadow_join_share >= 0 && shadow_join_share <= 1)) {
    ThrowInput("--shadow-join-share must be in [0, 1] (0: off) (got {})", shadow_join_share);
  }
  if (ghost_still_frames < 0 || ghost_still_frames > 100) {
    ThrowInput("--ghost-still-frames must be in 0..100 (0: off) (got {})", ghost_still_frames);
  }
  if (!(ghost_edge_ratio > 0 && ghost_edge_ratio < 1e6)) {
    ThrowInput("--ghost-edge-ratio must be in (0, 1e6) (got {})", ghost_edge_ratio);
  }
}

int LabelComponents(const cv::Mat& binary, cv::Mat* labels, cv::Mat* stats, cv::Mat* centroids) {
  return cv::connectedComponentsWithStats(binary, *labels, *stats, *centroids, 8, CV_32S,
                                          cv::CCL_BBDT);
}

void CapMaskPixels(InstanceMask* mask, int max_pixels) {
  const int area = mask->area();
  if (area <= max_pixels) return;
  // The grid keeps about area / step^2 pixels; start there and grow until under the cap
  // (alignment with the grid can leave a few more than the estimate).
  int step = std::max(2, static_cast<int>(std::ceil(std::sqrt(double(area) / max_pixels))));
  for (;; ++step) {
    std::vector<MaskRun> kept;
    for (const auto& run : mask->runs) {
      if (run.row % step != 0) continue;
      for (int c = (run.col_begin + step - 1) / step * step; c < run.col_end; c += step) {
        kept.push_back({run.row, c, c + 1});
      }
    }
    if (static_cast<int>(kept.size()) <= max_pixels) {
      mask->runs = std::move(kept);
      mask->step = step;
      return;
    }
  }
}

void UpscaleMask(InstanceMask* mask, int factor, cv::Size image) {
  AVIARY_CHECK(factor >= 1 && mask->step == 1);
  if (factor == 1) return;
  std::vector<MaskRun> runs;
  runs.reserve(mask->runs.size() * factor);
  // Row by small row (its runs are consecutive): each of its `factor` rows takes all its runs,
  // so that the runs stay sorted.
  for (std::size_t first = 0; first < mask->runs.size();) {
    std::size_t last = first;
    while (last < mask->runs.size() && mask->runs[last].row == mask->runs[first].row) ++last;
    for (int k = 0; k < factor; ++k) {
      const int row = mask->runs[first].row * factor + k;
      if (row >= image.height) break;
      for (std::size_t i = first; i < last; ++i) {
        const int begin = mask->runs[i].col_begin * factor;
        const int end = std::min(mask->runs[i].col_end * factor, image.width);
        if (begin < end) runs.push_back({row, begin, end});
      }
    }
    first = last;
  }
  mask->runs = std::move(runs);
}

std::vector<InstanceMask> MasksFromLabels(const cv::Mat& labels, const cv::Mat& stats,
                                          int min_area, camera_t camera, frame_t frame) {
  const int count = stats.rows;
  std::vector<int> index(count, -1);  // label -> position in `masks`
  std::vector<InstanceMask> masks;
  for (int label = 1; label < count; ++label) {
    if (stats.at<int>(label, cv::CC_STAT_AREA) < min_area) continue;
    index[label] = static_cast<int>(masks.size());
    InstanceMask mask;
    mask.camera = camera;
    mask.frame = frame;
    masks.push_back(std::move(mask));
  }
  if (masks.empty()) return masks;
  // One pass over the labels, row by row, appending runs: they come out sorted.
  for (int r = 0; r < labels.rows; ++r) {
    const int* row = labels.ptr<int>(r);
    int c = 0;
    while (c < labels.cols) {
      const int label = row[c];
      int end = c + 1;
      while (end < labels.cols && row[end] == label) ++end;
      if (label > 0 && index[label] >= 0) masks[index[label]].runs.push_back({r, c, end});
      c = end;
    }
  }
  return masks;
}

std::vector<InstanceMask> ComponentMasks(const cv::Mat& binary, int min_area, camera_t camera,
                                         frame_t frame) {
  // Why by hand: OpenCV labels every pixel (a CV_32S image of the frame's size), which
  // MasksFromLabels then reads back whole; the detector's masks cover a few percent of the
  // frame, and their runs are what the masks are made of.
  const int rows = binary.rows, cols = binary.cols;
  std::vector<MaskRun> runs;
  AppendRuns(binary, {0, 0}, &runs);
  std::vector<std::size_t> row_first(static_cast<std::size_t>(rows) + 1);  // first run of row r
  for (std::size_t r = 0, i = 0; r < row_first.size(); ++r) {
    while (i < runs.size() && runs[i].row < static_cast<int>(r)) ++i;
    row_first[r] = i;
  }
  // Union-find over the runs; a set's root is its first run in raster order.
  std::vector<std::size_t> parent(runs.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = i;
  const auto find = [&parent](std::size_t i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  };
  for (int r = 1; r < rows; ++r) {
    std::size_t j = row_first[r - 1];
    const std::size_t above_end = row_first[r];
    for (std::size_t i = row_first[r]; i < row_first[r + 1]; ++i) {
      // Runs of the row above touch this one (8-connected) when they reach its columns
      // widened by one on either side.
      while (j < above_end && runs[j].col_end < runs[i].col_begin) ++j;
      for (std::size_t k = j; k < above_end && runs[k].col_begin <= runs[i].col_end; ++k) {
        const std::size_t a = find(i), b = find(k);
        if (a < b) {
          parent[b] = a;
        } else if (b < a) {
          parent[a] = b;
        }
      }
    }
  }
  // Per set: area and the first 2x2 block (block row, block column) any of its runs starts in.
  struct Component {
    long area = 0;
    long block = 0;
  };
  const long block_cols = cols / 2 + 1;
  std::vector<long> root_index(runs.size(), -1);
  std::vector<Component> components;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::size_t root = find(i);
    parent[i] = root;
    const long block = (runs[i].row / 2) * block_cols + runs[i].col_begin / 2;
    if (root_index[root] < 0) {
      root_index[root] = static_cast<long>(components.size());
      components.push_back({0, block});
    }
    Component& component = components[root_index[root]];
    component.area += runs[i].col_end - runs[i].col_begin;
    component.block = std::min(component.block, block);
  }
  std::vector<int> order;
  for (std::size_t k = 0; k < components.size(); ++k) {
    if (components[k].area >= min_area) order.push_back(static_cast<int>(k));
  }
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return components[a].block < components[b].block; });
  std::vector<int> mask_of(components.size(), -1);
  std::vector<InstanceMask> masks(order.size());
  for (std::size_t m = 0; m < order.size(); ++m) {
    mask_of[order[m]] = static_cast<int>(m);
    masks[m].camera = camera;
    masks[m].frame = frame;
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {  // raster order: each mask's runs sorted
    const int m = mask_of[root_index[parent[i]]];
    if (m >= 0) masks[m].runs.push_back(runs[i]);
  }
  return masks;
}

namespace {

// The clean-up and hysteresis of MOG2's labels on packed images (binary_morphology.h: the
// pixels of cv::threshold, cv::morphologyEx and of one OpenCV flood fill per kept component,
// which it replaced, at a fraction of their cost).
struct CleanUp {
  explicit CleanUp(const MotionDetectorOptions& options) {
    if (options.open_size > 1) open.emplace(Ellipse(options.open_size));
    if (options.close_size > 1) close.emplace(Ellipse(options.close_size));
  }
  static cv::Mat Ellipse(int side) {
    return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(side, side));
  }

  // MOG2's output (0 background, 127 shadow, 255 foreground) -> *bits, the cleaned-up
  // foreground (with_shadows: foreground or shadow, every pixel MOG2 does not take for
  // background): an opening by an ellipse of side open_size, then a closing by one of side
  // close_size (none for a side of 0 or 1).
  void Clean(const cv::Mat& raw, BitImage* bits, bool with_shadows) {
    bits->Pack(raw, with_shadows ? 0 : 200);  // shadows are 127 and foreground 255
    if (open) open->Open(bits);
    if (close) close->Close(bits);
  }
  // The same of the strict labels; with `weak_raw`, hysteresis as in Canny's edge linking:
  // the 8-connected components of the union of both clean-ups that hold a pixel of the strict
  // one (a low-contrast bird the strict threshold sees in specks is found whole; the weak
  // threshold's noise specks, which touch nothing, make no mask).
  void Clean(const cv::Mat& raw, const cv::Mat* weak_raw, BitImage* bits, bool with_shadows) {
    Clean(raw, bits, with_shadows);
    if (weak_raw == nullptr) return;
    Clean(*weak_raw, &weak, with_shadows);
    hysteresis.KeepTouching(*bits, weak, &kept);
    std::swap(*bits, kept);
  }

  BitImage foreground, shadow, weak, kept;
  std::optional<BinaryMorphology> open, close;
  BinaryMorphology cross{cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3))};
  Hysteresis hysteresis;
};

}  // namespace

struct MotionDetector::View {
  explicit View(const MotionDetectorOptions& options) : clean_up(options) {}
  // Without hysteresis OpenCV's MOG2; with it one model labelled at both thresholds
  // (dual_mog2.h: the same labels as two MOG2s, for one update and half the memory).
  cv::Ptr<cv::BackgroundSubtractorMOG2> model;
  std::unique_ptr<DualThresholdMog2> dual_model;
  cv::Mat small, input, raw, foreground, labels, stats, centroids;
  cv::Mat weak_raw;
  // Shadow masks: the cleaned-up shadow pixels and their components.
  cv::Mat shadow, shadow_labels, shadow_stats, shadow_cleaned;
  CleanUp clean_up;  // per view: it keeps scratch rows, and views run in parallel
  bool shadow_ready = false;  // `shadow` holds this frame's shadow masks
  long frames_seen = 0;  // frames the model has learned
  // Ghosts: the last ghost_still_frames inputs (a ring; `recent_next` the oldest once full),
  // this frame's still foreground pixels, the model's background around a component.
  std::vector<cv::Mat> recent;
  int recent_next = 0;
  std::vector<MaskRun> foreground_runs;  // this frame's, reused from frame to frame
  cv::Mat still, background;
  long ghost_pixels = 0;
};

namespace {

// Takes into *foreground the components of `shadow` (labels, stats) whose ring, the pixels
// within 2 (chessboard) of the component and not in it, lies at least `share` on the
// foreground and on one foreground component only (`foreground_labels`: a patch between two
// blobs is more often the shadow between two walkers' feet than a piece of one, and joined
// it would make them one mask), together with the pixels of `cleaned` (the shadow pixels
// before the opening that made the components) next to them, so that the 1-pixel gaps the
// opening leaves between a component and the foreground are closed. Their areas in stats
// become 0 and their pixels leave *shadow. Returns whether any was taken. Per component, in
// its bounding box grown by 2, for the components that come within 2 of the foreground at all
// (one pass over the frame finds them; most shadow components lie apart from every blob).
bool JoinEnclosedShadows(const cv::Mat& labels, cv::Mat* stats, const cv::Mat& cleaned,
                         const cv::Mat& foreground_labels, double share, cv::Mat* shadow,
                         cv::Mat* foreground) {
  static const cv::Mat k5 = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5));
  static const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::Mat near;
  cv::dilate(*foreground, near, k5);
  std::vector<std::uint8_t> near_foreground(stats->rows, 0);
  for (int r = 0; r < labels.rows; ++r) {
    const int* label = labels.ptr<int>(r);
    const std::uint8_t* on = near.ptr<std::uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (label[c] != 0 && on[c] != 0) near_foreground[label[c]] = 1;
    }
  }
  bool any = false;
  cv::Mat component, ring, on_foreground, grown;
  for (int label = 1; label < stats->rows; ++label) {
    if (!near_foreground[label]) continue;
    const int x0 = std::max(0, stats->at<int>(label, cv::CC_STAT_LEFT) - 2);
    const int y0 = std::max(0, stats->at<int>(label, cv::CC_STAT_TOP) - 2);
    const int x1 = std::min(labels.cols, stats->at<int>(label, cv::CC_STAT_LEFT) +
                                             stats->at<int>(label, cv::CC_STAT_WIDTH) + 2);
    const int y1 = std::min(labels.rows, stats->at<int>(label, cv::CC_STAT_TOP) +
                                             stats->at<int>(label, cv::CC_STAT_HEIGHT) + 2);
    const cv::Rect box(x0, y0, x1 - x0, y1 - y0);
    cv::compare(labels(box), label, component, cv::CMP_EQ);
    cv::dilate(component, ring, k5);
    ring.setTo(0, component);
    const int ring_pixels = cv::countNonZero(ring);
    cv::bitwise_and(ring, (*foreground)(box), on_foreground);
    if (ring_pixels == 0 || cv::countNonZero(on_foreground) < share * ring_pixels) continue;
    int touched = 0;  // the one foreground component the ring lies on; -1: several
    const cv::Mat box_labels = foreground_labels(box);
    for (int r = 0; r < box.height && touched >= 0; ++r) {
      const std::uint8_t* on = on_foreground.ptr<std::uint8_t>(r);
      const int* fg_label = box_labels.ptr<int>(r);
      for (int c = 0; c < box.width; ++c) {
        if (on[c] == 0 || fg_label[c] == touched) continue;
        if (touched != 0) {
          touched = -1;
          break;
        }
        touched = fg_label[c];
      }
    }
    if (touched < 0) continue;
    cv::dilate(component, grown, k3);
    cv::bitwise_and(grown, cleaned(box), grown);
    cv::bitwise_or(grown, component, grown);
    (*foreground)(box).setTo(255, grown);
    (*shadow)(box).setTo(0, component);
    stats->at<int>(label, cv::CC_STAT_AREA) = 0;
    any = true;
  }
  return any;
}

// A pixel of a ghost keeps its value within this in every channel from frame to frame: the
// background a bird uncovered does not move, and the H.264 noise of a still surface is a few
// grey levels; a bird's pixels change by tens as it flies.
constexpr int kStillChange = 10;
// A component with fewer outline pixels than this says too little about its edges.
constexpr int kMinGhostOutline = 8;

// Whether the pixel (x, y), of value `now` (`channels` bytes), is within kStillChange of its
// value in each of `frames`, in every channel.
bool Unchanged(const std::vector<cv::Mat>& frames, int y, int x, const std::uint8_t* now,
               int channels) {
  for (const cv::Mat& frame : frames) {
    const std::uint8_t* then = frame.ptr<std::uint8_t>(y) + x * channels;
    for (int c = 0; c < channels; ++c) {
      if (std::abs(now[c] - then[c]) > kStillChange) return false;
    }
  }
  return true;
}

// The summed absolute central differences, across and down, of every channel of `image` at
// (x, y) (neighbours clamped to the image): the edge strength the ghost test compares.
int Gradient(const cv::Mat& image, int x, int y) {
  const int channels = image.channels();
  const int x0 = std::max(x - 1, 0), x1 = std::min(x + 1, image.cols - 1);
  const int y0 = std::max(y - 1, 0), y1 = std::min(y + 1, image.rows - 1);
  const std::uint8_t* row = image.ptr<std::uint8_t>(y);
  const std::uint8_t* up = image.ptr<std::uint8_t>(y0);
  const std::uint8_t* down = image.ptr<std::uint8_t>(y1);
  int sum = 0;
  for (int c = 0; c < channels; ++c) {
    sum += std::abs(row[x1 * channels + c] - row[x0 * channels + c]) +
           std::abs(down[x * channels + c] - up[x * channels + c]);
  }
  return sum;
}

}  // namespace

// MotionDetectorOptions::ghost_still_frames: finds the ghosts among this frame's foreground
// (view.foreground), restarts the model there and takes them out of the foreground. Why by
// hand: OpenCV's MOG2 can neither say what it holds at a pixel nor forget it there; ghost
// tests of this kind (a ghost's outline has the edges of what the background model holds, a
// real object's the edges of the frame) are the literature's, not a library's.
void MotionDetector::AbsorbGhosts(View& view) {
  const int k = options_.ghost_still_frames;
  if (static_cast<int>(view.recent.size()) < k) return;  // not yet N frames to compare with
  const cv::Mat& input = view.input;
  cv::Mat& foreground = view.foreground;
  const int channels = input.channels();
  const int rows = foreground.rows, cols = foreground.cols;
  // A foreground pixel is still when it is within kStillChange of its value in each of the
  // last N frames, in every channel. Only the foreground's pixels are compared, so the cost
  // is one copy of the frame (the ring) and the foreground's pixels, not the frame's.
  view.still.create(foreground.size(), CV_8UC1);
  view.still.setTo(0);
  view.foreground_runs.clear();
  AppendRuns(foreground, cv::Point(), &view.foreground_runs);  // skips the empty stretches
  bool any = false;
  for (const MaskRun& run : view.foreground_runs) {
    const std::uint8_t* now = input.ptr<std::uint8_t>(run.row);
    std::uint8_t* still = view.still.ptr<std::uint8_t>(run.row);
    for (int x = run.col_begin; x < run.col_end; ++x) {
      if (!Unchanged(view.recent, run.row, x, now + x * channels, channels)) continue;
      still[x] = 255;
      any = true;
    }
  }
  if (!any) return;
  for (const InstanceMask& part :
       ComponentMasks(view.still, ReducedMinArea(), camera_t(0), frame_t(0))) {
    const cv::Rect box =
        (part.bbox() + cv::Size(2, 2) - cv::Point(1, 1)) & cv::Rect(0, 0, cols, rows);
    view.dual_model->StrongestMeans(box, &view.background);
    const cv::Mat frame = input(box);
    long frame_edges = 0, model_edges = 0;
    int outline = 0;
    for (const MaskRun& run : part.runs) {
      const std::uint8_t* on = foreground.ptr<std::uint8_t>(run.row);
      const std::uint8_t* up = run.row > 0 ? foreground.ptr<std::uint8_t>(run.row - 1) : nullptr;
      const std::uint8_t* down =
          run.row + 1 < rows ? foreground.ptr<std::uint8_t>(run.row + 1) : nullptr;
      for (int x = run.col_begin; x < run.col_end; ++x) {
        const bool edge = (x > 0 && on[x - 1] == 0) || (x + 1 < cols && on[x + 1] == 0) ||
                          (up != nullptr && up[x] == 0) || (down != nullptr && down[x] == 0);
        if (!edge) continue;
        ++outline;
        frame_edges += Gradient(frame, x - box.x, run.row - box.y);
        model_edges += Gradient(view.background, x - box.x, run.row - box.y);
      }
    }
    if (outline < kMinGhostOutline ||
        !(static_cast<double>(model_edges) >= options_.ghost_edge_ratio * frame_edges)) {
      continue;
    }
    view.dual_model->Restart(part.runs, input);
    for (const MaskRun& run : part.runs) {
      std::fill(foreground.ptr<std::uint8_t>(run.row) + run.col_begin,
                foreground.ptr<std::uint8_t>(run.row) + run.col_end, 0);
    }
    view.ghost_pixels += part.area();
  }
}

// The input just learnt, into the ring of the last ghost_still_frames inputs (the oldest
// overwritten).
void MotionDetector::RememberInput(View& view) {
  const int k = options_.ghost_still_frames;
  if (k == 0) return;
  if (static_cast<int>(view.recent.size()) < k) {
    view.recent.push_back(view.input.clone());
  } else {
    view.input.copyTo(view.recent[view.recent_next]);
    view.recent_next = (view.recent_next + 1) % k;
  }
}

MotionDetector::MotionDetector(const MotionDetectorOptions& options, int views)
    : options_(options) {
  options_.Check();
  for (int v = 0; v < views; ++v) {
    auto view = std::make_unique<View>(options_);
    // The ghost test restarts the model where it finds a ghost, which OpenCV's MOG2 cannot
    // do: without hysteresis it runs the same model with its weak label unused (the strict
    // label is OpenCV's, dual_mog2_test.cc).
    if (options_.weak_var_threshold > 0 || options_.ghost_still_frames > 0) {
      view->dual_model = std::make_unique<DualThresholdMog2>(
          options_.history, options_.var_threshold,
          options_.weak_var_threshold > 0 ? options_.weak_var_threshold
                                          : options_.var_threshold,
          options_.detect_shadows);
      view->dual_model->set_vectorised(options_.vectorised_model);
    } else {
      view->model = cv::createBackgroundSubtractorMOG2(
          options_.history, options_.var_threshold, options_.detect_shadows);
    }
    views_.push_back(std::move(view));
  }
}

MotionDetector::~MotionDetector() = default;
MotionDetector::MotionDetector(MotionDetector&&) noexcept = default;
MotionDetector& MotionDetector::operator=(MotionDetector&&) noexcept = default;

void MotionDetector::Update(int view_index, const cv::Mat& image, bool masks) {
  AVIARY_CHECK(view_index >= 0 && view_index < static_cast<int>(views_.size()));
  View& view = *views_[view_index];
  const cv::Mat* frame = &image;
  if (options_.downscale > 1) {
    const cv::Size size(image.cols / options_.downscale, image.rows / options_.downscale);
    if (size.area() == 0) {
      ThrowInput("--motion-downscale {}: a {}x{} frame would have no pixels left",
                 options_.downscale, image.cols, image.rows);
    }
    // The frame's whole blocks only (the last cols % downscale columns and rows are left
    // out), so that each small pixel is exactly one block and the masks map back exactly.
    cv::resize(image(cv::Rect(0, 0, size.width * options_.downscale,
                              size.height * options_.downscale)),
               view.small, size, 0, 0, cv::INTER_AREA);
    frame = &view.small;
  }
  if (frame->channels() == 3 && !options_.colour) {
    cv::cvtColor(*frame, view.input, cv::COLOR_BGR2GRAY);
  } else {
    view.input = *frame;  // colour: the BGR frame as it is (a grey recording stays grey)
  }
  if (view.dual_model) {
    view.dual_model->Apply(view.input, options_.learning_rate, &view.raw, &view.weak_raw);
  } else {
    view.model->apply(view.input, view.raw, options_.learning_rate);
  }
  ++view.frames_seen;
  if (!masks) {
    RememberInput(view);
    return;
  }
  CleanUp& clean_up = view.clean_up;
  const cv::Mat* weak_raw =
      view.dual_model && options_.weak_var_threshold > 0 ? &view.weak_raw : nullptr;
  clean_up.Clean(view.raw, weak_raw, &clean_up.foreground, false);
  clean_up.foreground.Unpack(&view.foreground);
  if (options_.ghost_still_frames > 0) {
    AbsorbGhosts(view);
    RememberInput(view);
  }
  // The components' label images only for the enclosed-shadow join, which reads them;
  // otherwise Detect takes the masks from the runs (ComponentMasks).
  const bool join = options_.shadow_join_share > 0;
  if (join) LabelComponents(view.foreground, &view.labels, &view.stats, &view.centroids);
  view.shadow_ready = false;
  if (!options_.shadow_masks || !options_.detect_shadows) return;
  // MOG2 labels every pixel of its first frame shadow (no mode yet to match): no shadow masks
  // until the model has seen a frame.
  if (view.frames_seen < 2) {
    view.shadow = cv::Mat::zeros(view.raw.size(), CV_8UC1);
    return;
  }
  // Shadow masks: what the same clean-up and hysteresis keep of every pixel that is not
  // background (foreground or shadow: the foreground without shadow detection), less the
  // foreground kept above; then an opening by a 3x3 cross, which removes the rims of 1-2
  // pixels the two clean-ups leave around every foreground blob, so that a shadow mask is a
  // shadow (or a bird MOG2 took for one), not a bird's outline.
  clean_up.Clean(view.raw, weak_raw, &clean_up.shadow, true);
  clean_up.shadow.AndNot(clean_up.foreground);
  if (join) clean_up.shadow.Unpack(&view.shadow_cleaned);
  clean_up.cross.Open(&clean_up.shadow);
  clean_up.shadow.Unpack(&view.shadow);
  view.shadow_ready = true;
  if (!join) return;
  LabelComponents(view.shadow, &view.shadow_labels, &view.shadow_stats, &view.centroids);
  if (JoinEnclosedShadows(view.shadow_labels, &view.shadow_stats, view.shadow_cleaned,
                          view.labels, options_.shadow_join_share, &view.shadow,
                          &view.foreground)) {
    // The foreground grew: its components again.
    LabelComponents(view.foreground, &view.labels, &view.stats, &view.centroids);
  }
}

int MotionDetector::ReducedMinArea() const {
  const int f = options_.downscale;
  return (options_.min_area + f * f - 1) / (f * f);
}

void MotionDetector::Learn(int view, const cv::Mat& image) { Update(view, image, false); }

std::vector<InstanceMask> MotionDetector::Detect(int view_index, const cv::Mat& image,
                                                 frame_t frame) {
  Update(view_index, image, true);  // also labels the foreground's components
  View& view = *views_[view_index];
  const int f = options_.downscale;
  const int min_area = ReducedMinArea();
  const bool join = options_.shadow_join_share > 0;  // label images made (Update)
  std::vector<InstanceMask> masks =
      join ? MasksFromLabels(view.labels, view.stats, min_area, camera_t(view_index), frame)
           : ComponentMasks(view.foreground, min_area, camera_t(view_index), frame);
  if (view.shadow_ready) {
    std::vector<InstanceMask> shadows =
        join ? MasksFromLabels(view.shadow_labels, view.shadow_stats, min_area,
                               camera_t(view_index), frame)
             : ComponentMasks(view.shadow, min_area, camera_t(view_index), frame);
    for (auto& mask : shadows) {
      mask.source = InstanceMask::kShadow;
      masks.push_back(std::move(mask));
    }
  }
  for (auto& mask : masks) {
    if (f > 1) UpscaleMask(&mask, f, image.size());
    CapMaskPixels(&mask, options_.max_pixels);
  }
  return masks;
}

const cv::Mat& MotionDetector::foreground(int view_index) const {
  return views_.at(view_index)->foreground;
}

long MotionDetector::ghost_pixels(int view_index) const {
  return views_.at(view_index)->ghost_pixels;
}

const cv::Mat& MotionDetector::shadows(int view_index) const {
  AVIARY_CHECK(options_.shadow_masks && options_.detect_shadows);
  return views_.at(view_index)->shadow;
}

}  // namespace aviary
