#include "aviary/reconstruct/candidates.h"

#include <charconv>
#include <cmath>
#include <string_view>
#include <tuple>
#include <algorithm>

#include <fmt/format.h>

#include "aviary/util/csv.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr std::string_view kMagic = "# aviary-candidates 1";
constexpr std::string_view kHeader = "frame,x,y,z,n_points,extent_x,extent_y,extent_z";
constexpr std::string_view kWeakHeader =
    "frame,x,y,z,n_points,extent_x,extent_y,extent_z,weak_points";
constexpr std::string_view kTrailer = "# end";

}  // namespace

CandidatesWriter::CandidatesWriter(const std::filesystem::path& path, frame_t first, frame_t last,
                                   bool weak_column)
    : file_(path), first_(first), last_(last), weak_column_(weak_column) {
  if (last < first || first.value() < 0) {
    ThrowInput("{}: frame range {}..{} is empty or negative", path.string(), first.value(),
               last.value());
  }
  file_.stream() << kMagic << " frames " << first.value() << ' ' << last.value() << '\n'
                 << (weak_column ? kWeakHeader : kHeader) << '\n';
}

void CandidatesWriter::Write(const CandidateFrame& frame) {
  AVIARY_CHECK(frame.frame >= first_ && frame.frame <= last_);
  AVIARY_CHECK(frame.frame.value() > last_written_);
  last_written_ = frame.frame.value();
  auto& out = file_.stream();
  for (const Candidate& c : frame.candidates) {
    AVIARY_CHECK(c.position_in_world.allFinite() && c.extent.allFinite());
    AVIARY_CHECK(c.n_points >= 1 && (c.extent.array() >= 0).all());
    AVIARY_CHECK(c.weak_points >= 0 && c.weak_points <= c.n_points);
    AVIARY_CHECK(weak_column_ || c.weak_points == 0);
    out << frame.frame.value() << ',' << CsvNumber(c.position_in_world.x()) << ','
        << CsvNumber(c.position_in_world.y()) << ',' << CsvNumber(c.position_in_world.z()) << ','
        << c.n_points << ',' << CsvNumber(c.extent.x()) << ',' << CsvNumber(c.extent.y()) << ','
        << CsvNumber(c.extent.z());
    if (weak_column_) out << ',' << c.weak_points;
    out << '\n';
  }
}

void CandidatesWriter::Commit() {
  file_.stream() << kTrailer << '\n';
  file_.Commit();
}

CandidatesReader::CandidatesReader(const std::filesystem::path& path) : path_(path), in_(path) {
  if (!in_) ThrowInput("{}: cannot open the candidates file", path.string());
  std::string line;
  if (!std::getline(in_, line)) Fail("empty file; expected a candidates file");
  ++line_number_;
  std::string_view first = TrimSpace(line);
  if (!first.starts_with(kMagic.substr(0, kMagic.size() - 1))) {
    Fail(fmt::format("not a candidates file: expected a first line '{} frames FIRST LAST'", kMagic));
  }
  if (!first.starts_with(kMagic)) {
    Fail("unsupported candidates format version (this Aviary reads version 1)");
  }
  long long a = -1, b = -1;
  if (std::sscanf(std::string(first.substr(kMagic.size())).c_str(), " frames %lld %lld", &a, &b) !=
          2 ||
      a < 0 || b < a) {
    Fail("bad frame range on the first line; expected 'frames FIRST LAST' with 0 <= FIRST <= LAST");
  }
  first_ = frame_t(a);
  last_ = frame_t(b);
  next_frame_ = a;
  const bool have_header = static_cast<bool>(std::getline(in_, line));
  const std::string_view header = have_header ? TrimSpace(line) : std::string_view();
  if (header != kHeader && header != kWeakHeader) {
    ++line_number_;
    Fail(fmt::format("expected the header '{}' (or with ',weak_points')", kHeader));
  }
  columns_ = header == kWeakHeader ? 9 : 8;
  ++line_number_;
  have_row_ = NextRow();
}

void CandidatesReader::Fail(const std::string& what) const {
  ThrowInput("{}:{}: {}", path_.string(), line_number_, what);
}

