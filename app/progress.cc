#include "app/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <iostream>

namespace divelab::app {

ConsoleProgress::ConsoleProgress(std::ostream& out, bool bar, bool quiet)
    : out_(out), bar_(bar), quiet_(quiet) {}

void ConsoleProgress::ClearBar() {
  if (bar_shown_) {
    out_ << "\r\033[K";
    bar_shown_ = false;
  }
}

void ConsoleProgress::StageStarted(std::string_view stage, std::string_view what) {
  std::lock_guard lock(mutex_);
  if (!bar_) return;
  ClearBar();
  out_ << fmt::format("{:<11} {} ...", stage, what) << std::flush;
  bar_shown_ = true;
}

void ConsoleProgress::StageProgress(std::string_view stage, long done, long total) {
  std::lock_guard lock(mutex_);
  if (!bar_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  std::string line;
  if (total > 0) {
    const int width = 30;
    const int filled = static_cast<int>(width * std::min(1.0, static_cast<double>(done) / total));
    line = fmt::format("{:<11} [{}{}] {}/{}", stage, std::string(filled, '#'),
                       std::string(width - filled, ' '), done, total);
  } else {
    line = fmt::format("{:<11} {} ...", stage, done);
  }
  out_ << "\r\033[K" << line << std::flush;
  bar_shown_ = true;
}

void ConsoleProgress::StageFinished(std::string_view stage, double seconds,
                                    std::string_view summary) {
  std::lock_guard lock(mutex_);
  ClearBar();
  if (quiet_ && summary != "failed") return;
  out_ << fmt::format("{:<11} {:>7.2f} s  {}\n", stage, seconds, summary) << std::flush;
}

void ConsoleProgress::StageSkipped(std::string_view stage, std::string_view why) {
  std::lock_guard lock(mutex_);
  ClearBar();
  if (quiet_) return;
  out_ << fmt::format("{:<11}    --     {}\n", stage, why) << std::flush;
}

void ConsoleProgress::Warning(std::string_view stage, std::string_view message) {
  std::lock_guard lock(mutex_);
  ClearBar();
  out_ << fmt::format("warning: {}: {}\n", stage, message) << std::flush;
}

std::unique_ptr<ConsoleProgress> StderrProgress(bool quiet) {
  return std::make_unique<ConsoleProgress>(std::cerr, isatty(fileno(stderr)) != 0, quiet);
}

}  // namespace divelab::app
