// Training images and targets: simulated datasets and COCO annotations (no libtorch here).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "aviary/detect/learned/training.h"
#include "aviary/io/frame_reader.h"
#include "aviary/io/instance_io.h"
#include "aviary/io/recording.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TrainingImage MakeImage(const cv::Mat& bgr, const cv::Mat& ids, double scale, int core_erosion,
                        double centre_sigma, std::string name) {
  TrainingImage image;
  image.name = std::move(name);
  cv::Mat scaled_ids = ids;
  if (scale != 1) {
    cv::resize(bgr, image.bgr, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::resize(ids, scaled_ids, image.bgr.size(), 0, 0, cv::INTER_NEAREST);
  } else {
    image.bgr = bgr.clone();
  }
  TargetsFromInstances(scaled_ids, &image.bird, &image.core, core_erosion);
  if (centre_sigma > 0)
    CentreTargetsFromInstances(scaled_ids, centre_sigma, &image.centre, &image.offset);
  return image;
}

void CheckCentreSigma(double sigma) {
  if (!(sigma == 0 || (sigma >= 0.5 && sigma <= 32))) {
    ThrowInput("--centre-sigma {}: outside 0.5..32 pixels", sigma);
  }
}

// Both loaders take the core erosion; one message for both.
void CheckCoreErosion(int core_erosion) {
  if (!(core_erosion >= 1 && core_erosion <= 8)) {
    ThrowInput("--core-erosion {}: outside 1..8 pixels", core_erosion);
  }
}

}  // namespace

void TargetsFromInstances(const cv::Mat& ids_in, cv::Mat* bird, cv::Mat* core, int core_erosion) {
  AVIARY_CHECK(ids_in.type() == CV_8UC1 || ids_in.type() == CV_32S);
  AVIARY_CHECK(core_erosion >= 1);
  cv::Mat ids;
  ids_in.convertTo(ids, CV_32S);
  *bird = cv::Mat::zeros(ids.size(), CV_8UC1);
  *core = cv::Mat::zeros(ids.size(), CV_8UC1);
  // A bird pixel is on its bird's edge when a pixel of its 3x3 neighbourhood (inside the
  // image) is another bird or background. Its depth is the chessboard distance to the nearest
  // edge pixel (OpenCV's distanceTransform, DIST_C; edges 0): a pixel is core when its depth
  // is at least `core_erosion`, i.e. each bird eroded on its own by that many pixels, so that
  // two birds that touch are two cores.
  cv::Mat not_edge(ids.size(), CV_8UC1, cv::Scalar(1));
  for (int r = 0; r < ids.rows; ++r) {
    const int* row = ids.ptr<int>(r);
    for (int c = 0; c < ids.cols; ++c) {
      const int id = row[c];
      if (id == 0) continue;
      bird->at<uchar>(r, c) = 1;
      bool inner = true;
      for (int dr = -1; dr <= 1 && inner; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || cc < 0 || rr >= ids.rows || cc >= ids.cols) continue;
          if (ids.at<int>(rr, cc) != id) {
            inner = false;
            break;
          }
        }
      }
      if (!inner) not_edge.at<uchar>(r, c) = 0;
    }
  }
  cv::Mat depth;
  if (static_cast<std::size_t>(cv::countNonZero(not_edge)) == not_edge.total()) {
    depth = cv::Mat(ids.size(), CV_32F, cv::Scalar(1e9));  // no edge at all: every bird is inner
  } else {
    cv::distanceTransform(not_edge, depth, cv::DIST_C, 3, CV_32F);
  }
  // Birds too small to keep a core at that depth keep their deepest pixels (all of them when
  // even a one-pixel erosion leaves nothing).
  std::map<int, float> deepest;
  for (int r = 0; r < ids.rows; ++r) {
    const int* row = ids.ptr<int>(r);
    const float* d = depth.ptr<float>(r);
    for (int c = 0; c < ids.cols; ++c) {
      if (row[c] == 0) continue;
      auto [it, added] = deepest.emplace(row[c], d[c]);
      if (!added) it->second = std::max(it->second, d[c]);
    }
  }
  for (int r = 0; r < ids.rows; ++r) {
    const int* row = ids.ptr<int>(r);
    const float* d = depth.ptr<float>(r);
    for (int c = 0; c < ids.cols; ++c) {
      if (row[c] == 0) continue;
      const float need = std::min(static_cast<float>(core_erosion), deepest[row[c]]);
      if (d[c] >= need) core->at<uchar>(r, c) = 1;
    }
  }
}

