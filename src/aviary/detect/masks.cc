#include "aviary/detect/masks.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr std::string_view kMagic = "aviary-detections";
constexpr int kFormatVersion = 1;

// Splits a line at spaces into fields (views into `line`).
std::vector<std::string_view> Fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t pos = 0;
  while (pos < line.size()) {
    while (pos < line.size() && line[pos] == ' ') ++pos;
    if (pos >= line.size()) break;
    const std::size_t end = std::min(line.find(' ', pos), line.size());
    fields.push_back(line.substr(pos, end - pos));
    pos = end;
  }
  return fields;
}

template <typename T>
bool ParseNumber(std::string_view text, T* value) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return ec == std::errc() && ptr == text.data() + text.size();
}

bool ValidName(const std::string& name) {
  return !name.empty() && name.find_first_of(" \t\r\n") == std::string::npos;
}

}  // namespace

int InstanceMask::area() const {
  int area = 0;
  for (const auto& run : runs) area += run.col_end - run.col_begin;
  return area;
}

cv::Rect InstanceMask::bbox() const {
  if (runs.empty()) return {};
  int x0 = runs.front().col_begin, x1 = runs.front().col_end;
  for (const auto& run : runs) {
    x0 = std::min(x0, run.col_begin);
    x1 = std::max(x1, run.col_end);
  }
  return {x0, runs.front().row, x1 - x0, runs.back().row - runs.front().row + 1};
}

cv::Rect InstanceMask::expanded_bbox() const {
  cv::Rect box = bbox();
  if (!box.empty()) box.width += step - 1, box.height += step - 1;
  return box;
}

void PaintMask(const InstanceMask& mask, cv::Point origin, cv::Mat* canvas) {
  AVIARY_CHECK(canvas->type() == CV_8UC1);
  const int s = mask.step;
  for (const auto& run : mask.runs) {
    const int x0 = std::max(0, run.col_begin - origin.x);
    const int x1 = std::min(canvas->cols, run.col_end - 1 + s - origin.x);
    if (x1 <= x0) continue;
    const int y0 = std::max(0, run.row - origin.y);
    const int y1 = std::min(canvas->rows, run.row + s - origin.y);
    for (int y = y0; y < y1; ++y) std::memset(canvas->ptr<std::uint8_t>(y) + x0, 1, x1 - x0);
  }
}

void AppendRuns(const cv::Mat& binary, cv::Point offset, std::vector<MaskRun>* runs) {
  AVIARY_CHECK(binary.type() == CV_8UC1);
  for (int r = 0; r < binary.rows; ++r) {
    const std::uint8_t* row = binary.ptr<std::uint8_t>(r);
    int c = 0;
    while (c < binary.cols) {
      for (std::uint64_t word; c + 8 <= binary.cols; c += 8) {
        std::memcpy(&word, row + c, 8);
        if (word != 0) break;
      }
      while (c < binary.cols && row[c] == 0) ++c;
      if (c >= binary.cols) break;
      const int begin = c;
      while (c < binary.cols && row[c] != 0) ++c;
      runs->push_back({r + offset.y, begin + offset.x, c + offset.x});
    }
  }
}

double MaskElongation(const InstanceMask& mask) {
  // Sums over the kept pixels' centres, in closed form per run, so that the mask is never
  // rasterised (cv::moments would need an image of it); long double: sums of squares of
  // coordinates up to ~10^4 over ~10^6 pixels.
  long double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  const long double s = mask.step;
  const long double h = (s - 1) / 2;  // a kept pixel's offset to its block's centre
  for (const MaskRun& run : mask.runs) {
    const long double k = run.col_end - run.col_begin;  // pixels kept in the run
    const long double a = run.col_begin, b = run.col_end - 1;
    const long double y = run.row + h;
    const long double sum_c = (a + b) * k / 2;
    const long double sum_cc = (b * (b + 1) * (2 * b + 1) - (a - 1) * a * (2 * a - 1)) / 6;
    const long double sum_x = sum_c + k * h;
    const long double sum_xx = sum_cc + 2 * h * sum_c + k * h * h;
    n += k;
    sx += sum_x;
    sy += k * y;
    sxx += sum_xx;
    syy += k * y * y;
    sxy += y * sum_x;
  }
  if (n == 0) return 1;
  const long double square = s * s / 12;  // a uniform s x s square's variance along each axis
  const long double cxx = sxx / n - (sx / n) * (sx / n) + square;
  const long double cyy = syy / n - (sy / n) * (sy / n) + square;
  const long double cxy = sxy / n - (sx / n) * (sy / n);
  const long double mean = (cxx + cyy) / 2;
  const long double spread = std::sqrt(std::max<long double>(0, (cxx - cyy) * (cxx - cyy) / 4 + cxy * cxy));
  const long double small = std::max<long double>(mean - spread, 1e-12L);
  return static_cast<double>(std::sqrt((mean + spread) / small));
}

