// How the command line shows progress: a bar on a terminal, one line per
// stage otherwise (a log, a batch).
#pragma once

#include <chrono>
#include <iosfwd>
#include <memory>
#include <mutex>
#include <string>

#include "core/progress.h"

namespace divelab::app {

/// One line per finished or skipped stage, warnings as they come; on a
/// terminal also a bar for the stage at work. Thread-safe.
class ConsoleProgress final : public ProgressSink {
 public:
  /// `bar`: draw a progress bar (stderr is a terminal); `quiet`: stages only
  /// when they fail, warnings always.
  ConsoleProgress(std::ostream& out, bool bar, bool quiet = false);
  void StageStarted(std::string_view stage, std::string_view what) override;
  void StageProgress(std::string_view stage, long done, long total) override;
  void StageFinished(std::string_view stage, double seconds, std::string_view summary) override;
  void StageSkipped(std::string_view stage, std::string_view why) override;
  void Warning(std::string_view stage, std::string_view message) override;

 private:
  void ClearBar();
  std::ostream& out_;
  bool bar_, quiet_;
  bool bar_shown_ = false;
  std::chrono::steady_clock::time_point last_draw_{};
  std::mutex mutex_;
};

/// A sink for stderr: a bar when stderr is a terminal.
std::unique_ptr<ConsoleProgress> StderrProgress(bool quiet = false);

}  // namespace divelab::app