void CentreTargetsFromInstances(const cv::Mat& ids_in, double sigma, cv::Mat* centre,
                                cv::Mat* offset) {
  AVIARY_CHECK(ids_in.type() == CV_8UC1 || ids_in.type() == CV_32S);
  AVIARY_CHECK(sigma > 0);
  cv::Mat ids;
  ids_in.convertTo(ids, CV_32S);
  // Centroids of the visible masks.
  std::map<int, cv::Point2d> sum;
  std::map<int, long> count;
  for (int r = 0; r < ids.rows; ++r) {
    const int* row = ids.ptr<int>(r);
    for (int c = 0; c < ids.cols; ++c) {
      if (row[c] == 0) continue;
      sum[row[c]] += cv::Point2d(c, r);
      ++count[row[c]];
    }
  }
  *centre = cv::Mat::zeros(ids.size(), CV_32F);
  *offset = cv::Mat::zeros(ids.size(), CV_32FC2);
  std::map<int, cv::Point2d> centroid;
  const int reach = static_cast<int>(std::ceil(3 * sigma));
  for (const auto& [id, s] : sum) {
    const cv::Point2d m = s / static_cast<double>(count[id]);
    centroid[id] = m;
    const int cx = static_cast<int>(std::lround(m.x)), cy = static_cast<int>(std::lround(m.y));
    for (int r = std::max(0, cy - reach); r <= std::min(ids.rows - 1, cy + reach); ++r) {
      float* h = centre->ptr<float>(r);
      for (int c = std::max(0, cx - reach); c <= std::min(ids.cols - 1, cx + reach); ++c) {
        const double d2 = (c - m.x) * (c - m.x) + (r - m.y) * (r - m.y);
        h[c] = std::max(h[c], static_cast<float>(std::exp(-d2 / (2 * sigma * sigma))));
      }
    }
    if (cx >= 0 && cy >= 0 && cx < ids.cols && cy < ids.rows) centre->at<float>(cy, cx) = 1;
  }
  for (int r = 0; r < ids.rows; ++r) {
    const int* row = ids.ptr<int>(r);
    cv::Vec2f* o = offset->ptr<cv::Vec2f>(r);
    for (int c = 0; c < ids.cols; ++c) {
      if (row[c] == 0) continue;
      const cv::Point2d& m = centroid[row[c]];
      o[c] = cv::Vec2f(static_cast<float>(m.x - c), static_cast<float>(m.y - r));
    }
  }
}

TrainingSets LoadSimulatedTrainingSets(const fs::path& dataset, const SimulatedSetOptions& options) {
  if (options.frames < 2) ThrowInput("--frames {}: at least 2 frames are needed", options.frames);
  if (!(options.held_out_fraction > 0 && options.held_out_fraction < 1)) {
    ThrowInput("--held-out {}: a fraction in (0, 1) expected", options.held_out_fraction);
  }
  if (!(options.input_scale >= 0.25 && options.input_scale <= 1)) {
    ThrowInput("--input-scale {}: outside 0.25..1", options.input_scale);
  }
  CheckCoreErosion(options.core_erosion);
  CheckCentreSigma(options.centre_sigma);
  if (!fs::is_directory(dataset)) ThrowInput("{}: dataset directory does not exist", dataset.string());
  const fs::path instances_dir = dataset / "truth" / "instances";
  if (!fs::is_directory(instances_dir)) {
    ThrowInput("{} does not exist: training needs a simulated dataset with rendered truth (not "
               "--no-render)",
               instances_dir.string());
  }
  const Recording recording = Recording::Open(dataset / "recording");
  MultiViewReader reader(recording);
  std::vector<InstanceReader> truth;
  for (const auto& name : reader.camera_names()) {
    truth.emplace_back(instances_dir, name);
    const RecordingCamera* camera = recording.Find(name);
    if (truth.back().width() != camera->width || truth.back().height() != camera->height) {
      ThrowInput("{}: {}x{} instance maps, but camera {}'s video is {}x{}",
                 InstanceFilePath(instances_dir, name).string(), truth.back().width(),
                 truth.back().height(), name, camera->width, camera->height);
    }
  }
  const long total = std::min(reader.frame_count(), truth.empty() ? 0L : truth[0].frame_count());
  if (total < options.frames) {
    ThrowInput("{}: {} frames with truth, fewer than the {} asked for", dataset.string(), total,
               options.frames);
  }
  // Evenly spaced frames, skipping the first second-ish (the simulator's birds start perched
  // in a row: frame 0 is not typical).
  std::vector<long> frames;
  for (int i = 0; i < options.frames; ++i) {
    frames.push_back(static_cast<long>((i + 0.5) * total / options.frames));
  }
  const int held_out = std::max(1, static_cast<int>(std::lround(options.frames * options.held_out_fraction)));
  TrainingSets sets;
  sets.frame_width = recording.cameras().at(0).width;
  std::vector<long> next(truth.size(), 0);
  std::vector<cv::Mat> views;
  cv::Mat ids;
  for (int i = 0; i < options.frames; ++i) {
    const long f = frames[i];
    reader.Seek(frame_t(f));
    if (!reader.Read(views)) ThrowInput("{}: the videos end before frame {}", dataset.string(), f);
    for (std::size_t v = 0; v < truth.size(); ++v) {
      while (next[v] <= f) {
        if (!truth[v].Read(&ids)) {
          ThrowInput("{}: instance maps end before frame {}",
                     InstanceFilePath(instances_dir, reader.camera_names()[v]).string(), f);
        }
        ++next[v];
      }
      auto& set = i < options.frames - held_out ? sets.train : sets.held_out;
      set.push_back(MakeImage(views[v], ids, options.input_scale, options.core_erosion,
                              options.centre_sigma,
                              fmt::format("{}@{}", reader.camera_names()[v], f)));
    }
  }
  return sets;
}