namespace {

// Whether a pixel of `a` lies within `gap` (chessboard) of a pixel of `b`.
bool WithinGap(const InstanceMask& a, const InstanceMask& b, int gap) {
  const cv::Rect box_a = a.expanded_bbox(), box_b = b.expanded_bbox();
  const cv::Rect grown(box_a.x - gap, box_a.y - gap, box_a.width + 2 * gap,
                       box_a.height + 2 * gap);
  const cv::Rect common = grown & box_b;
  if (common.empty()) return false;
  // b painted over the region around a, grown by the gap, then a's pixels tested against it.
  cv::Mat pb = cv::Mat::zeros(grown.size(), CV_8UC1), pa = pb.clone();
  PaintMask(b, grown.tl(), &pb);
  if (gap > 0) {
    cv::dilate(pb, pb, cv::Mat::ones(2 * gap + 1, 2 * gap + 1, CV_8UC1));
  }
  PaintMask(a, grown.tl(), &pa);
  return cv::countNonZero(pa & pb) > 0;
}

// The kept pixels of `mask` resampled onto the grid of spacing `step` (rows and columns that
// are multiples of it), each a one-pixel run: the grid points inside its covered blocks.
void AppendOnGrid(const InstanceMask& mask, int step, std::vector<MaskRun>* out) {
  const int s = mask.step;
  for (const auto& run : mask.runs) {
    for (int r = run.row; r < run.row + s; ++r) {
      if (r % step != 0) continue;
      const int end = run.col_end - 1 + s;  // exclusive: the last kept pixel's block
      for (int c = (run.col_begin + step - 1) / step * step; c < end; c += step) {
        out->push_back({r, c, c + 1});
      }
    }
  }
}

}  // namespace

