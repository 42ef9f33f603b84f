// 3D candidates: the reconstruction stage's output (DESIGN §4 reconstruct), one list of points
// per frame, each a bird hypothesis with the size of the cloud it came from, and their file
// `candidates.csv` (docs/formats.md, "Candidates"). Both reconstruction methods (pointcloud
// and stereo) produce this type; the tracker reads it.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "aviary/util/atomic_file.h"
#include "aviary/util/ids.h"

namespace aviary {

struct Candidate {
  Eigen::Vector3d position_in_world = Eigen::Vector3d::Zero();  // centre, metres
  int n_points = 1;  // 3D points behind it (pointcloud) or views triangulated (stereo)
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();  // axis-aligned size of its cloud, metres
  // Of n_points, those that passed only the weak trifocal rule (pointcloud with
  // --weak-max-vetoes; docs/reconstruct.md "Weak points"); 0 otherwise.
  int weak_points = 0;
  bool operator==(const Candidate&) const = default;
};

struct CandidateFrame {
  frame_t frame;
  std::vector<Candidate> candidates;
  bool operator==(const CandidateFrame&) const = default;
};

// Writes candidates.csv through AtomicFile: the file appears only after Commit(). The frame
// range is declared up front, so that frames without candidates are part of the file too.
class CandidatesWriter {
 public:
  // InputError when last < first. `weak_column`: the file has the optional 9th column
  // weak_points (docs/formats.md); without it every candidate must have weak_points 0.
  CandidatesWriter(const std::filesystem::path& path, frame_t first, frame_t last,
                   bool weak_column = false);
  // Frames must lie in [first, last] and be strictly increasing; frames not written are empty.
  // Every candidate must be finite with n_points >= 1 and extents >= 0 (AVIARY_CHECK).
  void Write(const CandidateFrame& frame);
  void Commit();  // writes the trailer and renames the file into place

 private:
  AtomicFile file_;
  frame_t first_, last_;
  bool weak_column_ = false;
  long long last_written_ = -1;
};

// Streams candidates.csv, frame by frame, every frame of the declared range (empty ones too).
// Bad header or version, a malformed or non-finite number, frames out of order or outside the
// range, a missing trailer (a truncated file): InputError naming the file and line.
class CandidatesReader {
 public:
  explicit CandidatesReader(const std::filesystem::path& path);
  frame_t first() const { return first_; }
  frame_t last() const { return last_; }
  long frames() const { return last_.value() - first_.value() + 1; }
  bool Read(CandidateFrame* frame);  // false after the last frame

 private:
  bool NextRow();  // parses the next data row into row_; false at the trailer
  [[noreturn]] void Fail(const std::string& what) const;

  std::filesystem::path path_;
  std::ifstream in_;
  long line_number_ = 0;
  frame_t first_, last_;
  long long next_frame_ = 0;  // the frame Read() returns next
  bool have_row_ = false, done_ = false;
  long long row_frame_ = -1;
  std::size_t columns_ = 8;  // 9 with the weak_points column
  Candidate row_;
};

// Merges the fragments of one bird's cloud: DBSCAN splits a cloud where a bird's silhouette
// breaks up in some views (a wing, an occluding perch), leaving two or three candidates a few
// centimetres apart, and a tracker must then stop (two candidates where one bird was
// predicted). Greedy and deterministic: candidates in order of decreasing n_points (ties by
// position) each absorb every remaining one whose centre lies within `distance` of theirs;
// the result's centre is the point-weighted mean, its extent the union of the boxes, its
// n_points and weak_points the sums. distance <= 0 leaves the list as it is.
std::vector<Candidate> MergeNearbyCandidates(std::vector<Candidate> candidates, double distance);

// The whole file in memory (tests, the WILD benchmark's shared candidates).
std::vector<CandidateFrame> ReadCandidates(const std::filesystem::path& path);
void WriteCandidates(const std::filesystem::path& path, const std::vector<CandidateFrame>& frames);

}  // namespace aviary
