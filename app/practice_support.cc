#include "app/practice_support.h"

#include <fmt/format.h>
#include <pthread.h>

#include <csignal>
#include <fstream>
#include <iostream>

#include "app/cli_support.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/subprocess.h"

namespace divelab::app {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

std::vector<std::string> SplitDiverNames(const std::string& list) {
  std::vector<std::string> names;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t end = std::min(list.find(',', start), list.size());
    std::string name = list.substr(start, end - start);
    const size_t a = name.find_first_not_of(' '), b = name.find_last_not_of(' ');
    name = a == std::string::npos ? "" : name.substr(a, b - a + 1);
    if (name.empty())
      throw ConfigError("--divers has an empty name", {.key = "--divers"},
                        "give the names separated by commas: --divers \"Ann,Ben\"");
    names.push_back(name);
    start = end + 1;
  }
  return names;
}

fs::path CutClip(const ClipInput& from, double start_s, double end_s, const fs::path& dir,
                 const std::string& id) {
  const fs::path clip = dir / (id + ".mp4"), record = dir / (id + ".json");
  const Json want{{"from", from.identity}, {"start_s", start_s}, {"end_s", end_s}};
  if (fs::exists(clip)) {
    std::ifstream in(record);
    try {
      if (in && Json::parse(in) == want) return clip;
    } catch (const nlohmann::json::exception&) {
      // Damaged: cut again.
    }
  }
  EnsureDirectory(dir);
  const fs::path tmp = TemporarySibling(clip);
  const std::string start = fmt::format("{:.6f}", start_s),
                    duration = fmt::format("{:.6f}", end_s - start_s);
  std::vector<std::string> argv = {"ffmpeg", "-nostdin", "-v", "error", "-y"};
  if (!from.decode_to_start) argv.insert(argv.end(), {"-ss", start});
  argv.insert(argv.end(), {"-i", from.input});
  if (from.decode_to_start) argv.insert(argv.end(), {"-ss", start});
  argv.insert(argv.end(),
              {"-t", duration, "-map", "0:v:0", "-c:v", "libx264", "-preset", "veryfast", "-crf",
               "12", "-pix_fmt", "yuv420p", "-an", "-f", "mp4", tmp.string()});
  const int rc = RunProgram(argv, {.working_dir = from.working_dir});
  if (rc != 0) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw ResourceError(
        fmt::format("ffmpeg could not cut {:.2f}..{:.2f} s of the recording (exit {})", start_s,
                    end_s, rc),
        {.file = from.working_dir.empty() ? from.input : from.working_dir.string()},
        "check that ffmpeg is installed (scripts/setup) and that the disk has room (a full disk "
        "or a file-size limit stops the cut)");
  }
  MoveIntoPlace(tmp, clip);
  WriteFileAtomically(record, want.dump(2) + "\n");
  return clip;
}

// The server's threads never take SIGINT or SIGTERM (they are blocked when
// the threads start); the batch's own handler has them while it runs, so
// that a Ctrl-C then stops the analyses as in `divelab batch`.
int ServeWhile(const fs::path& dir, const SessionServerOptions& options,
               const std::function<int()>& work) {
  const sigset_t stop_signals = StopSignals();
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  SessionServer server(dir, options);
  server.Start();
  std::cout << "serving " << dir.string() << " at " << server.Url() << std::endl;
  pthread_sigmask(SIG_UNBLOCK, &stop_signals, nullptr);
  const int rc = work();     // a throw stops the server on its way out
  if (rc >= 128) return rc;  // stopped by a signal: the server with it
  // The batch leaves its handler in place: back to waiting for the signal.
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::cout << "every dive analysed; still serving at " << server.Url() << " (Ctrl-C stops)"
            << std::endl;
  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  server.Stop();
  return rc;
}

}  // namespace divelab::app