bool CandidatesReader::NextRow() {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_number_;
    std::string_view s = TrimSpace(line);
    if (s.empty()) continue;
    if (s == kTrailer) {
      done_ = true;
      return false;
    }
    if (s.front() == '#') continue;
    std::vector<std::string_view> fields;
    std::size_t start = 0;
    while (true) {
      std::size_t comma = s.find(',', start);
      fields.push_back(TrimSpace(s.substr(start, comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (fields.size() != columns_) {
      Fail(fmt::format("expected {} fields ({}), found {}", columns_,
                       columns_ == 9 ? kWeakHeader : kHeader, fields.size()));
    }
    static const char* kNames[] = {"frame",    "x",        "y",        "z",          "n_points",
                                   "extent_x", "extent_y", "extent_z", "weak_points"};
    double v[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (std::size_t i = 0; i < columns_; ++i) {
      const char* b = fields[i].data();
      const char* e = b + fields[i].size();
      auto r = std::from_chars(b, e, v[i]);
      if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v[i])) {
        Fail(fmt::format("field '{}' is '{}'; expected a finite number", kNames[i], fields[i]));
      }
    }
    if (v[0] != std::floor(v[0]) || v[4] != std::floor(v[4]) || v[8] != std::floor(v[8])) {
      Fail("'frame', 'n_points' and 'weak_points' must be integers");
    }
    long long frame = static_cast<long long>(v[0]);
    if (frame < first_.value() || frame > last_.value()) {
      Fail(fmt::format("frame {} is outside the declared range {}..{}", frame, first_.value(),
                       last_.value()));
    }
    if (frame < row_frame_) {
      Fail(fmt::format("frame {} comes after frame {}: frames must be in order", frame, row_frame_));
    }
    if (v[4] < 1) Fail("'n_points' must be >= 1");
    if (v[5] < 0 || v[6] < 0 || v[7] < 0) Fail("extents must be >= 0");
    if (v[8] < 0 || v[8] > v[4]) Fail("'weak_points' must be in 0..n_points");
    row_frame_ = frame;
    row_.position_in_world = {v[1], v[2], v[3]};
    row_.n_points = static_cast<int>(v[4]);
    row_.extent = {v[5], v[6], v[7]};
    row_.weak_points = static_cast<int>(v[8]);
    return true;
  }
  Fail("missing trailer '# end': the file is truncated");
}

bool CandidatesReader::Read(CandidateFrame* frame) {
  if (next_frame_ > last_.value()) {
    if (have_row_) Fail("rows after the last frame");  // unreachable: NextRow checks the range
    return false;
  }
  frame->frame = frame_t(next_frame_);
  frame->candidates.clear();
  while (have_row_ && row_frame_ == next_frame_) {
    frame->candidates.push_back(row_);
    have_row_ = NextRow();
  }
  ++next_frame_;
  return true;
}

std::vector<Candidate> MergeNearbyCandidates(std::vector<Candidate> candidates, double distance) {
  if (distance <= 0 || candidates.size() < 2) return candidates;
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.n_points != b.n_points) return a.n_points > b.n_points;
    const auto& p = a.position_in_world;
    const auto& q = b.position_in_world;
    return std::tie(p.x(), p.y(), p.z()) < std::tie(q.x(), q.y(), q.z());
  });
  std::vector<bool> used(candidates.size(), false);
  std::vector<Candidate> merged;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (used[i]) continue;
    const Candidate& seed = candidates[i];
    Eigen::Vector3d sum = seed.position_in_world * seed.n_points;
    Eigen::Vector3d lo = seed.position_in_world - seed.extent / 2;
    Eigen::Vector3d hi = seed.position_in_world + seed.extent / 2;
    long n = seed.n_points, weak = seed.weak_points;
    for (std::size_t j = i + 1; j < candidates.size(); ++j) {
      if (used[j]) continue;
      const Candidate& c = candidates[j];
      if ((c.position_in_world - seed.position_in_world).norm() > distance) continue;
      used[j] = true;
      sum += c.position_in_world * c.n_points;
      n += c.n_points;
      weak += c.weak_points;
      lo = lo.cwiseMin(c.position_in_world - c.extent / 2);
      hi = hi.cwiseMax(c.position_in_world + c.extent / 2);
    }
    Candidate out;
    out.position_in_world = sum / static_cast<double>(n);
    out.n_points = static_cast<int>(n);
    out.weak_points = static_cast<int>(weak);
    out.extent = hi - lo;
    merged.push_back(out);
  }
  return merged;
}

std::vector<CandidateFrame> ReadCandidates(const std::filesystem::path& path) {
  CandidatesReader reader(path);
  std::vector<CandidateFrame> frames;
  frames.reserve(reader.frames());
  CandidateFrame f;
  while (reader.Read(&f)) frames.push_back(f);
  return frames;
}

void WriteCandidates(const std::filesystem::path& path, const std::vector<CandidateFrame>& frames) {
  if (frames.empty()) ThrowInput("{}: no frames to write", path.string());
  bool weak = false;
  for (const auto& f : frames) {
    for (const auto& c : f.candidates) weak = weak || c.weak_points > 0;
  }
  CandidatesWriter writer(path, frames.front().frame, frames.back().frame, weak);
  for (const auto& f : frames) writer.Write(f);
  writer.Commit();
}

}  // namespace aviary
