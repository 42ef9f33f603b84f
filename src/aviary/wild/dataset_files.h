// The WILD dataset's text files (docs/formats.md): sequences.csv, birds.csv, songs.csv.
// Readers validate every row and name the file and line of the first bad one.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "aviary/util/ids.h"

namespace aviary {

enum class SequenceKind { kStationary, kMotion };
const char* ToString(SequenceKind kind);  // "stationary" | "motion"

struct WildSequence {
  SequenceKind kind = SequenceKind::kMotion;
  long seq_id = 0;       // unique within the file
  bird_t bird;           // the target bird
  int segment = 0;       // recording segment (one simulated run is segment 0)
  frame_t start_frame;   // first frame of the sequence
  frame_t end_frame;     // last frame (inclusive), >= start_frame
  Eigen::Vector3d start_head = Eigen::Vector3d::Zero(), start_tail = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_head = Eigen::Vector3d::Zero(), end_tail = Eigen::Vector3d::Zero();
  // Line of sequences.csv it was read from (0: not read from a file), for messages about
  // checks that span files (WildDataset).
  int source_line = 0;
  // Number of frames, end_frame - start_frame + 1 (what the WILD length bins use).
  long length() const { return end_frame.value() - start_frame.value() + 1; }
};

struct WildBird {
  bird_t id;
  std::string name;  // the leg-band colours, left+right, e.g. "Pink+Yellow"
  Sex sex = Sex::kFemale;
};

struct WildSong {
  bird_t bird;
  frame_t frame;
  int source_line = 0;  // line of songs.csv it was read from (0: not read from a file)
};

// sequences.csv: kind,seq_id,bird_id,segment,start_frame,end_frame,start_head_x,...,end_tail_z
std::vector<WildSequence> ReadSequences(const std::filesystem::path& path);
void WriteSequences(const std::filesystem::path& path, const std::vector<WildSequence>& sequences);
// birds.csv: bird_id,name,sex
std::vector<WildBird> ReadBirds(const std::filesystem::path& path);
void WriteBirds(const std::filesystem::path& path, const std::vector<WildBird>& birds);
// songs.csv: bird_id,frame
std::vector<WildSong> ReadSongs(const std::filesystem::path& path);
void WriteSongs(const std::filesystem::path& path, const std::vector<WildSong>& songs);

}  // namespace aviary
