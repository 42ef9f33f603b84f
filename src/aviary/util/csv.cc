#include "aviary/util/csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include <fmt/format.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

void Split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(TrimSpace(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

}  // namespace

CsvReader::CsvReader(const std::filesystem::path& path,
                     const std::vector<std::string>& required_columns) {
  source_ = path.string();
  text_ = ReadTextFile(path);
  ReadHeader(required_columns);
}

CsvReader CsvReader::FromText(std::string text, std::string source,
                              const std::vector<std::string>& required_columns) {
  CsvReader reader;
  reader.source_ = std::move(source);
  reader.text_ = std::move(text);
  reader.ReadHeader(required_columns);
  return reader;
}

void CsvReader::ReadHeader(const std::vector<std::string>& required_columns) {
  if (!Next()) ThrowInput("{}: empty file (expected a header line)", source_);
  for (auto field : fields_) header_.emplace_back(field);
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i].empty()) ThrowInput("{}:{}: empty column name in the header", source_, line_number_);
    for (std::size_t j = 0; j < i; ++j) {
      if (header_[i] == header_[j]) {
        ThrowInput("{}:{}: column '{}' appears twice in the header", source_, line_number_, header_[i]);
      }
    }
  }
  for (const auto& name : required_columns) {
    if (!HasColumn(name)) {
      ThrowInput("{}:{}: missing column '{}' (header: {})", source_, line_number_, name,
                 fmt::join(header_, ","));
    }
  }
}

bool CsvReader::HasColumn(std::string_view name) const {
  return std::find(header_.begin(), header_.end(), name) != header_.end();
}

int CsvReader::Column(std::string_view name) const {
  const auto it = std::find(header_.begin(), header_.end(), name);
  if (it == header_.end()) ThrowInput("{}: missing column '{}'", source_, name);
  return static_cast<int>(it - header_.begin());
}

bool CsvReader::Next() {
  while (pos_ < text_.size()) {
    const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
    std::string_view line(text_.data() + pos_, end - pos_);
    pos_ = end + 1;
    ++line_number_;
    const std::string_view trimmed = TrimSpace(line);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    Split(trimmed, fields_);
    if (!header_.empty() && fields_.size() != header_.size()) {
      ThrowInput("{}:{}: {} fields, but the header has {} columns", source_, line_number_,
                 fields_.size(), header_.size());
    }
    return true;
  }
  return false;
}

std::string_view CsvReader::Text(int column) const {
  AVIARY_CHECK(column >= 0 && column < static_cast<int>(fields_.size()));
  return fields_[column];
}

double CsvReader::Double(int column, bool allow_non_finite) const {
  const std::string_view text = Text(column);
  double value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) {
    ThrowInput("{}column '{}': '{}' is not a number", Where(), header_[column], text);
  }
  if (!allow_non_finite && !std::isfinite(value)) {
    ThrowInput("{}column '{}': {} is not a finite number", Where(), header_[column], text);
  }
  return value;
}

long CsvReader::Int(int column) const {
  const std::string_view text = Text(column);
  long value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) {
    ThrowInput("{}column '{}': '{}' is not an integer", Where(), header_[column], text);
  }
  return value;
}

std::string CsvReader::Where() const { return fmt::format("{}:{}: ", source_, line_number_); }

std::string_view TrimSpace(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

std::string CsvNumber(double value) { return fmt::format("{}", value); }

}  // namespace aviary
