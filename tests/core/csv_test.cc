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

}  // namespace
}  // namespace divelab
