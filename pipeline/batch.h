// A practice session: the videos to analyse (a folder, or a manifest with each
// video's athlete, dive and board), which of them are finished, and the
// deterministic split into shards for a cluster. Running the analyses is the
// program's (app/batch.cc: one process per video); this is what it runs and
// how it knows what is done.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config.h"

namespace divelab::pipeline {

/// One video of a session and what the manifest says about it.
struct SessionEntry {
  std::filesystem::path video;  // absolute
  /// The analysis folder's name under the batch's --out: the video's stem
  /// (with a number added where two videos share one).
  std::string id;
  std::string athlete, dive_code, board_file, fulcrum, date, notes;
  /// This video's own config file (a camera set up differently), instead of
  /// the batch's --config; absolute.
  std::string config;
  std::optional<double> board_height_m;
  std::string where;  // "session.csv line 4", or the folder
  /// A dive cut from a long recording (`divelab practice`): the recording,
  /// the clip's window in it and the take-off and entry the scan found
  /// (seconds on the recording's clock).
  struct RecordingWindow {
    std::string recording;
    double clip_start_s = 0, clip_end_s = 0, takeoff_s = 0, entry_s = 0;
  };
  std::optional<RecordingWindow> window;

  /// The config keys the manifest's columns set (athlete.name, dive.code, ...).
  std::vector<ConfigOverride> Overrides() const;
  /// The entry as session.json and batch.json hold it (what "the manifest
  /// matches" compares).
  nlohmann::ordered_json ToJson() const;
  /// Reads ToJson's object back; throws nlohmann::json::exception for a
  /// missing video or id or a field of the wrong type.
  static SessionEntry FromJson(const nlohmann::json& j);
};

/// A session: the entries in manifest (or file-name) order.
struct Session {
  std::filesystem::path source;  // the folder, the manifest, or the recording
  std::vector<SessionEntry> entries;
  /// `divelab practice`'s scan of the recording (what it found and what it
  /// rejected, and why); null for other sessions.
  nlohmann::ordered_json practice;
};

/// Writes `batch_dir`/session.json (atomically): the session's source and entries.
void WriteSessionJson(const std::filesystem::path& batch_dir, const Session& session);
/// Reads `batch_dir`/session.json; throws divelab::Error naming the file when
/// it is missing ("not a batch folder") or damaged, saying what to do.
Session ReadSessionJson(const std::filesystem::path& batch_dir);

/// The video files of a folder (by extension: mp4, mov, avi, mkv, m4v, mts,
/// webm; sorted by name; not recursive), or a manifest: YAML (a list of
/// entries, or a map with `videos:`) or CSV (a header row). Columns/keys:
/// video (required), athlete, dive, board, fulcrum, board_height_m, date,
/// notes, config; relative paths are from the manifest's folder. Errors name the
/// manifest's line.
Session ReadSession(const std::filesystem::path& session);

/// Which shard of `count` (0-based `index`) each entry falls in: entry i in
/// shard i mod count, so every entry is in exactly one and the shards differ
/// in size by at most one.
std::vector<size_t> ShardEntries(size_t entries, int index, int count);
/// "I/N" (0 <= I < N) or, when empty, SLURM_ARRAY_TASK_ID (less
/// SLURM_ARRAY_TASK_MIN) and SLURM_ARRAY_TASK_COUNT; {0, 1} when neither.
std::pair<int, int> ParseShard(const std::string& text);

/// batch.json: a finished (done or failed) analysis of one entry.
struct BatchRecord {
  std::string status;  // "done" | "failed"
  nlohmann::ordered_json entry;
  std::string video_sha256, config_sha256;
  int exit_code = 0;
  std::string error_kind, message, stage;  // of a failure
  double seconds = 0;
  nlohmann::ordered_json ToJson() const;
};
/// The record in `analysis_dir`, when there is a readable one.
std::optional<BatchRecord> ReadBatchRecord(const std::filesystem::path& analysis_dir);
/// Writes it atomically (the last thing written for a video).
void WriteBatchRecord(const std::filesystem::path& analysis_dir, const BatchRecord& record);

/// What a batch does with an entry.
enum class EntryPlan { kRun, kSkipDone, kSkipFailed };
/// kSkipDone when the record says done for this entry, video and config and
/// summary.json is there; kSkipFailed when it failed for the same and
/// neither retry_failed nor force; else kRun. `video_sha256` is computed by
/// the caller (once).
EntryPlan PlanEntry(const SessionEntry& entry, const std::filesystem::path& analysis_dir,
                    const std::string& video_sha256, const std::string& config_sha256,
                    bool retry_failed, bool force);

/// The SHA-256 a batch's records compare: the config file's text and the
/// batch's own settings that change the numbers.
std::string BatchConfigSha256(const std::filesystem::path& config_file,
                              const std::string& settings);

}  // namespace divelab::pipeline
