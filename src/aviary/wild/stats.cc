#include "aviary/wild/stats.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "aviary/wild/evaluate.h"

namespace aviary {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Number(double v, const char* format = "{:.3g}") {
  return std::isnan(v) ? "-" : fmt::format(fmt::runtime(format), v);
}

nlohmann::json JsonNumber(double v) {
  return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
}

}  // namespace

double LinearQuantile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return values[below] + fraction * (values[above] - values[below]);
}

WildStats PaperWildStats() {
  WildStats paper;
  paper.stationary_count = 1098;
  paper.motion_count = 986;
  paper.stationary_seconds = {3.7, 17.6, 165};
  paper.motion_frames = {35, 63, 180};
  paper.mean_motion_distance_m = 1.9;
  return paper;
}

WildStats ComputeWildStats(const WildDataset& dataset) {
  std::vector<double> stationary_seconds, motion_frames;
  double distance_sum = 0;
  for (const WildSequence& s : dataset.sequences()) {
    if (s.kind == SequenceKind::kStationary) {
      stationary_seconds.push_back(static_cast<double>(s.length()) / dataset.fps());
    } else {
      motion_frames.push_back(static_cast<double>(s.length()));
      distance_sum += (s.end_head - s.start_head).norm();
    }
  }
  WildStats stats;
  stats.stationary_count = static_cast<long>(stationary_seconds.size());
  stats.motion_count = static_cast<long>(motion_frames.size());
  for (std::size_t i = 0; i < kWildStatQuantiles.size(); ++i) {
    stats.stationary_seconds[i] = LinearQuantile(stationary_seconds, kWildStatQuantiles[i]);
    stats.motion_frames[i] = LinearQuantile(motion_frames, kWildStatQuantiles[i]);
  }
  stats.mean_motion_distance_m =
      motion_frames.empty() ? kNaN : distance_sum / static_cast<double>(motion_frames.size());
  return stats;
}

std::string FormatWildStats(const WildStats& stats) {
  const WildStats paper = PaperWildStats();
  std::string text = fmt::format("{} stationary and {} motion sequences (paper: {} and {})\n",
                                 stats.stationary_count, stats.motion_count, paper.stationary_count,
                                 paper.motion_count);
  text += fmt::format("{:<38} {:>9} {:>9} {:>7}\n", "statistic", "dataset", "paper", "ratio");
  auto row = [&](const std::string& name, double value, double reference) {
    text += fmt::format("{:<38} {:>9} {:>9} {:>7}\n", name, Number(value), Number(reference),
                        Number(value / reference, "{:.2f}"));
  };
  const char* const names[] = {"10th", "50th", "90th"};
  for (std::size_t i = 0; i < 3; ++i) {
    row(fmt::format("stationary duration {} percentile, s", names[i]), stats.stationary_seconds[i],
        paper.stationary_seconds[i]);
  }
  for (std::size_t i = 0; i < 3; ++i) {
    row(fmt::format("motion length {} percentile, frames", names[i]), stats.motion_frames[i],
        paper.motion_frames[i]);
  }
  row("motion start-to-end head distance, m", stats.mean_motion_distance_m,
      paper.mean_motion_distance_m);
  return text;
}

nlohmann::json WildStatsToJson(const WildStats& stats) {
  const WildStats paper = PaperWildStats();
  nlohmann::json j;
  j["stationary_count"] = stats.stationary_count;
  j["motion_count"] = stats.motion_count;
  auto entry = [](double value, double reference) {
    return nlohmann::json{{"value", JsonNumber(value)},
                          {"paper", reference},
                          {"ratio", JsonNumber(value / reference)}};
  };
  const char* const keys[] = {"p10", "p50", "p90"};
  for (std::size_t i = 0; i < 3; ++i) {
    j["stationary_seconds"][keys[i]] =
        entry(stats.stationary_seconds[i], paper.stationary_seconds[i]);
    j["motion_frames"][keys[i]] = entry(stats.motion_frames[i], paper.motion_frames[i]);
  }
  j["mean_motion_distance_m"] = entry(stats.mean_motion_distance_m, paper.mean_motion_distance_m);
  return j;
}

std::string DescribeWildDataset(const WildDataset& dataset) {
  struct BirdCounts {
    long stationary = 0, motion = 0, motion_frames = 0, songs = 0;
  };
  std::map<bird_t, BirdCounts> per_bird;
  std::array<long, 3> bins{};
  long stationary = 0, motion = 0;
  for (const WildSequence& s : dataset.sequences()) {
    BirdCounts& counts = per_bird[s.bird];
    if (s.kind == SequenceKind::kStationary) {
      ++stationary;
      ++counts.stationary;
    } else {
      ++motion;
      ++counts.motion;
      counts.motion_frames += s.length();
      ++bins[WildLengthBin(s.length())];
    }
  }
  for (const WildSong& song : dataset.songs()) ++per_bird[song.bird].songs;

  std::string text = fmt::format(
      "{}: WILD dataset, segment {}, {} frames at {:.4g} Hz ({:.1f} s), {} cameras calibrated\n",
      dataset.dir().string(), dataset.manifest().segment, dataset.frames(), dataset.fps(),
      static_cast<double>(dataset.frames()) / dataset.fps(), dataset.rig().size());
  text += fmt::format("sequences: {} stationary, {} motion (the WILD task)\n", stationary, motion);
  text += fmt::format("motion lengths: {} of <=100 frames, {} of 101-300, {} of >300\n", bins[0],
                      bins[1], bins[2]);
  text += fmt::format("songs: {}\n", dataset.songs().size());
  text += fmt::format("{:>6}  {:<20} {:<6} {:>10} {:>7} {:>9} {:>6}\n", "bird", "name", "sex",
                      "stationary", "motion", "motion s", "songs");
  for (const WildBird& bird : dataset.birds()) {
    const BirdCounts& c = per_bird[bird.id];
    text += fmt::format("{:>6}  {:<20} {:<6} {:>10} {:>7} {:>9.2f} {:>6}\n", bird.id.value(),
                        bird.name, ToString(bird.sex), c.stationary, c.motion,
                        static_cast<double>(c.motion_frames) / dataset.fps(), c.songs);
  }
  if (!dataset.has_recording()) {
    text += "recording: none (no recording directory: the dataset was made without rendering)\n";
  } else {
    const Recording& r = dataset.recording();
    const RecordingCamera& first = r.cameras().front();
    text += fmt::format("recording: {}, {} cameras, {} frames in common, {:.4g} Hz, {}x{}\n",
                        r.dir().string(), r.cameras().size(), r.common_frame_count(), r.fps(),
                        first.width, first.height);
  }
  return text;
}

}  // namespace aviary
