// Minimal CSV reading and writing for the project's own time-series files.
// Comment lines start with '#'; the first other line is the header.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace divelab {

/// A parsed CSV table; `line_numbers[i]` is the 1-based file line of row i.
struct CsvTable {
  std::string source;  // file name, for messages
  std::vector<std::string> header;
  int header_line = 0;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> line_numbers;

  /// Index of a column, or nullopt.
  std::optional<size_t> Column(const std::string& name) const;
};

/// Reads a CSV file; throws divelab::Error on a missing file, an empty file or
/// rows whose number of fields differs from the header's.
CsvTable ReadCsv(const std::filesystem::path& path);
/// Same, from text already in memory.
CsvTable ParseCsv(const std::string& text, const std::string& source);

/// Parses a numeric cell. An empty cell gives nullopt (a missing sample);
/// anything else that is not a finite number is an error naming file, line and column.
std::optional<double> ParseCsvNumber(const CsvTable& table, size_t row, size_t column);

/// Builds CSV text with a fixed number format (so output is deterministic).
class CsvWriter {
 public:
  explicit CsvWriter(std::vector<std::string> header);
  void AddRow(const std::vector<double>& values);
  /// A row of cells already formatted (text columns, or numbers via FormatNumber).
  void AddCells(const std::vector<std::string>& cells);
  const std::string& text() const { return text_; }

 private:
  size_t columns_;
  std::string text_;
};

/// A text cell for CsvWriter::AddCells: quoted (RFC 4180) when it holds a
/// comma, a quote or surrounding blanks; line breaks become spaces.
std::string CsvField(std::string_view text);

/// Formats a number for output files: up to 9 significant digits, NaN as empty.
std::string FormatNumber(double value);

}  // namespace divelab
