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

// RFC 4180 fields: a field in double quotes may hold commas and "" for a
// quote (spreadsheets write names and notes so); surrounding blanks of an
// unquoted field are dropped.
std::vector<std::string> SplitLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false, in_quotes = false;
  auto finish = [&] {
    if (!quoted) {
      const auto b = field.find_first_not_of(" \t");
      const auto e = field.find_last_not_of(" \t");
      field = b == std::string::npos ? std::string() : field.substr(b, e - b + 1);
    }
    fields.push_back(field);
    field.clear();
    quoted = false;
  };
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_quotes) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        in_quotes = false;
      } else {
        field += c;
      }
    } else if (c == '"' && field.find_first_not_of(" \t") == std::string::npos) {
      field.clear();
      quoted = in_quotes = true;
    } else if (c == ',') {
      finish();
    } else if (c != '\r' && !(quoted && (c == ' ' || c == '\t'))) {
      field += c;
    }
  }
  finish();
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
      // A column given twice would be read from its first copy only, and
      // which copy the writer meant is not known.
      for (size_t i = 0; i < table.header.size(); ++i) {
        for (size_t j = 0; j < i; ++j) {
          if (!table.header[i].empty() && table.header[i] == table.header[j]) {
            throw Error(fmt::format("column '{}' is given twice (columns {} and {})",
                                    table.header[i], j + 1, i + 1),
                        {.file = source, .line = line_no, .key = table.header[i]},
                        "keep one of them: each column must have its own name");
          }
        }
      }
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

std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\n\r") == std::string_view::npos &&
      (text.empty() || (text.front() != ' ' && text.back() != ' ')))
    return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      out += ' ';  // one row per line: the readers here read line by line
    } else {
      out += c;
      if (c == '"') out += '"';
    }
  }
  return out + "\"";
}

std::string FormatNumber(double value) {
  if (!std::isfinite(value)) return "";
  if (value == 0.0) return "0";
  return fmt::format("{:.9g}", value);
}

}  // namespace divelab
