#include "aviary/wild/mot_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/csv.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr const char* kFieldNames[] = {"frame",     "id",   "bb_left", "bb_top", "bb_width",
                                       "bb_height", "conf", "x",       "y",      "z"};

// One row's fields, with the location for messages.
class MotRow {
 public:
  MotRow(const std::string& source, int line, std::string_view text)
      : source_(source), line_(line) {
    std::size_t start = 0;
    while (true) {
      const auto comma = text.find(',', start);
      fields_.push_back(TrimSpace(text.substr(start, comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
  }
  int size() const { return static_cast<int>(fields_.size()); }
  std::string Where() const { return fmt::format("{}:{}: ", source_, line_); }

  double Number(int field) const {
    const std::string_view text = fields_[field];
    double value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || error != std::errc() || end != text.data() + text.size()) {
      ThrowInput("{}field {} ({}): '{}' is not a number", Where(), field + 1, kFieldNames[field],
                 text);
    }
    if (!std::isfinite(value)) {
      ThrowInput("{}field {} ({}): '{}' is not a finite number", Where(), field + 1,
                 kFieldNames[field], text);
    }
    return value;
  }
  // An integer written as "3" or "3.0" (some tools write every field as a float).
  long Integer(int field) const {
    const double value = Number(field);
    if (value != std::floor(value) || std::abs(value) > 1e15) {
      ThrowInput("{}field {} ({}): '{}' is not an integer", Where(), field + 1, kFieldNames[field],
                 fields_[field]);
    }
    return static_cast<long>(value);
  }

 private:
  const std::string& source_;
  int line_;
  std::vector<std::string_view> fields_;
};

}  // namespace

const char* ToString(MotFormat format) { return format == MotFormat::kMot2d ? "mot2d" : "mot3d"; }

MotFormat ParseMotFormat(std::string_view name) {
  if (name == "mot2d") return MotFormat::kMot2d;
  if (name == "mot3d") return MotFormat::kMot3d;
  ThrowInput("unknown MOT format '{}': expected mot2d or mot3d", name);
}

MotSequence ParseMotText(std::string_view text, std::string source, MotFormat format,
                         MotRole role) {
  MotSequence sequence;
  sequence.format = format;
  sequence.source = std::move(source);
  const int min_fields = format == MotFormat::kMot2d ? 6 : 10;
  std::map<std::pair<long, long>, int> line_of;  // (frame, id) -> first line, for duplicates
  int line = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    auto end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view raw = text.substr(pos, end - pos);
    pos = end + 1;
    ++line;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    if (TrimSpace(raw).empty()) continue;
    const MotRow row(sequence.source, line, raw);
    if (row.size() < min_fields || row.size() > 10) {
      ThrowInput("{}{} fields, expected {} (frame,id,bb_left,bb_top,bb_width,bb_height,conf,x,y,z)",
                 row.Where(), row.size(),
                 format == MotFormat::kMot2d ? "6 to 10 for mot2d" : "10 for mot3d");
    }
    MotDetection d;
    const long frame = row.Integer(0), id = row.Integer(1);
    if (frame < 0) ThrowInput("{}field 1 (frame): {} is negative", row.Where(), frame);
    if (id < 0) {
      ThrowInput(
          "{}field 2 (id): {} is negative (a detection file without identities is not "
          "a tracking file)",
          row.Where(), id);
    }
    d.frame = frame_t(frame);
    d.id = track_t(id);
    d.box = {row.Number(2), row.Number(3), row.Number(4), row.Number(5)};
    // Every field present must be a number even where unused: a shifted column would
    // otherwise pass unnoticed.
    for (int f = 6; f < row.size(); ++f) row.Number(f);
    if (row.size() > 6) d.conf = row.Number(6);
    if (format == MotFormat::kMot2d) {
      if (!(d.box.width > 0)) {
        ThrowInput("{}field 5 (bb_width): {} must be > 0", row.Where(), d.box.width);
      }
      if (!(d.box.height > 0)) {
        ThrowInput("{}field 6 (bb_height): {} must be > 0", row.Where(), d.box.height);
      }
    } else {
      d.position_in_world = {row.Number(7), row.Number(8), row.Number(9)};
    }
    const auto [it, inserted] = line_of.emplace(std::make_pair(frame, id), line);
    if (!inserted) {
      ThrowInput("{}frame {} has id {} twice (first on line {})", row.Where(), frame, id,
                 it->second);
    }
    if (role == MotRole::kGroundTruth && format == MotFormat::kMot2d && d.conf == 0) {
      ++sequence.ignored_rows;
      continue;
    }
    sequence.detections.push_back(d);
  }
  std::sort(sequence.detections.begin(), sequence.detections.end(),
            [](const MotDetection& a, const MotDetection& b) {
              return std::tie(a.frame, a.id) < std::tie(b.frame, b.id);
            });
  return sequence;
}

MotSequence ReadMotFile(const std::filesystem::path& path, MotFormat format, MotRole role) {
  return ParseMotText(ReadTextFile(path), path.string(), format, role);
}

std::string Mot3dRow(const MotDetection& d) {
  AVIARY_CHECK(d.position_in_world.allFinite() && std::isfinite(d.conf));
  AVIARY_CHECK(d.frame.value() >= 0 && d.id.value() >= 0);
  return fmt::format("{},{},-1,-1,-1,-1,{},{},{},{}\n", d.frame.value(), d.id.value(),
                     CsvNumber(d.conf), CsvNumber(d.position_in_world.x()),
                     CsvNumber(d.position_in_world.y()), CsvNumber(d.position_in_world.z()));
}

void WriteMot3d(const std::filesystem::path& path, std::vector<MotDetection> detections) {
  std::sort(detections.begin(), detections.end(), [](const MotDetection& a, const MotDetection& b) {
    return std::tie(a.frame, a.id) < std::tie(b.frame, b.id);
  });
  std::string text;
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const MotDetection& d = detections[i];
    AVIARY_CHECK(i == 0 || d.frame != detections[i - 1].frame || d.id != detections[i - 1].id);
    text += Mot3dRow(d);
  }
  WriteFileAtomically(path, text);
}

}  // namespace aviary
