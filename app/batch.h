// `divelab batch`: a practice session, one `divelab analyze` process per video
// (a crash, a leak or a stuck decoder in one video cannot take the others
// down, and memory is bounded by --jobs), resumable, shardable for Slurm.
#pragma once

#include <sys/types.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "app/analysis_flags.h"
#include "pipeline/batch.h"

namespace divelab::app {

struct BatchArgs {
  std::string session, out, config, shard, collect;
  /// Passed to every analysis (--athletes and --no-history are the batch's own).
  AnalysisFlags analysis;
  int jobs = 0;  // 0: the cores
  bool retry_failed = false, force = false;
  /// The session itself, instead of reading `session` (`divelab practice`:
  /// the dives it cut from a recording).
  std::optional<pipeline::Session> given;
  /// A child of this process that is not one of the batch's analyses ended
  /// (the batch waits for any child): its pid and wait status (a live
  /// practice's recorder).
  std::function<void(pid_t, int)> on_other_child;
};

/// SIGINT and SIGTERM noted, not acted on at once: a batch and a live
/// practice stop at their next step (a wait or a sleep is interrupted).
void InstallStopHandlers();
/// The stop signal noted since the program started (0: none).
int StopSignalReceived();

/// Runs the batch (or, with `collect`, builds the session report and the
/// athlete store from the shards' folders). `self` is this program's path.
/// Returns 0 when every video is done, 1 when any failed.
int RunBatch(const BatchArgs& args, const std::string& self);

/// `analyze --status-file`: what a batch reads of one analysis's end.
void WriteAnalysisStatus(const std::string& file, int exit_code, const std::string& kind,
                         const std::string& message, const std::string& stage);

}  // namespace divelab::app