TrainingSets LoadSimulatedTrainingSets(const std::vector<fs::path>& datasets,
                                       const SimulatedSetOptions& options) {
  if (datasets.empty()) ThrowInput("--dataset: no dataset given");
  TrainingSets all;
  for (std::size_t i = 0; i < datasets.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (datasets[j] == datasets[i]) {
        ThrowInput("--dataset: {} is given twice", datasets[i].string());
      }
    }
    TrainingSets one = LoadSimulatedTrainingSets(datasets[i], options);
    if (i > 0 && one.frame_width != all.frame_width) {
      // One model has one reference width (the frames it learned bird sizes at).
      ThrowInput(
          "--dataset: {}'s videos are {} pixels wide, {}'s {}: the datasets of one model "
          "need one frame width",
          datasets[i].string(), one.frame_width, datasets[0].string(), all.frame_width);
    }
    all.frame_width = one.frame_width;
    for (auto* set : {&one.train, &one.held_out}) {
      for (TrainingImage& image : *set) image.name = datasets[i].string() + ":" + image.name;
    }
    std::move(one.train.begin(), one.train.end(), std::back_inserter(all.train));
    std::move(one.held_out.begin(), one.held_out.end(), std::back_inserter(all.held_out));
  }
  return all;
}

namespace {

[[noreturn]] void CocoFail(const fs::path& path, const std::string& what) {
  ThrowInput("{}: {}", path.string(), what);
}

json ReadCoco(const fs::path& path) {
  std::ifstream in(path);
  if (!in) ThrowInput("{}: cannot open the COCO annotation file", path.string());
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::exception& e) {
    CocoFail(path, fmt::format("not valid JSON ({})", e.what()));
  }
  if (!doc.is_object() || !doc.contains("images") || !doc["images"].is_array() ||
      !doc.contains("annotations") || !doc["annotations"].is_array()) {
    CocoFail(path, "a COCO file needs the arrays \"images\" and \"annotations\"");
  }
  return doc;
}

// Paints one annotation's segmentation with `label` into `ids` (CV_32S).
void Paint(const fs::path& path, const json& annotation, int label, cv::Mat* ids) {
  const std::string where =
      fmt::format("annotation {}", annotation.contains("id") ? annotation["id"].dump() : "?");
  if (!annotation.contains("segmentation")) CocoFail(path, where + " has no segmentation");
  const json& s = annotation["segmentation"];
  try {
    if (s.is_array()) {
      std::vector<std::vector<cv::Point>> polygons;
      for (const json& polygon : s) {
        const auto xy = polygon.get<std::vector<double>>();
        if (xy.size() < 6 || xy.size() % 2 != 0) {
          CocoFail(path, where + ": a polygon needs an even number (>= 6) of coordinates");
        }
        std::vector<cv::Point> points;
        for (std::size_t i = 0; i < xy.size(); i += 2) {
          points.emplace_back(static_cast<int>(std::lround(xy[i])),
                              static_cast<int>(std::lround(xy[i + 1])));
        }
        polygons.push_back(std::move(points));
      }
      cv::fillPoly(*ids, polygons, cv::Scalar(label));
    } else if (s.is_object()) {
      if (s.contains("counts") && s["counts"].is_string()) {
        CocoFail(path, where + ": compressed RLE (a counts string) is not supported; use "
                               "polygons or uncompressed RLE (a counts array)");
      }
      const auto counts = s.at("counts").get<std::vector<long>>();
      const auto size = s.at("size").get<std::vector<int>>();
      if (size.size() != 2 || size[0] != ids->rows || size[1] != ids->cols) {
        CocoFail(path, where + ": RLE size differs from the image's");
      }
      // Uncompressed COCO RLE: alternating runs of 0s and 1s, starting with 0s, over the
      // pixels in column-major order.
      long at = 0;
      const long total = static_cast<long>(ids->rows) * ids->cols;
      for (std::size_t i = 0; i < counts.size(); ++i) {
        if (counts[i] < 0 || at + counts[i] > total) {
          CocoFail(path, where + ": RLE counts run past the image");
        }
        if (i % 2 == 1) {
          for (long p = at; p < at + counts[i]; ++p) {
            ids->at<int>(static_cast<int>(p % ids->rows), static_cast<int>(p / ids->rows)) = label;
          }
        }
        at += counts[i];
      }
    } else {
      CocoFail(path, where + ": segmentation must be polygons or an RLE object");
    }
  } catch (const json::exception& e) {
    CocoFail(path, fmt::format("{}: {}", where, e.what()));
  }
}

