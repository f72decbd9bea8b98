// Helpers shared by the advise tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "advise/consultation.h"
#include "advise/knowledge_base.h"

namespace divelab::advise::testing_support {

inline const KnowledgeBase& ShippedKnowledgeBase() {
  static const KnowledgeBase kb = KnowledgeBase::Load(DIVELAB_SOURCE_DIR "/advise/kb");
  return kb;
}

/// A scratch folder, removed with the object.
class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("divelab_advise_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path Write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::ofstream(p) << text;
    return p;
  }

 private:
  std::filesystem::path path_;
  static inline int counter_ = 0;
};

/// Runs an interactive consultation whose keys are `input` (one reply per
/// line); returns the result and, in `output`, what the terminal showed.
inline ConsultationResult RunScripted(const KnowledgeBase& kb, const std::string& input,
                                      std::string* output, ConsultOptions options = {},
                                      const AnswersFile* answers = nullptr,
                                      const ObservationSource* observations = nullptr) {
  std::istringstream in(input);
  std::ostringstream out;
  TerminalIo terminal{&in, &out};
  ConsultationResult result = Consult(kb, options, answers, observations, &terminal);
  if (output != nullptr) *output = out.str();
  return result;
}

/// The fact ids asked, in order, whatever answered them.
inline std::vector<std::string> AskedFacts(const ConsultationResult& r) {
  std::vector<std::string> ids;
  for (const auto& e : r.events) {
    if (e.kind == Event::Kind::kAnswer && e.origin != AnswerOrigin::kRule) ids.push_back(e.fact);
  }
  return ids;
}

/// The conclusions established, in order.
inline std::vector<std::string> Conclusions(const ConsultationResult& r) {
  std::vector<std::string> ids;
  for (const auto& e : r.events) {
    if (e.kind == Event::Kind::kConclusion) ids.push_back(e.fact);
  }
  return ids;
}

}  // namespace divelab::advise::testing_support
