// Where answers come from, besides the coach at the terminal: an answers file
// (YAML, for headless runs) and observations (facts measured from the video).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "advise/knowledge_base.h"

namespace divelab::advise {

/// Three-valued truth: answers may be unknown, and so may what follows from them.
enum class Truth { kFalse, kTrue, kUnknown };

/// "yes", "no" or "unknown".
const char* TruthName(Truth t);
/// Parses yes/no/unknown (also y/n/u, true/false); nullopt otherwise.
std::optional<Truth> ParseTruth(std::string value);

/// What a measurement showed, to justify an observed answer.
struct Evidence {
  std::string metric;
  std::optional<double> value;
  std::optional<double> threshold;
  std::optional<double> time_s;
  std::optional<long> frame;
  std::string ToString() const;
};

/// A fact answered from the video.
struct Observation {
  std::string fact;
  Truth value = Truth::kUnknown;
  double confidence = 1.0;
  Evidence evidence;
  std::string where;  // file and entry, e.g. "obs.json, observations[3]"
};

/// A source of observations (the kinematics-derived one comes with the pipeline).
class ObservationSource {
 public:
  virtual ~ObservationSource() = default;
  /// The observation of `fact`, if this source has one.
  virtual std::optional<Observation> Find(std::string_view fact) const = 0;
};

/// Observations read from a JSON file:
///   {"observations": [{"fact": "...", "value": "yes", "confidence": 0.9,
///                      "evidence": {"metric": "...", "value": 12.0, "threshold": 10.0,
///                                   "time_s": 0.52, "frame": 52}}]}
class JsonObservations : public ObservationSource {
 public:
  /// Reads and checks the file against `kb`: unknown facts, conclusions,
  /// invalid values and confidences outside [0, 1] are errors naming the entry.
  static JsonObservations Load(const std::filesystem::path& path, const KnowledgeBase& kb);
  std::optional<Observation> Find(std::string_view fact) const override;
  const std::vector<Observation>& all() const { return observations_; }

 private:
  std::vector<Observation> observations_;
};

/// One answer in an answers file.
struct FileAnswer {
  std::string fact;
  Truth value = Truth::kUnknown;
  int line = -1;
};

/// One fault choice in an answers file.
struct FileFault {
  std::string fault;
  int line = -1;
};

/// The answers file:
///   faults: [far, twist]      # the menu choices, in order
///   answers:
///     tuck_position: yes
///     approach_smooth: no
class AnswersFile {
 public:
  /// Reads and checks the file against `kb`: unknown facts (with the closest
  /// known id), conclusions, invalid values and unknown faults are errors
  /// with file and line.
  static AnswersFile Load(const std::filesystem::path& path, const KnowledgeBase& kb);
  /// An answers file built in memory (tests, programs); ids are not checked.
  static AnswersFile FromAnswers(std::vector<FileAnswer> answers, std::vector<FileFault> faults,
                                 std::string name = "(in memory)");
  const FileAnswer* Find(std::string_view fact) const;
  const std::vector<FileFault>& faults() const { return faults_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<FileAnswer> answers_;
  std::vector<FileFault> faults_;
};

/// The known id closest to `id` (edit distance), for "did you mean" hints.
std::string ClosestId(std::string_view id, const std::vector<std::string>& candidates);

}  // namespace divelab::advise
