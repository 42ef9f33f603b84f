#include "aviary/social/tracks_input.h"

#include <algorithm>
#include <map>

#include <spdlog/spdlog.h>

#include "aviary/util/csv.h"
#include "aviary/util/error.h"

namespace aviary {

std::vector<StationaryPeriod> StationaryPeriodsFromTracks(const std::filesystem::path& path,
                                                          double fps,
                                                          const TrackStationaryOptions& o) {
  if (!(fps > 0)) ThrowInput("fps must be > 0");
  CsvReader csv(path, {"frame", "x", "y", "z", "bird_id"});
  const int f_col = csv.Column("frame"), x_col = csv.Column("x"), y_col = csv.Column("y"),
            z_col = csv.Column("z"), id_col = csv.Column("bird_id");
  struct Row {
    long frame;
    Eigen::Vector3d x;
    int line;
  };
  std::map<long, std::vector<Row>> by_bird;
  long duplicates = 0;
  while (csv.Next()) {
    const long bird = csv.Int(id_col);
    if (bird < 0) continue;
    const long frame = csv.Int(f_col);
    if (frame < 0) ThrowInput("{}frame {} is negative", csv.Where(), frame);
    by_bird[bird].push_back({frame, {csv.Double(x_col), csv.Double(y_col), csv.Double(z_col)},
                             csv.line()});
  }
  std::vector<StationaryPeriod> periods;
  const int half = std::max(1, static_cast<int>(std::lround(o.smoothing_s * fps)));
  for (auto& [bird, rows] : by_bird) {
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.frame < b.frame; });
    // One position per frame: two tracks carrying the same identity at once keep the first.
    std::vector<Row> unique;
    for (const Row& r : rows) {
      if (!unique.empty() && unique.back().frame == r.frame) {
        ++duplicates;
        continue;
      }
      unique.push_back(r);
    }
    const std::size_t n = unique.size();
    std::vector<bool> still(n, false);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t a = i >= static_cast<std::size_t>(half) ? i - half : 0;
      const std::size_t b = std::min(n - 1, i + half);
      const double dt = (unique[b].frame - unique[a].frame) / fps;
      still[i] = dt > 0 && (unique[b].x - unique[a].x).norm() / dt < o.max_speed_mps &&
                 unique[b].frame - unique[a].frame == static_cast<long>(b - a);  // no gap
    }
    std::size_t i = 0;
    while (i < n) {
      if (!still[i]) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j + 1 < n && still[j + 1] && unique[j + 1].frame == unique[j].frame + 1) ++j;
      if ((unique[j].frame - unique[i].frame) / fps >= o.min_duration_s) {
        StationaryPeriod p;
        p.bird = bird_t(bird);
        p.start = frame_t(unique[i].frame);
        p.end = frame_t(unique[j].frame);
        p.start_position = unique[i].x;
        p.end_position = unique[j].x;
        p.source = fmt::format("{}:{}", path.string(), unique[i].line);
        periods.push_back(p);
      }
      i = j + 1;
    }
  }
  if (duplicates > 0) {
    spdlog::warn("{}: {} rows give a bird a second position in a frame; the first was kept",
                 path.string(), duplicates);
  }
  return periods;
}

}  // namespace aviary
