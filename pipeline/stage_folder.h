// A stage's folder is written whole or not at all: the files go into a
// temporary sibling (unique to the process), then a manifest.json that names
// every file with its SHA-256 and the inputs the stage was made from, and the
// folder is swapped into place in one rename. A folder without a manifest, or
// whose files no longer match it, is not a finished stage and is never reused.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "pipeline/stage.h"

namespace divelab::pipeline {

/// Bumped when a stage's files change in a way an older reader cannot read.
inline constexpr int kManifestFormatVersion = 1;

/// What a stage folder's manifest.json says.
struct Manifest {
  std::string stage;
  int format_version = kManifestFormatVersion;
  std::string divelab_version;
  /// Inputs by role ("video", "calibration.json", "config") -> SHA-256.
  std::map<std::string, std::string> inputs;
  /// Every file of the folder (relative) -> SHA-256.
  std::map<std::string, std::string> files;
};

/// A stage's output being written.
class StageWriter {
 public:
  /// Prepares a temporary sibling of `folder` (<parent>/.<name>.tmp-<pid>-<n>;
  /// the parent is created if missing). `folder` is the stage's final folder,
  /// e.g. DIR/kinematics in an analysis or the --out folder of a subcommand.
  StageWriter(const std::filesystem::path& folder, Stage stage);
  /// Removes the temporary folder unless it was committed.
  ~StageWriter();
  StageWriter(const StageWriter&) = delete;
  StageWriter& operator=(const StageWriter&) = delete;

  /// Where the stage writes its files.
  const std::filesystem::path& path() const { return temporary_; }
  /// Hashes the files, writes manifest.json and puts the folder in place (an
  /// earlier run's folder is replaced in the same step).
  void Commit(const std::map<std::string, std::string>& inputs);

 private:
  void RemoveAbandonedTemporaries() const;
  std::filesystem::path final_, temporary_;
  Stage stage_;
  bool committed_ = false;
};

/// Reads and checks `folder`/manifest.json: it exists, has this stage and
/// format version, and every file it lists is there with its hash. Throws
/// divelab::Error (input) saying what is wrong and what to do.
Manifest ReadManifest(const std::filesystem::path& folder, Stage stage);

/// The divelab version written into manifests and summaries.
const char* DivelabVersion();

}  // namespace divelab::pipeline
