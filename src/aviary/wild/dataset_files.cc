#include "aviary/wild/dataset_files.h"

#include <set>

#include <fmt/format.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/csv.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

const std::vector<std::string> kSequenceColumns = {
    "kind",         "seq_id",       "bird_id",      "segment",      "start_frame",
    "end_frame",    "start_head_x", "start_head_y", "start_head_z", "start_tail_x",
    "start_tail_y", "start_tail_z", "end_head_x",   "end_head_y",   "end_head_z",
    "end_tail_x",   "end_tail_y",   "end_tail_z"};

Eigen::Vector3d ReadPoint(const CsvReader& csv, int first_column) {
  return {csv.Double(first_column), csv.Double(first_column + 1), csv.Double(first_column + 2)};
}

std::string Point(const Eigen::Vector3d& p) {
  return fmt::format("{},{},{}", CsvNumber(p.x()), CsvNumber(p.y()), CsvNumber(p.z()));
}

}  // namespace

const char* ToString(SequenceKind kind) {
  return kind == SequenceKind::kStationary ? "stationary" : "motion";
}

std::vector<WildSequence> ReadSequences(const std::filesystem::path& path) {
  CsvReader csv(path, kSequenceColumns);
  std::vector<int> col;
  for (const auto& name : kSequenceColumns) col.push_back(csv.Column(name));
  // Points are read by the column of their x; y and z must follow it.
  for (int i : {6, 9, 12, 15}) {
    if (col[i + 1] != col[i] + 1 || col[i + 2] != col[i] + 2) {
      ThrowInput("{}: columns {}, {}, {} must be adjacent and in this order", path.string(),
                 kSequenceColumns[i], kSequenceColumns[i + 1], kSequenceColumns[i + 2]);
    }
  }
  std::vector<WildSequence> sequences;
  std::set<long> ids;
  while (csv.Next()) {
    WildSequence s;
    const std::string_view kind = csv.Text(col[0]);
    if (kind == "stationary") {
      s.kind = SequenceKind::kStationary;
    } else if (kind == "motion") {
      s.kind = SequenceKind::kMotion;
    } else {
      ThrowInput("{}column 'kind': '{}' is neither 'stationary' nor 'motion'", csv.Where(), kind);
    }
    s.seq_id = csv.Int(col[1]);
    if (!ids.insert(s.seq_id).second) {
      ThrowInput("{}seq_id {} appears twice", csv.Where(), s.seq_id);
    }
    s.bird = bird_t(csv.Int(col[2]));
    if (s.bird.value() < 0) ThrowInput("{}bird_id {} is negative", csv.Where(), s.bird.value());
    s.segment = static_cast<int>(csv.Int(col[3]));
    s.start_frame = frame_t(csv.Int(col[4]));
    s.end_frame = frame_t(csv.Int(col[5]));
    if (s.start_frame.value() < 0) {
      ThrowInput("{}start_frame {} is negative", csv.Where(), s.start_frame.value());
    }
    if (s.end_frame < s.start_frame) {
      ThrowInput("{}end_frame {} is before start_frame {}", csv.Where(), s.end_frame.value(),
                 s.start_frame.value());
    }
    s.start_head = ReadPoint(csv, col[6]);
    s.start_tail = ReadPoint(csv, col[9]);
    s.end_head = ReadPoint(csv, col[12]);
    s.end_tail = ReadPoint(csv, col[15]);
    s.source_line = csv.line();
    sequences.push_back(s);
  }
  return sequences;
}

void WriteSequences(const std::filesystem::path& path, const std::vector<WildSequence>& sequences) {
  AtomicFile file(path);
  auto& out = file.stream();
  out << fmt::format("{}\n", fmt::join(kSequenceColumns, ","));
  for (const auto& s : sequences) {
    out << fmt::format("{},{},{},{},{},{},{},{},{},{}\n", ToString(s.kind), s.seq_id,
                       s.bird.value(), s.segment, s.start_frame.value(), s.end_frame.value(),
                       Point(s.start_head), Point(s.start_tail), Point(s.end_head),
                       Point(s.end_tail));
  }
  file.Commit();
}

std::vector<WildBird> ReadBirds(const std::filesystem::path& path) {
  CsvReader csv(path, {"bird_id", "name", "sex"});
  const int id = csv.Column("bird_id"), name = csv.Column("name"), sex = csv.Column("sex");
  std::vector<WildBird> birds;
  std::set<long> ids;
  std::set<std::string> names;
  while (csv.Next()) {
    WildBird b;
    b.id = bird_t(csv.Int(id));
    if (b.id.value() < 0) ThrowInput("{}bird_id {} is negative", csv.Where(), b.id.value());
    if (!ids.insert(b.id.value()).second) {
      ThrowInput("{}bird_id {} appears twice", csv.Where(), b.id.value());
    }
    b.name = std::string(csv.Text(name));
    if (b.name.empty()) ThrowInput("{}empty name", csv.Where());
    if (!names.insert(b.name).second) ThrowInput("{}name '{}' appears twice", csv.Where(), b.name);
    const std::string_view s = csv.Text(sex);
    if (s == "male") {
      b.sex = Sex::kMale;
    } else if (s == "female") {
      b.sex = Sex::kFemale;
    } else {
      ThrowInput("{}column 'sex': '{}' is neither 'male' nor 'female'", csv.Where(), s);
    }
    birds.push_back(b);
  }
  return birds;
}

void WriteBirds(const std::filesystem::path& path, const std::vector<WildBird>& birds) {
  AtomicFile file(path);
  file.stream() << "bird_id,name,sex\n";
  for (const auto& b : birds) {
    file.stream() << fmt::format("{},{},{}\n", b.id.value(), b.name, ToString(b.sex));
  }
  file.Commit();
}

std::vector<WildSong> ReadSongs(const std::filesystem::path& path) {
  CsvReader csv(path, {"bird_id", "frame"});
  const int id = csv.Column("bird_id"), frame = csv.Column("frame");
  std::vector<WildSong> songs;
  while (csv.Next()) {
    WildSong s{bird_t(csv.Int(id)), frame_t(csv.Int(frame)), csv.line()};
    if (s.bird.value() < 0 || s.frame.value() < 0) {
      ThrowInput("{}bird_id and frame must be >= 0", csv.Where());
    }
    songs.push_back(s);
  }
  return songs;
}

void WriteSongs(const std::filesystem::path& path, const std::vector<WildSong>& songs) {
  AtomicFile file(path);
  file.stream() << "bird_id,frame\n";
  for (const auto& s : songs) {
    file.stream() << fmt::format("{},{}\n", s.bird.value(), s.frame.value());
  }
  file.Commit();
}

}  // namespace aviary
