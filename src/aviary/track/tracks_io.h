// tracks.csv (docs/formats.md, "Tracks"): the tracking stage's output, one row per track and
// frame, `frame,time,track_id,x,y,z,vx,vy,vz,n_points,extent` under a version line, ended by a
// trailer so that a truncated file is caught. Later stages add `bird_id,id_prob` columns;
// the reader accepts and ignores extra columns.
#pragma once

#include <filesystem>
#include <vector>

#include "aviary/track/track.h"
#include "aviary/util/atomic_file.h"

namespace aviary {

// Writes tracks.csv through AtomicFile: the file appears only after Commit(). Rows of a track
// are consecutive, in frame order; tracks in the order written.
class TracksWriter {
 public:
  TracksWriter(const std::filesystem::path& path, double fps);  // fps > 0 (AVIARY_CHECK)
  // A track with points on consecutive frames and finite values, its id not written before
  // (AVIARY_CHECK: tracks come from the tracker).
  void Write(const Track& track);
  void Commit();
  long tracks() const { return static_cast<long>(ids_.size()); }

 private:
  AtomicFile file_;
  double fps_;
  std::vector<long long> ids_;
};

struct TracksFile {
  double fps = 0;
  std::vector<Track> tracks;  // in file order
};

// Reads tracks.csv. InputError naming file and line for: a missing or other-version first
// line, a missing column, a non-finite number, a negative n_points or extent, a track whose
// rows are not consecutive frames or are split by another track's, a missing trailer.
TracksFile ReadTracks(const std::filesystem::path& path);
void WriteTracks(const std::filesystem::path& path, const std::vector<Track>& tracks, double fps);

}  // namespace aviary
