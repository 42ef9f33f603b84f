#include "aviary/track/tracks_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string_view>

#include "aviary/util/csv.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr std::string_view kMagic = "# aviary-tracks 1";
constexpr std::string_view kHeader = "frame,time,track_id,x,y,z,vx,vy,vz,n_points,extent";
constexpr std::string_view kTrailer = "# end";

}  // namespace

TracksWriter::TracksWriter(const std::filesystem::path& path, double fps) : file_(path), fps_(fps) {
  AVIARY_CHECK(fps > 0 && std::isfinite(fps));
  file_.stream() << kMagic << " fps " << CsvNumber(fps) << '\n' << kHeader << '\n';
}

void TracksWriter::Write(const Track& track) {
  AVIARY_CHECK(!track.points.empty());
  AVIARY_CHECK(std::find(ids_.begin(), ids_.end(), track.id.value()) == ids_.end());
  ids_.push_back(track.id.value());
  auto& out = file_.stream();
  for (std::size_t i = 0; i < track.points.size(); ++i) {
    const TrackPoint& p = track.points[i];
    AVIARY_CHECK(i == 0 || p.frame.value() == track.points[i - 1].frame.value() + 1);
    AVIARY_CHECK(p.position.allFinite() && p.velocity.allFinite() && std::isfinite(p.extent));
    AVIARY_CHECK(p.n_points >= 0 && p.extent >= 0 && p.filled == (p.n_points == 0));
    out << p.frame.value() << ',' << CsvNumber(p.frame.value() / fps_) << ',' << track.id.value()
        << ',' << CsvNumber(p.position.x()) << ',' << CsvNumber(p.position.y()) << ','
        << CsvNumber(p.position.z()) << ',' << CsvNumber(p.velocity.x()) << ','
        << CsvNumber(p.velocity.y()) << ',' << CsvNumber(p.velocity.z()) << ',' << p.n_points << ','
        << CsvNumber(p.extent) << '\n';
  }
}

void TracksWriter::Commit() {
  file_.stream() << kTrailer << '\n';
  file_.Commit();
}

TracksFile ReadTracks(const std::filesystem::path& path) {
  std::string text = ReadTextFile(path);
  const std::string name = path.string();
  const std::string_view first = TrimSpace(std::string_view(text).substr(0, text.find('\n')));
  if (!first.starts_with("# aviary-tracks ")) {
    ThrowInput("{}:1: not a tracks file: expected a first line '{} fps FPS'", name, kMagic);
  }
  if (!first.starts_with(std::string(kMagic) + " ")) {
    ThrowInput("{}:1: unsupported tracks format version (this Aviary reads version 1)", name);
  }
  TracksFile file;
  if (std::sscanf(std::string(first.substr(kMagic.size())).c_str(), " fps %lf", &file.fps) != 1 ||
      !(file.fps > 0) || !std::isfinite(file.fps)) {
    ThrowInput("{}:1: expected 'fps FPS' with FPS > 0 after '{}'", name, kMagic);
  }
  std::string_view rest = TrimSpace(text);
  const std::size_t last_line = rest.rfind('\n');
  if (TrimSpace(rest.substr(last_line == rest.npos ? 0 : last_line + 1)) != kTrailer) {
    ThrowInput("{}: missing trailer '{}': the file is truncated", name, kTrailer);
  }
  CsvReader csv = CsvReader::FromText(
      std::move(text), name,
      {"frame", "time", "track_id", "x", "y", "z", "vx", "vy", "vz", "n_points", "extent"});
  int col[11];
  const char* names[] = {"frame", "time", "track_id", "x",        "y",     "z",
                         "vx",    "vy",   "vz",       "n_points", "extent"};
  for (int i = 0; i < 11; ++i) col[i] = csv.Column(names[i]);
  std::set<long> seen;
  while (csv.Next()) {
    const long frame = csv.Int(col[0]);
    const long id = csv.Int(col[2]);
    if (frame < 0) ThrowInput("{}frame {} is negative", csv.Where(), frame);
    if (id < 0) ThrowInput("{}track_id {} is negative", csv.Where(), id);
    TrackPoint p;
    p.frame = frame_t(frame);
    p.position = {csv.Double(col[3]), csv.Double(col[4]), csv.Double(col[5])};
    p.velocity = {csv.Double(col[6]), csv.Double(col[7]), csv.Double(col[8])};
    const long n_points = csv.Int(col[9]);
    p.extent = csv.Double(col[10]);
    if (n_points < 0) ThrowInput("{}n_points {} is negative", csv.Where(), n_points);
    if (p.extent < 0) ThrowInput("{}extent {} is negative", csv.Where(), p.extent);
    p.n_points = static_cast<int>(n_points);
    p.filled = n_points == 0;
    if (file.tracks.empty() || file.tracks.back().id.value() != id) {
      if (!seen.insert(id).second) {
        ThrowInput(
            "{}track {} continues after another track's rows: a track's rows must be "
            "consecutive",
            csv.Where(), id);
      }
      file.tracks.push_back({track_t(id), {}});
    } else if (frame != file.tracks.back().points.back().frame.value() + 1) {
      ThrowInput("{}track {} goes from frame {} to {}: frames of a track must be consecutive",
                 csv.Where(), id, file.tracks.back().points.back().frame.value(), frame);
    }
    file.tracks.back().points.push_back(p);
  }
  return file;
}

void WriteTracks(const std::filesystem::path& path, const std::vector<Track>& tracks, double fps) {
  TracksWriter writer(path, fps);
  for (const Track& t : tracks) writer.Write(t);
  writer.Commit();
}

}  // namespace aviary
