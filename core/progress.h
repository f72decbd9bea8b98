// Progress reporting: long stages tell a sink how far they are, and the
// program decides how to show it (a bar on a terminal, one line per stage in
// a log, nothing in a test). Stages never print or log themselves.
#pragma once

#include <string_view>

namespace divelab {

/// Receives progress from the stages of a run. Every call may come from a
/// worker thread (the optimisation grid, the pose backend), so implementations
/// must be thread-safe. The default implementations ignore everything.
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  /// A stage begins; `what` says what it works on (a file, a count).
  virtual void StageStarted(std::string_view stage, std::string_view what) {
    (void)stage, (void)what;
  }
  /// `done` of `total` units of the current stage (frames, simulations); total 0 = unknown.
  virtual void StageProgress(std::string_view stage, long done, long total) {
    (void)stage, (void)done, (void)total;
  }
  /// A stage ends after `seconds` of wall-clock time; `summary` is one line of results.
  virtual void StageFinished(std::string_view stage, double seconds, std::string_view summary) {
    (void)stage, (void)seconds, (void)summary;
  }
  /// A stage is not run: its result is reused from an earlier run, or it is not wanted.
  virtual void StageSkipped(std::string_view stage, std::string_view why) {
    (void)stage, (void)why;
  }
  /// Something the user should know (a landmark substituted, frames lost, ...).
  virtual void Warning(std::string_view stage, std::string_view message) {
    (void)stage, (void)message;
  }
};

/// A sink that shows nothing (tests, library callers that do not care).
class NullProgress final : public ProgressSink {};

}  // namespace divelab
