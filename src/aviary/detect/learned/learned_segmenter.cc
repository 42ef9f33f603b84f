// The network, its model file and the segmenter (libtorch translation unit 1 of 2).
#include "aviary/detect/learned/learned_segmenter.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <opencv2/imgproc.hpp>

#include "aviary/detect/learned/segnet_net.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"

namespace aviary {
namespace learned {
namespace {

namespace fs = std::filesystem;
namespace F = torch::nn::functional;

constexpr const char* kMagic = "aviary-segnet";
constexpr std::size_t kMaxHeaderBytes = 1 << 16;

torch::nn::Conv2d Conv(int in, int out, int stride = 1) {
  return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).stride(stride).padding(1));
}

// FNV-1a, 64 bit: a payload checksum in a dozen lines (no checksum library is among the
// project's dependencies); it catches truncation and accidental damage, not tampering.
std::uint64_t Fnv1a(const std::string& bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

template <typename T>
void Append(std::string* out, T value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// The parameters, in the module's registration order: per tensor its name (u32 length and
// bytes), its rank (u32), its sizes (i64 each) and its float32 values.
std::string Payload(SegNet& net) {
  static_assert(std::endian::native == std::endian::little, "the model file is little-endian");
  std::string out;
  for (const auto& item : net->named_parameters()) {
    const torch::Tensor t = item.value().detach().to(torch::kCPU, torch::kFloat).contiguous();
    Append<std::uint32_t>(&out, static_cast<std::uint32_t>(item.key().size()));
    out += item.key();
    Append<std::uint32_t>(&out, static_cast<std::uint32_t>(t.dim()));
    for (const auto size : t.sizes()) Append<std::int64_t>(&out, size);
    out.append(reinterpret_cast<const char*>(t.data_ptr<float>()), t.numel() * sizeof(float));
  }
  return out;
}

std::string HeaderText(const LearnedModelInfo& info, const std::string& payload) {
  // Always the current version: the fields below are its fields.
  std::string text = fmt::format("{} {}\n", kMagic, LearnedModelInfo::kFormatVersion);
  text += fmt::format("widths {}\n", fmt::join(info.widths, " "));
  text += fmt::format("input_scale {}\n", info.input_scale);
  text += fmt::format("reference_width {}\n", info.reference_width);
  text += fmt::format("threshold {}\n", info.threshold);
  text += fmt::format("core_threshold {}\n", info.core_threshold);
  text +=
      fmt::format("head {}\n", info.head == LearnedModelInfo::Head::kCentre ? "centre" : "core");
  text += fmt::format("peak_radius {}\n", info.peak_radius);
  text += fmt::format("min_area {}\n", info.min_area);
  text += fmt::format("min_score {}\n", info.min_score);
  std::string trained_on = info.trained_on;
  for (char& c : trained_on) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  text += fmt::format("trained_on {}\n", trained_on);
  text += fmt::format("payload_bytes {}\n", payload.size());
  text += fmt::format("payload_fnv1a64 {:016x}\n", Fnv1a(payload));
  text += "end\n";
  return text;
}

void CheckInfo(const LearnedModelInfo& info, const std::string& where) {
  if (info.widths.size() < 2 || info.widths.size() > 5) {
    ThrowInput("{}: {} widths; 2 to 5 levels expected", where, info.widths.size());
  }
  for (int w : info.widths) {
    if (w < 1 || w > 512) ThrowInput("{}: width {} outside 1..512", where, w);
  }
  if (!(info.input_scale >= 0.25 && info.input_scale <= 1)) {
    ThrowInput("{}: input_scale {} outside 0.25..1", where, info.input_scale);
  }
  if (!(info.threshold > 0 && info.threshold < 1) ||
      !(info.core_threshold > 0 && info.core_threshold < 1)) {
    ThrowInput("{}: thresholds must lie in (0, 1)", where);
  }
  if (info.reference_width < 0 || info.reference_width > 100000) {
    ThrowInput("{}: reference_width {} outside 0..100000", where, info.reference_width);
  }
  if (info.min_area < 1) ThrowInput("{}: min_area {} is not positive", where, info.min_area);
  if (info.peak_radius < 1 || info.peak_radius > 32) {
    ThrowInput("{}: peak_radius {} outside 1..32", where, info.peak_radius);
  }
  if (!(info.min_score >= 0 && info.min_score < 1)) {
    ThrowInput("{}: min_score {} outside [0, 1)", where, info.min_score);
  }
}

struct ParsedFile {
  LearnedModelInfo info;
  std::uint64_t payload_bytes = 0, payload_hash = 0;
  std::streamoff payload_offset = 0;
};

ParsedFile ParseHeader(const fs::path& path, std::ifstream& in) {
  const std::string name = path.string();
  auto fail = [&](const std::string& what) -> void {
    ThrowInput("{}: not a valid learned segmenter model ({}); make one with aviary detect train",
               name, what);
  };
  ParsedFile parsed;
  std::string line;
  std::size_t read = 0;
  bool have[6] = {};
  bool ended = false;
  int line_number = 0;
  while (!ended && std::getline(in, line)) {
    ++line_number;
    if (in.eof()) fail("the header has no 'end' line: truncated");  // a line cut short
    read += line.size() + 1;
    if (read > kMaxHeaderBytes) fail("no header end within 64 KiB");
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    if (line_number == 1) {
      int version = 0;
      if (key != kMagic) fail("it does not start with 'aviary-segnet'");
      if (!(fields >> version)) fail("no format version on line 1");
      if (version < 1 || version > LearnedModelInfo::kFormatVersion) {
        ThrowInput("{}: model format version {}, but this Aviary reads versions 1 to {}; retrain "
                   "with this version's aviary detect train",
                   name, version, LearnedModelInfo::kFormatVersion);
      }
      parsed.info.version = version;
      continue;
    }
    auto number = [&](auto* value) {
      if (!(fields >> *value)) fail(fmt::format("line {}: bad value for {}", line_number, key));
    };
    if (key == "widths") {
      parsed.info.widths.clear();
      int w;
      while (fields >> w) parsed.info.widths.push_back(w);
      have[0] = true;
    } else if (key == "input_scale") {
      number(&parsed.info.input_scale);
      have[1] = true;
    } else if (key == "threshold") {
      number(&parsed.info.threshold);
      have[2] = true;
    } else if (key == "core_threshold") {
      number(&parsed.info.core_threshold);
      have[3] = true;
    } else if (key == "reference_width") {
      number(&parsed.info.reference_width);
    } else if (key == "min_area") {
      number(&parsed.info.min_area);
    } else if (key == "min_score" && parsed.info.version >= 2) {
      number(&parsed.info.min_score);
    } else if (key == "head" && parsed.info.version >= 3) {
      std::string head;
      fields >> head;
      if (head == "core") {
        parsed.info.head = LearnedModelInfo::Head::kCore;
      } else if (head == "centre") {
        parsed.info.head = LearnedModelInfo::Head::kCentre;
      } else {
        fail(fmt::format("line {}: head '{}' is neither core nor centre", line_number, head));
      }
    } else if (key == "peak_radius" && parsed.info.version >= 3) {
      number(&parsed.info.peak_radius);
    } else if (key == "trained_on") {
      parsed.info.trained_on = line.size() > key.size() + 1 ? line.substr(key.size() + 1) : "";
    } else if (key == "payload_bytes") {
      number(&parsed.payload_bytes);
      have[4] = true;
    } else if (key == "payload_fnv1a64") {
      std::string hex;
      fields >> hex;
      try {
        std::size_t used = 0;
        parsed.payload_hash = std::stoull(hex, &used, 16);
        if (used != hex.size()) throw std::invalid_argument(hex);
      } catch (const std::exception&) {
        fail(fmt::format("line {}: bad payload_fnv1a64", line_number));
      }
      have[5] = true;
    } else if (key == "end") {
      ended = true;
    } else {
      fail(fmt::format("line {}: unknown field '{}'", line_number, key));
    }
  }
  if (line_number == 0) fail("the file is empty");
  if (!ended) fail("the header has no 'end' line: truncated");
  const char* names[6] = {"widths", "input_scale", "threshold", "core_threshold", "payload_bytes",
                          "payload_fnv1a64"};
  for (int i = 0; i < 6; ++i) {
    if (!have[i]) fail(fmt::format("the header has no {}", names[i]));
  }
  CheckInfo(parsed.info, name);
  parsed.payload_offset = static_cast<std::streamoff>(read);
  return parsed;
}

// Reads the payload into a fresh network; InputError for any mismatch.
SegNet ReadPayload(const fs::path& path, const ParsedFile& parsed, std::ifstream& in) {
  const std::string name = path.string();
  std::error_code error;
  const auto size = fs::file_size(path, error);
  if (error) ThrowInput("{}: cannot read: {}", name, error.message());
  if (size != parsed.payload_offset + parsed.payload_bytes) {
    ThrowInput("{}: {} bytes of weights, but the header declares {}: truncated or damaged", name,
               size - std::min<std::uintmax_t>(size, parsed.payload_offset), parsed.payload_bytes);
  }
  std::string payload(parsed.payload_bytes, '\0');
  in.read(payload.data(), static_cast<std::streamsize>(payload.size()));
  if (static_cast<std::uint64_t>(in.gcount()) != parsed.payload_bytes) {
    ThrowInput("{}: the weights end early: truncated", name);
  }
  if (Fnv1a(payload) != parsed.payload_hash) {
    ThrowInput("{}: the weights do not match the header's checksum: the file is damaged", name);
  }
  SegNet net(parsed.info.widths, Outputs(parsed.info));
  std::size_t at = 0;
  auto take = [&](void* dst, std::size_t bytes) {
    if (payload.size() - at < bytes) ThrowInput("{}: the weights end inside a tensor", name);
    std::memcpy(dst, payload.data() + at, bytes);
    at += bytes;
  };
  torch::NoGradGuard no_grad;
  for (auto& item : net->named_parameters()) {
    std::uint32_t length = 0, rank = 0;
    take(&length, sizeof length);
    if (length > 1024) ThrowInput("{}: a tensor name of {} bytes", name, length);
    std::string key(length, '\0');
    take(key.data(), length);
    if (key != item.key()) {
      ThrowInput("{}: tensor '{}' where '{}' was expected (another architecture?)", name, key,
                 item.key());
    }
    take(&rank, sizeof rank);
    if (rank != item.value().dim()) ThrowInput("{}: tensor {} has rank {}", name, key, rank);
    for (std::uint32_t d = 0; d < rank; ++d) {
      std::int64_t extent = 0;
      take(&extent, sizeof extent);
      if (extent != item.value().size(d)) {
        ThrowInput("{}: tensor {} has size {} in dimension {}, {} expected", name, key, extent, d,
                   item.value().size(d));
      }
    }
    torch::Tensor& t = item.value();
    take(t.data_ptr<float>(), t.numel() * sizeof(float));
  }
  if (at != payload.size()) ThrowInput("{}: {} bytes after the last tensor", name, payload.size() - at);
  return net;
}

class LearnedSegmenter : public InstanceSegmenter {
 public:
  LearnedSegmenter(LearnedModelInfo info, std::vector<SegNet> nets, std::string description,
                   bool flip)
      : info_(std::move(info)),
        nets_(std::move(nets)),
        description_(std::move(description)),
        flip_(flip) {
    AVIARY_CHECK(!nets_.empty());
    for (SegNet& net : nets_) net->eval();
  }
  std::string Describe() const override { return description_; }

  LearnedMaps Maps(const cv::Mat& bgr) {
    AVIARY_CHECK(bgr.type() == CV_8UC3 && !bgr.empty());
    cv::Mat input = bgr;
    const double scale = info_.input_scale *
                         (info_.reference_width > 0 ? double(info_.reference_width) / bgr.cols : 1.0);
    if (std::abs(scale - 1) > 1e-9) {
      const cv::Size size(std::max(1, static_cast<int>(std::lround(bgr.cols * scale))),
                          std::max(1, static_cast<int>(std::lround(bgr.rows * scale))));
      cv::resize(bgr, input, size, 0, 0, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    }
    // An ensemble's maps are the mean of its networks' (probabilities and offsets alike).
    LearnedMaps maps = RunNetwork(nets_[0], input, torch::kCPU, flip_);
    const auto planes = [](LearnedMaps& m) {
      return std::array{&m.bird, &m.core, &m.offset_x, &m.offset_y};
    };
    for (std::size_t k = 1; k < nets_.size(); ++k) {
      LearnedMaps more = RunNetwork(nets_[k], input, torch::kCPU, flip_);
      const auto sum = planes(maps), add = planes(more);
      for (std::size_t i = 0; i < sum.size(); ++i) {
        if (!sum[i]->empty()) *sum[i] += *add[i];
      }
    }
    if (nets_.size() > 1) {
      for (cv::Mat* m : planes(maps)) {
        if (!m->empty()) *m *= 1.0 / static_cast<double>(nets_.size());
      }
    }
    // Back at full resolution the offsets are in full-resolution pixels, and so is the
    // seeds' window.
    const double to_full = double(bgr.cols) / input.cols;
    if (input.size() != bgr.size()) {
      cv::resize(maps.bird, maps.bird, bgr.size(), 0, 0, cv::INTER_LINEAR);
      cv::resize(maps.core, maps.core, bgr.size(), 0, 0, cv::INTER_LINEAR);
      if (!maps.offset_x.empty()) {
        cv::resize(maps.offset_x, maps.offset_x, bgr.size(), 0, 0, cv::INTER_LINEAR);
        cv::resize(maps.offset_y, maps.offset_y, bgr.size(), 0, 0, cv::INTER_LINEAR);
        maps.offset_x *= to_full;
        maps.offset_y *= double(bgr.rows) / input.rows;
      }
    }
    maps.peak_radius = std::max(1, static_cast<int>(std::lround(info_.peak_radius * to_full)));
    return maps;
  }

  std::vector<InstanceMask> Segment(const cv::Mat& bgr, camera_t camera, frame_t frame) override {
    const LearnedMaps maps = Maps(bgr);
    std::vector<InstanceMask> found =
        info_.head == LearnedModelInfo::Head::kCentre
            ? InstancesFromCentres(maps, info_, camera, frame)
            : InstancesFromMaps(maps.bird, maps.core, info_, camera, frame);
    if (info_.min_score > 0) {
      std::erase_if(found, [&](const InstanceMask& m) { return m.score < info_.min_score; });
    }
    return found;
  }

  const LearnedModelInfo& info() const { return info_; }
  SegNet& net() { return nets_[0]; }

 private:
  LearnedModelInfo info_;
  std::vector<SegNet> nets_;  // the model, then the ensemble's others (their maps averaged)
  std::string description_;
  bool flip_;
};

}  // namespace

int Outputs(const LearnedModelInfo& info) {
  return info.head == LearnedModelInfo::Head::kCentre ? 4 : 2;
}

SegNetImpl::SegNetImpl(const std::vector<int>& widths, int outputs) {
  AVIARY_CHECK(widths.size() >= 2 && (outputs == 2 || outputs == 4));
  for (std::size_t i = 0; i < widths.size(); ++i) {
    const int in = i == 0 ? 3 : widths[i - 1];
    torch::nn::Sequential level(Conv(in, widths[i], i == 0 ? 1 : 2), torch::nn::ReLU(),
                                Conv(widths[i], widths[i]), torch::nn::ReLU());
    down_.push_back(register_module(fmt::format("down{}", i), level));
  }
  for (std::size_t i = widths.size() - 1; i >= 1; --i) {
    torch::nn::Sequential level(Conv(widths[i] + widths[i - 1], widths[i - 1]), torch::nn::ReLU());
    up_.push_back(register_module(fmt::format("up{}", i), level));
  }
  head_ =
      register_module("head", torch::nn::Conv2d(torch::nn::Conv2dOptions(widths[0], outputs, 1)));
  if (outputs == 4) {
    // The centre heat map starts at a prior of 0.1 everywhere (bias -2.19, as CenterNet
    // does): at 0.5 the focal loss of the ~10^4 background pixels per centre swamps the start.
    torch::NoGradGuard no_grad;
    head_->bias[1].fill_(-2.19);
  }
}

torch::Tensor SegNetImpl::forward(torch::Tensor x) {
  std::vector<torch::Tensor> skips;
  for (auto& level : down_) {
    x = level->forward(x);
    skips.push_back(x);
  }
  for (std::size_t u = 0; u < up_.size(); ++u) {
    const torch::Tensor& skip = skips[skips.size() - 2 - u];
    x = F::interpolate(x, F::InterpolateFuncOptions()
                              .size(std::vector<int64_t>{skip.size(2), skip.size(3)})
                              .mode(torch::kBilinear)
                              .align_corners(false));
    x = up_[u]->forward(torch::cat({x, skip}, 1));
  }
  return head_->forward(x);
}

torch::Tensor ImagesToTensor(const std::vector<cv::Mat>& images) {
  AVIARY_CHECK(!images.empty());
  const int h = images[0].rows, w = images[0].cols;
  torch::Tensor out = torch::empty({static_cast<long>(images.size()), 3, h, w}, torch::kFloat);
  float* data = out.data_ptr<float>();
  for (std::size_t n = 0; n < images.size(); ++n) {
    const cv::Mat& image = images[n];
    AVIARY_CHECK(image.type() == CV_8UC3 && image.rows == h && image.cols == w);
    float* planes = data + n * 3 * h * w;
    for (int r = 0; r < h; ++r) {
      const cv::Vec3b* row = image.ptr<cv::Vec3b>(r);
      for (int c = 0; c < w; ++c) {
        for (int k = 0; k < 3; ++k) planes[(k * h + r) * w + c] = row[c][k] / 255.0f - 0.5f;
      }
    }
  }
  return out;
}

LearnedMaps RunNetwork(SegNet& net, const cv::Mat& bgr, torch::Device device, bool flip) {
  const int m = net->Multiple();
  const int h = (bgr.rows + m - 1) / m * m, w = (bgr.cols + m - 1) / m * m;
  cv::Mat padded = bgr;
  if (h != bgr.rows || w != bgr.cols) {
    cv::copyMakeBorder(bgr, padded, 0, h - bgr.rows, 0, w - bgr.cols, cv::BORDER_REPLICATE);
  }
  torch::NoGradGuard no_grad;
  // Channels-last (NHWC) input: libtorch's oneDNN convolutions then run in that layout, about
  // twice as fast on the CPU as on NCHW tensors (docs/detect.md "Cost of the network").
  const torch::Tensor input =
      ImagesToTensor({padded}).to(device).contiguous(torch::MemoryFormat::ChannelsLast);
  // Channels 0 and 1 are logits of probabilities; 2 and 3 (centre head) offsets, as they are.
  // (The forward passes' outputs are fresh tensors: changed in place.)
  torch::Tensor maps_tensor = net->forward(input);
  maps_tensor.narrow(1, 0, 2).sigmoid_();
  if (flip) {
    torch::Tensor mirrored = net->forward(input.flip({3})).flip({3});
    mirrored.narrow(1, 0, 2).sigmoid_();
    if (mirrored.size(1) == 4) mirrored.narrow(1, 2, 1).neg_();
    maps_tensor.add_(mirrored).mul_(0.5);
  }
  maps_tensor = maps_tensor.to(torch::kCPU).contiguous();
  const float* p = maps_tensor.data_ptr<float>();
  const cv::Rect inside(0, 0, bgr.cols, bgr.rows);
  auto plane = [&](int k) {
    return cv::Mat(h, w, CV_32F, const_cast<float*>(p + k * h * w))(inside).clone();
  };
  LearnedMaps maps;
  maps.bird = plane(0);
  maps.core = plane(1);
  if (maps_tensor.size(1) == 4) {
    maps.offset_x = plane(2);
    maps.offset_y = plane(3);
  }
  return maps;
}

void WriteLearnedModel(const fs::path& path, const LearnedModelInfo& info, SegNet& net) {
  CheckInfo(info, path.string());
  const std::string payload = Payload(net);
  WriteFileAtomically(path, HeaderText(info, payload) + payload);
}

PixelCounts CountPixels(SegNet& net, const LearnedModelInfo& info,
                        const std::vector<TrainingImage>& images, torch::Device device) {
  PixelCounts counts;
  const bool training = net->is_training();
  net->eval();
  for (const auto& image : images) {
    const LearnedMaps maps = RunNetwork(net, image.bgr, device);
    const cv::Mat found = maps.bird > info.threshold, truth = image.bird > 0;
    counts.true_positive += cv::countNonZero(found & truth);
    counts.false_positive += cv::countNonZero(found & ~truth);
    counts.false_negative += cv::countNonZero(~found & truth);
  }
  net->train(training);
  return counts;
}

}  // namespace learned

void KeepFreedMemory() {
#if defined(__GLIBC__)
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
    // Threads that start from here on share the main arena: a thread arena's heaps are at
    // most 64 MB each and one is unmapped whenever it empties, whatever the two settings
    // above say, and the pipeline runs the network in TBB worker threads.
    mallopt(M_ARENA_MAX, 1);
  });
#endif
}

