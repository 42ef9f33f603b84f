#include "aviary/wild/show.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <tuple>

#include "aviary/util/error.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

const cv::Scalar kStartColour(0, 255, 0);  // BGR green
const cv::Scalar kEndColour(0, 0, 255);    // BGR red

// Removes the temporary video unless it was renamed to its final name.
class TemporaryVideo {
 public:
  explicit TemporaryVideo(const fs::path& out) {
    path_ = out.parent_path() /
            fmt::format("{}.tmp-{}{}", out.stem().string(), ::getpid(), out.extension().string());
  }
  ~TemporaryVideo() {
    if (!committed_) {
      std::error_code ignored;
      fs::remove(path_, ignored);
    }
  }
  TemporaryVideo(const TemporaryVideo&) = delete;
  TemporaryVideo& operator=(const TemporaryVideo&) = delete;
  const fs::path& path() const { return path_; }
  void Commit(const fs::path& out) {
    std::error_code error;
    fs::rename(path_, out, error);
    if (error) ThrowInput("cannot write {}: {}", out.string(), error.message());
    committed_ = true;
  }

 private:
  fs::path path_;
  bool committed_ = false;
};

// Opens an H.264 writer, or MPEG-4 part 2 where this OpenCV/FFmpeg cannot encode H.264.
cv::VideoWriter OpenWriter(const fs::path& path, double fps, cv::Size size, std::string* codec) {
  cv::VideoWriter writer;
  for (const char* fourcc : {"avc1", "mp4v"}) {
    if (writer.open(path.string(), cv::CAP_FFMPEG,
                    cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps, size,
                    true)) {
      *codec = fourcc;
      if (*codec != "avc1") {
        spdlog::warn("this OpenCV cannot write H.264 ('avc1'); writing MPEG-4 part 2 ('mp4v')");
      }
      return writer;
    }
  }
  ThrowInput(
      "cannot write a video to {} (neither H.264 nor MPEG-4 encoding is available for "
      "this extension; use .mp4)",
      path.string());
}

void PutText(cv::Mat& image, const std::string& text, cv::Point origin, double scale) {
  cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3,
              cv::LINE_8);
  cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1,
              cv::LINE_8);
}

}  // namespace

void WildShowOptions::Check() const {
  if (sequence_index < 0) ThrowInput("wild show: --seq must be >= 0 (got {})", sequence_index);
  if (preroll < 0) ThrowInput("wild show: --preroll must be >= 0 frames (got {})", preroll);
  if (!(scale > 0 && scale <= 4))
    ThrowInput("wild show: --scale must be in (0, 4] (got {})", scale);
  if (out.empty()) ThrowInput("wild show: --out is required");
  if (!out.parent_path().empty() && !fs::is_directory(out.parent_path())) {
    ThrowInput("wild show: cannot write {}: directory {} does not exist", out.string(),
               out.parent_path().string());
  }
}

Eigen::Vector2d ScalePixel(const Eigen::Vector2d& pixel, double scale) {
  return (pixel.array() + 0.5) * scale - 0.5;
}

WildShowResult ShowWildSequence(const WildDataset& dataset, const WildShowOptions& options) {
  options.Check();
  const WildSequence& sequence = dataset.motion(static_cast<std::size_t>(options.sequence_index));
  WildFrames frames =
      dataset.Frames(static_cast<std::size_t>(options.sequence_index), options.preroll);
  const Rig& rig = dataset.rig();
  const int n = static_cast<int>(rig.size());
  const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + columns - 1) / columns;
  int cell_width = 1, cell_height = 1;
  for (const Camera& camera : rig.cameras()) {
    cell_width =
        std::max(cell_width, static_cast<int>(std::lround(options.scale * camera.width())));
    cell_height =
        std::max(cell_height, static_cast<int>(std::lround(options.scale * camera.height())));
  }
  cv::Size size(columns * cell_width, rows * cell_height + kWildShowBannerHeight);
  size.width += size.width % 2;
  size.height += size.height % 2;

  WildShowResult result;
  result.width = size.width;
  result.height = size.height;
  result.preroll = frames.preroll();
  // Marker pixels in the canvas, per camera (none where the camera does not see the point).
  struct Marker {
    cv::Point centre;
    cv::Scalar colour;
  };
  std::vector<Marker> markers;
  const int radius = std::max(3, cell_height / 12);
  // Each view's cell: its own size scaled like the largest view's, at the cell's top left.
  std::vector<cv::Size> cell_sizes;
  std::vector<cv::Point> origins;
  for (int k = 0; k < n; ++k) {
    const Camera& camera = rig.cameras()[k];
    const cv::Size cell_size(
        std::max(1, static_cast<int>(std::lround(options.scale * camera.width()))),
        std::max(1, static_cast<int>(std::lround(options.scale * camera.height()))));
    const cv::Point origin((k % columns) * cell_width,
                           kWildShowBannerHeight + (k / columns) * cell_height);
    cell_sizes.push_back(cell_size);
    origins.push_back(origin);
    for (const auto& [point, colour, names] :
         {std::tuple{sequence.start_head, kStartColour, &result.views_seeing_start},
          std::tuple{sequence.end_head, kEndColour, &result.views_seeing_end}}) {
      if (!camera.Sees(point)) continue;
      const Eigen::Vector2d pixel = *camera.Project(point);
      const double x = ScalePixel(pixel, static_cast<double>(cell_size.width) / camera.width()).x();
      const double y =
          ScalePixel(pixel, static_cast<double>(cell_size.height) / camera.height()).y();
      markers.push_back(
          {origin + cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))),
           colour});
      names->push_back(camera.name());
    }
  }

  TemporaryVideo temporary(options.out);
  cv::VideoWriter writer = OpenWriter(temporary.path(), dataset.fps(), size, &result.codec);
  const WildBird* bird = dataset.FindBird(sequence.bird);
  WildFrame frame;
  cv::Mat canvas(size, CV_8UC3), cell;
  while (frames.Next(frame)) {
    canvas.setTo(cv::Scalar::all(0));
    for (int k = 0; k < n; ++k) {
      cv::resize(frame.views[k], cell, cell_sizes[k], 0, 0, cv::INTER_AREA);
      cell.copyTo(canvas(cv::Rect(origins[k], cell_sizes[k])));
      PutText(canvas, rig.cameras()[k].name(), origins[k] + cv::Point(2, cell_sizes[k].height - 3),
              0.3);
    }
    for (const Marker& m : markers) {
      cv::circle(canvas, m.centre, radius + 3, m.colour, 1, cv::LINE_8);
      cv::circle(canvas, m.centre, radius, m.colour, cv::FILLED, cv::LINE_8);
    }
    PutText(canvas,
            fmt::format("seq {} bird {} frame {} ({}/{}){}", sequence.seq_id,
                        bird ? bird->name : std::to_string(sequence.bird.value()),
                        frame.frame.value(), frame.frame.value() - sequence.start_frame.value(),
                        sequence.length(), frame.preroll ? " pre-roll" : ""),
            cv::Point(4, 16), 0.4);
    writer.write(canvas);
    ++result.frames;
  }
  writer.release();
  temporary.Commit(options.out);
  return result;
}

}  // namespace aviary
