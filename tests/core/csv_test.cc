#include "core/csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"

namespace divelab {
namespace {

TEST(Csv, ParsesHeaderRowsAndLineNumbers) {
  const CsvTable t = ParseCsv("# comment\na,b\n1,2\n\n3, 4\n", "x.csv");
  ASSERT_EQ(t.header.size(), 2u);
  EXPECT_EQ(t.header_line, 2);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.line_numbers[1], 5);
  EXPECT_EQ(*ParseCsvNumber(t, 1, 1), 4.0);
}

TEST(Csv, RaggedRowIsAnError) {
  try {
    ParseCsv("a,b\n1,2\n3\n", "x.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.csv:3"), std::string::npos) << e.what();
  }
}

TEST(Csv, NumbersAreFormattedDeterministically) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(-9.81), "-9.81");
  EXPECT_EQ(FormatNumber(std::nan("")), "");
  EXPECT_EQ(FormatNumber(1.0 / 3.0), "0.333333333");
}

TEST(AtomicFile, LeavesNoTemporaryFileBehind) {
  const auto dir = std::filesystem::temp_directory_path() / "divelab_atomic_test";
  std::filesystem::remove_all(dir);
  EnsureDirectory(dir);
  WriteFileAtomically(dir / "a.txt", "hello\n");
  WriteFileAtomically(dir / "a.txt", "again\n");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  EXPECT_THROW(WriteFileAtomically(dir / "missing" / "b.txt", "x"), Error);
  std::filesystem::remove_all(dir);
}

// Spreadsheets quote fields with commas and quotes (RFC 4180); CsvField
// writes them so and ParseCsv reads them back.
TEST(Csv, QuotedFieldsRoundTrip) {
  const std::vector<std::string> texts = {"Smith, Anna", "say \"hi\"", " padded ", "plain", ""};
  std::string line;
  for (const auto& t : texts) line += (line.empty() ? "" : ",") + CsvField(t);
  const CsvTable t = ParseCsv("a,b,c,d,e\n" + line + "\n", "q.csv");
  ASSERT_EQ(t.rows.size(), 1u);
  for (size_t i = 0; i < texts.size(); ++i) EXPECT_EQ(t.rows[0][i], texts[i]) << i;
  EXPECT_EQ(CsvField("two\nlines"), "\"two lines\"");
}

}  // namespace
}  // namespace divelab
