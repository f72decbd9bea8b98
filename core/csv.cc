#include "core/csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/input_file.h"

namespace divelab {
namespace {

std::vector<std::string> SplitLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  for (char c : line) {
    if (c == ',') {
      fields.push_back(field);
      field.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  fields.push_back(field);
  for (auto& f : fields) {
    const auto b = f.find_first_not_of(" \t");
    const auto e = f.find_last_not_of(" \t");
    f = b == std::string::npos ? std::string() : f.substr(b, e - b + 1);
  }
  return fields;
}

}  // namespace

std::optional<size_t> CsvTable::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  return std::nullopt;
}

CsvTable ParseCsv(const std::string& text, const std::string& source) {
  CsvTable table;
  table.source = source;
  // A file whose lines end in a lone CR (old Mac exports) reads as one line.
  std::istringstream in(text.find('\n') == std::string::npos && text.find('\r') != std::string::npos
                            ? [&] {
                                std::string lf = text;
                                std::replace(lf.begin(), lf.end(), '\r', '\n');
                                return lf;
                              }()
                            : text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    auto fields = SplitLine(line);
    if (table.header.empty()) {
      table.header = std::move(fields);
      table.header_line = line_no;
      continue;
    }
    if (fields.size() != table.header.size()) {
      throw Error(fmt::format("row has {} fields but the header has {}", fields.size(),
                              table.header.size()),
                  {.file = source, .line = line_no}, "every row needs one value per column");
    }
    table.rows.push_back(std::move(fields));
    table.line_numbers.push_back(line_no);
  }
  if (table.header.empty()) {
    throw Error("the file is empty (no header row)", {.file = source});
  }
  return table;
}

CsvTable ReadCsv(const std::filesystem::path& path) {
  return ParseCsv(ReadInputFile(path, "CSV file", "check the path"), path.string());
}

std::optional<double> ParseCsvNumber(const CsvTable& table, size_t row, size_t column) {
  const std::string& cell = table.rows[row][column];
  if (cell.empty()) return std::nullopt;
  double value = 0;
  const char* begin = cell.data();
  const char* end = cell.data() + cell.size();
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
    throw Error(
        fmt::format("'{}' is not a finite number", cell),
        {.file = table.source, .line = table.line_numbers[row], .key = table.header[column]},
        "write numbers with a '.' decimal point; leave the cell empty for a missing sample");
  }
  return value;
}

CsvWriter::CsvWriter(std::vector<std::string> header) : columns_(header.size()) {
  text_ = fmt::format("{}\n", fmt::join(header, ","));
}

void CsvWriter::AddRow(const std::vector<double>& values) {
  std::vector<std::string> cells;
  cells.reserve(values.size());
  for (double v : values) cells.push_back(FormatNumber(v));
  AddCells(cells);
}

void CsvWriter::AddCells(const std::vector<std::string>& cells) {
  if (cells.size() != columns_) {
    throw Error(
        fmt::format("internal: CSV row has {} cells for {} columns", cells.size(), columns_));
  }
  text_ += fmt::format("{}\n", fmt::join(cells, ","));
}

std::string FormatNumber(double value) {
  if (!std::isfinite(value)) return "";
  if (value == 0.0) return "0";
  return fmt::format("{:.9g}", value);
}

}  // namespace divelab
