// Reading the project's CSV files (tracks, candidates, WILD sequences, predictions...) with
// errors that name the file, line and column. Hand-written because no Debian-packaged
// library gives line-numbered, typed, strict parsing of such simple files: fields are
// separated by commas, with no quoting (none of our formats holds a comma inside a field);
// blank lines and lines starting with '#' are skipped; the first other line is the header.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace aviary {

class CsvReader {
 public:
  // Reads `path`. Every name in `required_columns` must be in the header (InputError
  // naming the file and the missing column otherwise); other columns are allowed.
  CsvReader(const std::filesystem::path& path, const std::vector<std::string>& required_columns);
  // Parses `text` as if read from a file named `source` (tests, in-memory data).
  static CsvReader FromText(std::string text, std::string source,
                            const std::vector<std::string>& required_columns);

  // Index of a column; InputError if absent.
  int Column(std::string_view name) const;
  bool HasColumn(std::string_view name) const;
  const std::vector<std::string>& header() const { return header_; }

  // Advances to the next data row; false at the end. A row with a different number of
  // fields than the header is an InputError naming the line.
  bool Next();
  int line() const { return line_number_; }  // 1-based line of the current row

  std::string_view Text(int column) const;
  // Finite numbers only ("nan", "inf", "" and trailing garbage are InputErrors naming the
  // line and column), unless `allow_non_finite`.
  double Double(int column, bool allow_non_finite = false) const;
  long Int(int column) const;
  // "file:line: " for messages about the current row.
  std::string Where() const;

 private:
  CsvReader() = default;
  void ReadHeader(const std::vector<std::string>& required_columns);

  std::string source_;
  std::string text_;
  std::size_t pos_ = 0;
  int line_number_ = 0;
  std::vector<std::string> header_;
  std::vector<std::string_view> fields_;
};

// `s` without its leading and trailing spaces, tabs, carriage returns and newlines: the one
// trimming rule of every text format the project reads.
std::string_view TrimSpace(std::string_view s);

// Formats a double for CSV output: shortest text that reads back to the same value.
std::string CsvNumber(double value);

}  // namespace aviary