int JoinShadowMasks(std::vector<InstanceMask>* masks, int gap) {
  AVIARY_CHECK(gap >= 0);
  std::vector<int> motion, shadow;
  for (int i = 0; i < static_cast<int>(masks->size()); ++i) {
    const auto source = (*masks)[i].source;
    if (source == InstanceMask::kMotion) motion.push_back(i);
    if (source == InstanceMask::kShadow) shadow.push_back(i);
  }
  if (motion.empty() || shadow.empty()) return 0;
  // Union-find over the masks; a shadow is linked to every motion mask it comes near.
  std::vector<int> parent(masks->size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  const auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  int joined = 0;
  for (const int s : shadow) {
    bool any = false;
    for (const int m : motion) {
      if (!WithinGap((*masks)[s], (*masks)[m], gap)) continue;
      // The root of a group is its first motion mask: a shadow's root is itself only
      // while it is alone, and two motion-rooted groups keep the lower root.
      const int a = find(s), b = find(m);
      if (a != b) {
        const bool a_motion = (*masks)[a].source == InstanceMask::kMotion;
        const int root = a_motion ? std::min(a, b) : b;
        parent[root == a ? b : a] = root;
      }
      any = true;
    }
    joined += any;
  }
  if (joined == 0) return 0;
  const auto grouped = [&](int i) {
    const auto source = (*masks)[i].source;
    return source == InstanceMask::kMotion || source == InstanceMask::kShadow;
  };
  std::vector<std::vector<int>> members(masks->size());  // root -> its group, in index order
  for (int i = 0; i < static_cast<int>(masks->size()); ++i) {
    if (grouped(i)) members[find(i)].push_back(i);
  }
  std::vector<InstanceMask> out;
  out.reserve(masks->size());
  for (int i = 0; i < static_cast<int>(masks->size()); ++i) {
    if (!grouped(i) || members[find(i)].size() == 1) {
      out.push_back(std::move((*masks)[i]));
      continue;
    }
    if (find(i) != i) continue;  // merged into its group's root, the first motion mask
    const std::vector<int>& group = members[i];
    InstanceMask merged = (*masks)[i];
    merged.runs.clear();
    for (const int m : group) merged.step = std::max(merged.step, (*masks)[m].step);
    for (const int m : group) {
      const InstanceMask& part = (*masks)[m];
      if (part.step == merged.step) {
        merged.runs.insert(merged.runs.end(), part.runs.begin(), part.runs.end());
      } else {
        AppendOnGrid(part, merged.step, &merged.runs);
      }
    }
    std::sort(merged.runs.begin(), merged.runs.end(), [](const MaskRun& a, const MaskRun& b) {
      return a.row != b.row ? a.row < b.row : a.col_begin < b.col_begin;
    });
    // Coalesce what overlaps or (on the pixel grid) abuts.
    std::vector<MaskRun> runs;
    for (const MaskRun& run : merged.runs) {
      if (!runs.empty() && runs.back().row == run.row &&
          run.col_begin <= runs.back().col_end - (merged.step > 1 ? 1 : 0)) {
        runs.back().col_end = std::max(runs.back().col_end, run.col_end);
      } else {
        runs.push_back(run);
      }
    }
    merged.runs = std::move(runs);
    out.push_back(std::move(merged));
  }
  *masks = std::move(out);
  return joined;
}

double MeanChangeUnder(const InstanceMask& mask, const cv::Mat& now, const cv::Mat& then,
                       cv::Point origin) {
  AVIARY_CHECK(now.type() == CV_8UC3 && then.type() == CV_8UC3);
  long sum = 0, pixels = 0;
  for (const MaskRun& run : mask.runs) {
    const int r = run.row - origin.y;
    if (run.row < 0 || run.row >= now.rows || r < 0 || r >= then.rows) continue;
    const uchar* a = now.ptr<uchar>(run.row);
    const uchar* b = then.ptr<uchar>(r);
    const int begin = std::max({0, origin.x, run.col_begin});
    const int end = std::min({now.cols, origin.x + then.cols, run.col_end});
    for (int c = begin; c < end; ++c) {
      for (int k = 0; k < 3; ++k) {
        sum += std::abs(int(a[3 * c + k]) - int(b[3 * (c - origin.x) + k]));
      }
    }
    pixels += std::max(0, end - begin);
  }
  return pixels > 0 ? static_cast<double>(sum) / (3.0 * pixels) : 0.0;
}

const char* ToString(InstanceMask::Source source) {
  switch (source) {
    case InstanceMask::kMotion: return "motion";
    case InstanceMask::kCnn: return "cnn";
    case InstanceMask::kShadow: return "shadow";
    case InstanceMask::kHeld: return "held";
  }
  return "?";
}

std::optional<InstanceMask::Source> ParseMaskSource(std::string_view name) {
  for (const auto source : kMaskSources) {
    if (name == ToString(source)) return source;
  }
  return std::nullopt;
}

DetectionsWriter::DetectionsWriter(const std::filesystem::path& path,
                                   std::vector<DetectionCamera> cameras)
    : cameras_(std::move(cameras)), file_(path) {
  if (cameras_.empty()) ThrowInput("{}: detections need at least one camera", path.string());
  auto& out = file_.stream();
  out << kMagic << ' ' << kFormatVersion << '\n' << "cameras " << cameras_.size() << '\n';
  for (const auto& camera : cameras_) {
    if (!ValidName(camera.name)) {
      ThrowInput("{}: camera name '{}' is empty or holds white space", path.string(),
                 camera.name);
    }
    if (camera.width <= 0 || camera.height <= 0) {
      ThrowInput("{}: camera {} has size {}x{}", path.string(), camera.name, camera.width,
                 camera.height);
    }
    out << "camera " << camera.name << ' ' << camera.width << ' ' << camera.height << '\n';
  }
}

void DetectionsWriter::Write(const DetectionFrame& frame) {
  AVIARY_CHECK(frame.frame.value() > last_frame_);
  AVIARY_CHECK(frame.views.size() == cameras_.size());
  auto& out = file_.stream();
  out << "frame " << frame.frame.value() << '\n';
  std::string line;
  for (std::size_t v = 0; v < frame.views.size(); ++v) {
    const DetectionCamera& camera = cameras_[v];
    for (const auto& mask : frame.views[v]) {
      AVIARY_CHECK(mask.camera.value() == static_cast<long>(v) && mask.frame == frame.frame);
      AVIARY_CHECK(mask.score >= 0 && mask.score <= 1 && mask.step >= 1 && !mask.runs.empty());
      line = fmt::format("mask {} {} {} {} {}", v, ToString(mask.source), mask.score, mask.step,
                         mask.runs.size());
      const MaskRun* previous = nullptr;
      for (const auto& run : mask.runs) {
        AVIARY_CHECK(run.row >= 0 && run.row < camera.height && run.col_begin >= 0 &&
                     run.col_begin < run.col_end && run.col_end <= camera.width);
        AVIARY_CHECK(previous == nullptr || run.row > previous->row ||
                     (run.row == previous->row && run.col_begin >= previous->col_end));
        fmt::format_to(std::back_inserter(line), " {} {} {}", run.row, run.col_begin,
                       run.col_end);
        previous = &run;
      }
      out << line << '\n';
    }
  }
  last_frame_ = frame.frame.value();
  ++frames_;
}

void DetectionsWriter::Commit() {
  file_.stream() << "end " << frames_ << '\n';
  file_.Commit();
}

DetectionsReader::DetectionsReader(const std::filesystem::path& path)
    : path_(path), in_(path, std::ios::binary) {
  if (!in_) ThrowInput("{}: cannot open the detections file", path.string());
  if (!NextLine()) Fail("empty file, expected the header '" + std::string(kMagic) + " 1'");
  auto fields = Fields(line_);
  int version = 0;
  if (fields.size() != 2 || fields[0] != kMagic || !ParseNumber(fields[1], &version)) {
    Fail("not a detections file (expected '" + std::string(kMagic) + " 1')");
  }
  if (version != kFormatVersion) Fail(fmt::format("format_version {} is not 1", version));
  long count = 0;
  if (!NextLine() || (fields = Fields(line_)).size() != 2 || fields[0] != "cameras" ||
      !ParseNumber(fields[1], &count) || count < 1 || count > 1000) {
    Fail("expected 'cameras N' with 1 <= N <= 1000");
  }
  for (long i = 0; i < count; ++i) {
    DetectionCamera camera;
    if (!NextLine() || (fields = Fields(line_)).size() != 4 || fields[0] != "camera" ||
        !ParseNumber(fields[2], &camera.width) || !ParseNumber(fields[3], &camera.height) ||
        camera.width <= 0 || camera.height <= 0) {
      Fail(fmt::format("expected 'camera NAME WIDTH HEIGHT' ({} of {})", i + 1, count));
    }
    camera.name = std::string(fields[1]);
    cameras_.push_back(std::move(camera));
  }
}

bool DetectionsReader::NextLine() {
  if (pending_) {
    pending_ = false;
    return true;
  }
  while (std::getline(in_, line_)) {
    ++line_number_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    if (!line_.empty()) return true;
  }
  if (in_.bad()) Fail("read error");
  return false;
}

void DetectionsReader::Fail(const std::string& what) const {
  if (current_frame_ >= 0) {
    ThrowInput("{}:{}: frame {}: {}", path_.string(), line_number_, current_frame_, what);
  }
  ThrowInput("{}:{}: {}", path_.string(), line_number_, what);
}

bool DetectionsReader::Read(DetectionFrame* frame) {
  if (done_) return false;
  if (!NextLine()) {
    Fail(current_frame_ >= 0 ? "truncated: the file ends without its 'end N' trailer"
                             : "truncated: no frames and no 'end N' trailer");
  }
  auto fields = Fields(line_);
  if (fields.size() == 2 && fields[0] == "end") {
    long count = -1;
    if (!ParseNumber(fields[1], &count) || count != frames_) {
      Fail(fmt::format("the trailer says {} frames, the file holds {}", fields[1], frames_));
    }
    if (NextLine()) Fail("text after the 'end' trailer");
    done_ = true;
    return false;
  }
  long long index = -1;
  if (fields.size() != 2 || fields[0] != "frame" || !ParseNumber(fields[1], &index)) {
    Fail("expected 'frame N' or 'end N'");
  }
  if (index <= current_frame_) {
    current_frame_ = index;
    Fail("frames must be strictly increasing");
  }
  current_frame_ = index;
  frame->frame = frame_t(index);
  frame->views.assign(cameras_.size(), {});
  while (NextLine()) {
    fields = Fields(line_);
    if (fields.empty() || fields[0] != "mask") {
      pending_ = true;
      break;
    }
    InstanceMask mask;
    mask.frame = frame->frame;
    long view = -1, runs = -1;
    if (fields.size() < 6 || !ParseNumber(fields[1], &view) || view < 0 ||
        view >= static_cast<long>(cameras_.size())) {
      Fail(fmt::format("expected 'mask VIEW SOURCE SCORE STEP RUNS ...' with VIEW in 0..{}",
                       cameras_.size() - 1));
    }
    mask.camera = camera_t(view);
    const auto source = ParseMaskSource(fields[2]);
    if (!source) Fail(fmt::format("unknown mask source '{}' (motion, cnn or shadow)", fields[2]));
    mask.source = *source;
    const std::string score_text(fields[3]);
    char* end = nullptr;
    mask.score = std::strtof(score_text.c_str(), &end);
    if (end != score_text.c_str() + score_text.size() || !(mask.score >= 0 && mask.score <= 1)) {
      Fail(fmt::format("score '{}' is not a number in [0, 1]", score_text));
    }
    if (!ParseNumber(fields[4], &mask.step) || mask.step < 1) {
      Fail(fmt::format("step '{}' is not a positive integer", fields[4]));
    }
    if (!ParseNumber(fields[5], &runs) || runs < 1 ||
        static_cast<long>(fields.size()) != 6 + 3 * runs) {
      Fail(fmt::format("run count '{}' does not match the {} numbers that follow", fields[5],
                       fields.size() - 6));
    }
    const DetectionCamera& camera = cameras_[view];
    mask.runs.resize(runs);
    for (long i = 0; i < runs; ++i) {
      MaskRun& run = mask.runs[i];
      if (!ParseNumber(fields[6 + 3 * i], &run.row) ||
          !ParseNumber(fields[7 + 3 * i], &run.col_begin) ||
          !ParseNumber(fields[8 + 3 * i], &run.col_end)) {
        Fail(fmt::format("run {} is not three integers", i + 1));
      }
      if (run.row < 0 || run.row >= camera.height || run.col_begin < 0 ||
          run.col_begin >= run.col_end || run.col_end > camera.width) {
        Fail(fmt::format("run {} (row {}, columns {}..{}) is empty or outside {}'s {}x{} image",
                         i + 1, run.row, run.col_begin, run.col_end, camera.name, camera.width,
                         camera.height));
      }
      if (i > 0) {
        const MaskRun& previous = mask.runs[i - 1];
        if (run.row < previous.row ||
            (run.row == previous.row && run.col_begin < previous.col_end)) {
          Fail(fmt::format("run {} is out of order or overlaps the previous one", i + 1));
        }
      }
    }
    frame->views[view].push_back(std::move(mask));
  }
  ++frames_;
  return true;
}

std::vector<DetectionFrame> ReadDetections(const std::filesystem::path& path,
                                           std::vector<DetectionCamera>* cameras) {
  DetectionsReader reader(path);
  if (cameras != nullptr) *cameras = reader.cameras();
  std::vector<DetectionFrame> frames;
  DetectionFrame frame;
  while (reader.Read(&frame)) frames.push_back(std::move(frame));
  return frames;
}

}  // namespace aviary