LearnedModelInfo ReadLearnedModelInfo(const std::filesystem::path& model) {
  std::ifstream in(model, std::ios::binary);
  if (!in) ThrowInput("{}: cannot open the model file", model.string());
  return learned::ParseHeader(model, in).info;
}

std::unique_ptr<InstanceSegmenter> LoadLearnedSegmenter(const std::filesystem::path& model,
                                                        const LearnedSegmenterOptions& options) {
  const auto read = [](const std::filesystem::path& file, learned::ParsedFile* parsed) {
    if (std::filesystem::is_directory(file)) {
      ThrowInput("{}: is a directory, not a model file", file.string());
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) ThrowInput("{}: cannot open the model file", file.string());
    *parsed = learned::ParseHeader(file, in);
    return learned::ReadPayload(file, *parsed, in);
  };
  learned::ParsedFile parsed;
  std::vector<learned::SegNet> nets;
  nets.push_back(read(model, &parsed));
  for (const std::filesystem::path& other : options.ensemble) {
    learned::ParsedFile more;
    nets.push_back(read(other, &more));
    // The maps are averaged pixel by pixel: the same outputs at the same input size.
    const LearnedModelInfo& a = parsed.info;
    const LearnedModelInfo& b = more.info;
    std::vector<std::string> differ;
    if (b.head != a.head) differ.push_back("head");
    if (b.reference_width != a.reference_width) {
      differ.push_back(fmt::format("reference width {} against {}", b.reference_width,
                                   a.reference_width));
    }
    if (b.input_scale != a.input_scale) {
      differ.push_back(fmt::format("input scale {} against {}", b.input_scale, a.input_scale));
    }
    if (!differ.empty()) {
      ThrowInput("--segnet-ensemble: {} does not match {} ({}): an ensemble's maps are averaged "
                 "pixel by pixel",
                 other.string(), model.string(), fmt::join(differ, ", "));
    }
  }
  if (options.threads > 0) at::set_num_threads(options.threads);
  KeepFreedMemory();
  if (!(options.threshold >= 0 && options.threshold < 1) ||
      !(options.core_threshold >= 0 && options.core_threshold < 1) || options.min_area < 0) {
    ThrowInput("learned segmenter overrides: thresholds in [0, 1), min area >= 0 (0: the model's)");
  }
  LearnedModelInfo info = parsed.info;
  if (options.threshold > 0) info.threshold = options.threshold;
  if (options.core_threshold > 0) info.core_threshold = options.core_threshold;
  if (options.min_area > 0) info.min_area = options.min_area;
  if (!(options.min_score >= 0 && options.min_score <= 1)) {
    ThrowInput("--score-threshold must be in [0, 1] (got {})", options.min_score);
  }
  if (options.min_score > 0) info.min_score = options.min_score;
  // The values in use, the model's own or the run's overrides: what a log should show.
  std::string description =
      info.head == LearnedModelInfo::Head::kCentre
          ? fmt::format(
                "learned {} (centre head, threshold {}, peak threshold {}, peak radius "
                "{}, min area {})",
                model.string(), info.threshold, info.core_threshold, info.peak_radius,
                info.min_area)
          : fmt::format("learned {} (threshold {}, core threshold {}, min area {})", model.string(),
                        info.threshold, info.core_threshold, info.min_area);
  for (const std::filesystem::path& other : options.ensemble) {
    description += fmt::format(", averaged with {}", other.string());
  }
  if (options.flip) description += ", with its mirror image";
  return std::make_unique<learned::LearnedSegmenter>(info, std::move(nets), std::move(description),
                                                     options.flip);
}

LearnedMaps LearnedSegmenterMaps(InstanceSegmenter& segmenter, const cv::Mat& bgr) {
  auto* learned = dynamic_cast<learned::LearnedSegmenter*>(&segmenter);
  AVIARY_CHECK(learned != nullptr);
  return learned->Maps(bgr);
}

PixelCounts EvaluatePixels(InstanceSegmenter& segmenter, const std::vector<TrainingImage>& images) {
  auto* learned = dynamic_cast<learned::LearnedSegmenter*>(&segmenter);
  AVIARY_CHECK(learned != nullptr);
  return learned::CountPixels(learned->net(), learned->info(), images, torch::kCPU);
}

}  // namespace aviary