struct CocoImage {
  std::string file_name;
  int width = 0, height = 0;
  std::vector<const json*> annotations;
};

std::map<long, CocoImage> CocoImages(const fs::path& path, const json& doc) {
  std::map<long, CocoImage> images;
  try {
    for (const json& image : doc["images"]) {
      CocoImage entry{image.at("file_name").get<std::string>(), image.at("width").get<int>(),
                      image.at("height").get<int>(), {}};
      if (entry.width <= 0 || entry.height <= 0) {
        CocoFail(path, fmt::format("image {}: size must be positive", entry.file_name));
      }
      if (!images.emplace(image.at("id").get<long>(), entry).second) {
        CocoFail(path, fmt::format("image id {} appears twice", image.at("id").dump()));
      }
    }
    for (const json& annotation : doc["annotations"]) {
      const long id = annotation.at("image_id").get<long>();
      const auto it = images.find(id);
      if (it == images.end()) {
        CocoFail(path, fmt::format("annotation {} names image {}, which is not in \"images\"",
                                   annotation.value("id", -1L), id));
      }
      it->second.annotations.push_back(&annotation);
    }
  } catch (const json::exception& e) {
    CocoFail(path, e.what());
  }
  return images;
}

cv::Mat InstanceMap(const fs::path& path, const CocoImage& image) {
  cv::Mat ids = cv::Mat::zeros(image.height, image.width, CV_32S);
  int label = 0;
  for (const json* annotation : image.annotations) Paint(path, *annotation, ++label, &ids);
  return ids;
}

}  // namespace

cv::Mat CocoInstanceMap(const fs::path& annotations, const std::string& file_name) {
  const json doc = ReadCoco(annotations);
  for (const auto& [id, image] : CocoImages(annotations, doc)) {
    if (image.file_name == file_name) return InstanceMap(annotations, image);
  }
  ThrowInput("{}: no image named {}", annotations.string(), file_name);
}

std::vector<TrainingImage> LoadCocoTrainingImages(const fs::path& annotations,
                                                  const fs::path& images_dir, double input_scale,
                                                  int core_erosion, double centre_sigma) {
  CheckCoreErosion(core_erosion);
  CheckCentreSigma(centre_sigma);
  const json doc = ReadCoco(annotations);
  std::vector<TrainingImage> out;
  for (const auto& [id, image] : CocoImages(annotations, doc)) {
    const fs::path file = images_dir / image.file_name;
    const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (bgr.empty()) {
      ThrowInput("{}: cannot read image {} named by {}", file.string(), image.file_name,
                 annotations.string());
    }
    if (bgr.cols != image.width || bgr.rows != image.height) {
      ThrowInput("{}: {}x{} pixels, but {} says {}x{}", file.string(), bgr.cols, bgr.rows,
                 annotations.string(), image.width, image.height);
    }
    out.push_back(MakeImage(bgr, InstanceMap(annotations, image), input_scale, core_erosion,
                            centre_sigma, image.file_name));
  }
  if (out.empty()) ThrowInput("{}: no images", annotations.string());
  return out;
}

double PixelCounts::precision() const {
  const long long found = true_positive + false_positive;
  return found == 0 ? 0.0 : static_cast<double>(true_positive) / found;
}

double PixelCounts::recall() const {
  const long long truth = true_positive + false_negative;
  return truth == 0 ? 0.0 : static_cast<double>(true_positive) / truth;
}

}  // namespace aviary
