// The coaching texts are the project's own words: no run of eight words in
// the knowledge base, the report's texts or docs/ follows the thesis. The
// thesis is not in the repository; its eight-word runs are, as hashes
// (tests/advise/data/thesis_phrases.txt, written by scripts/thesis-phrases).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_set>
#include <vector>

namespace {

namespace fs = std::filesystem;

constexpr size_t kRun = 8;

// As scripts/thesis-phrases: FNV-1a 64 of the words joined by one space,
// its low 48 bits.
uint64_t PhraseHash(const std::vector<std::string>& words, size_t from) {
  uint64_t h = 0xCBF29CE484222325ull;
  for (size_t i = from; i < from + kRun; ++i) {
    if (i > from) h = (h ^ static_cast<unsigned char>(' ')) * 0x100000001B3ull;
    for (unsigned char c : words[i]) h = (h ^ c) * 0x100000001B3ull;
  }
  return h & 0xFFFFFFFFFFFFull;
}

std::vector<std::string> Words(const std::string& text) {
  std::vector<std::string> words;
  std::string w;
  for (unsigned char c : text) {
    if (std::isalnum(c) && c < 128) {
      w += static_cast<char>(std::tolower(c));
    } else if (!w.empty()) {
      words.push_back(std::move(w));
      w.clear();
    }
  }
  if (!w.empty()) words.push_back(std::move(w));
  return words;
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::unordered_set<uint64_t>& ThesisPhrases() {
  static const std::unordered_set<uint64_t> set = [] {
    std::unordered_set<uint64_t> s;
    std::ifstream in(fs::path(DIVELAB_SOURCE_DIR) / "tests/advise/data/thesis_phrases.txt");
    std::string line;
    while (std::getline(in, line))
      if (!line.empty()) s.insert(std::stoull(line, nullptr, 16));
    return s;
  }();
  return set;
}

// The runs of a text that the thesis has, as words.
std::vector<std::string> ThesisRunsIn(const std::string& text) {
  const auto words = Words(text);
  std::vector<std::string> found;
  for (size_t i = 0; i + kRun <= words.size(); ++i) {
    if (ThesisPhrases().count(PhraseHash(words, i)) == 0) continue;
    std::string run;
    for (size_t k = i; k < i + kRun; ++k) run += (k > i ? " " : "") + words[k];
    found.push_back(run);
  }
  return found;
}

// Every file whose words a user reads as divelab's: the rule base, the
// report's texts and pictures, the advice code's own sentences, docs/.
std::vector<fs::path> CoachingTexts() {
  const fs::path root = DIVELAB_SOURCE_DIR;
  std::vector<fs::path> files;
  for (const char* dir : {"advise/kb", "advise", "report", "report/web", "report/data", "docs"}) {
    if (!fs::is_directory(root / dir)) continue;
    for (const auto& e : fs::directory_iterator(root / dir)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".yaml" || ext == ".cc" || ext == ".h" || ext == ".md" ||
                                  ext == ".js" || ext == ".css" || ext == ".html"))
        files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(OwnWords, TheHashesOfTheThesisAreThere) {
  // About 44,500 distinct runs of eight words in the thesis.
  EXPECT_GT(ThesisPhrases().size(), 40000u);
}

TEST(OwnWords, TheCheckFindsARunOfTheThesis) {
  // A sentence the 1989 rule base used, kept here only to show that the
  // check can fail; the knowledge base says it in other words.
  EXPECT_EQ(ThesisRunsIn("so: The Diver needs to perfect the aerial position!").size(), 1u);
  EXPECT_TRUE(
      ThesisRunsIn("The shape held in the air is not yet right and needs practice.").empty());
}

TEST(OwnWords, NoCoachingTextFollowsTheThesisForEightWords) {
  const auto files = CoachingTexts();
  ASSERT_GT(files.size(), 20u);
  for (const auto& f : files) {
    for (const auto& run : ThesisRunsIn(ReadText(f)))
      ADD_FAILURE() << f.lexically_relative(DIVELAB_SOURCE_DIR).string() << ": \"" << run
                    << "\" follows the thesis word for word; say it in other words";
  }
}

}  // namespace
