#include "capture/live_recording.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/subprocess.h"

namespace divelab::capture {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kList = "segments.csv";
constexpr const char* kLog = "recorder.log";
// FFmpeg writes nothing while it probes a source that has just started
// (up to its analyzeduration, 5 s, and longer on a slow link).
constexpr double kFirstDataGraceS = 15.0;
// FFmpeg's own read timeout (stall_s) ends a silent source cleanly; the
// watchdog is for a recorder stuck elsewhere.
constexpr double kWatchdogMarginS = 5.0;

fs::path PartPath(const fs::path& dir, size_t index) {
  return dir / fmt::format("part-{:05}.ts", index);
}

// FFmpeg's arguments. A camera gives raw frames, which are encoded (with a
// key frame at each segment's start); a stream is copied as it comes, its
// picture untouched.
std::vector<std::string> RecorderArguments(const std::string& source, const fs::path& dir,
                                           const LiveRecordingOptions& o) {
  std::vector<std::string> a = {"ffmpeg", "-nostdin", "-hide_banner", "-loglevel", "warning"};
  const bool device = source.rfind("/dev/", 0) == 0;
  std::string input = source;
  const auto add_to_url = [&](const std::string& key, const std::string& value) {
    if (input.find(key + "=") != std::string::npos) return;  // the user's own
    input += (input.find('?') == std::string::npos ? "?" : "&") + key + "=" + value;
  };
  const std::string stall_us = fmt::format("{}", std::llround(o.stall_s * 1e6));
  if (device) {
    a.insert(a.end(), {"-f", "v4l2"});
  } else {
    // A source that sends nothing ends FFmpeg's read after stall_s, so that
    // it closes its last segment itself (a signal cannot interrupt that read
    // without aborting the close).
    a.insert(a.end(), {"-rw_timeout", stall_us});
  }
  if (source.rfind("udp://", 0) == 0) {
    add_to_url("timeout", stall_us);
    // FFmpeg's UDP default buffer drops packets of an HD stream when the
    // reader is late for a moment (a busy core): a larger one, and a late
    // read is not fatal.
    add_to_url("fifo_size", "1000000");
    add_to_url("overrun_nonfatal", "1");
  }
  a.insert(a.end(), {"-i", input, "-map", "0:v:0", "-an"});
  if (device) {
    a.insert(a.end(),
             {"-c:v", "libx264", "-preset", "veryfast", "-crf", "16", "-pix_fmt", "yuv420p",
              "-force_key_frames", fmt::format("expr:gte(t,n_forced*{})", o.segment_s)});
  } else {
    a.insert(a.end(), {"-c:v", "copy"});
  }
  a.insert(a.end(),
           {"-f", "segment", "-segment_time", fmt::format("{}", o.segment_s), "-segment_format",
            "mpegts", "-segment_list", (dir / kList).string(), "-segment_list_type", "csv",
            "-reset_timestamps", "0", (dir / "part-%05d.ts").string()});
  return a;
}

}  // namespace

void LiveRecordingOptions::Check() const {
  if (!(segment_s >= 0.5 && segment_s <= 60))
    throw ConfigError("must be in [0.5, 60] s", {.key = "practice.live.segment_s"});
  if (!(stall_s >= 1 && stall_s <= 600))
    throw ConfigError("must be in [1, 600] s", {.key = "practice.live.stall_s"});
}

std::vector<RecordedSegment> SegmentClock::Place(std::vector<RecordedSegment> listed) {
  for (auto& s : listed) {
    const std::string name = s.path.filename().string();
    if (!first_frame_s_.contains(name)) {
      std::string out;
      const int rc = RunProgram({"ffprobe", "-v", "error", "-show_entries", "format=start_time",
                                 "-of", "default=noprint_wrappers=1:nokey=1", s.path.string()},
                                {.standard_output = &out});
      double t = std::numeric_limits<double>::quiet_NaN();
      try {
        t = std::stod(out);
      } catch (const std::exception&) {
        // Not a number: said below.
      }
      if (rc != 0 || !std::isfinite(t))
        throw ResourceError("the recorded segment's timestamps cannot be read (ffprobe)",
                            {.file = s.path.string()},
                            "check that ffprobe is installed (scripts/setup) and the disk");
      first_frame_s_[name] = t;
    }
  }
  if (listed.empty()) return listed;
  const double zero = first_frame_s_.at(listed.front().path.filename().string());
  for (size_t k = 0; k < listed.size(); ++k) {
    const double start = first_frame_s_.at(listed[k].path.filename().string()) - zero;
    listed[k].end_s += start - listed[k].start_s;  // NaN (still open) stays NaN
    listed[k].start_s = start;
    if (k > 0) listed[k - 1].end_s = start;
  }
  return listed;
}

bool IsLiveSource(const std::string& source) {
  return source.find("://") != std::string::npos || source.rfind("/dev/", 0) == 0;
}

std::vector<RecordedSegment> ReadRecordedSegments(const fs::path& dir, bool with_unlisted) {
  std::vector<RecordedSegment> segments;
  std::ifstream in(dir / kList);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    // name,start,end; a line cut short by a crash is not a segment yet.
    const size_t a = line.find(','), b = line.rfind(',');
    if (a == std::string::npos || a == b) continue;
    RecordedSegment s;
    s.path = dir / line.substr(0, a);
    try {
      s.start_s = std::stod(line.substr(a + 1, b - a - 1));
      s.end_s = std::stod(line.substr(b + 1));
    } catch (const std::exception&) {
      throw Error(fmt::format("the segment list cannot be read: \"{}\"", line),
                  {.file = (dir / kList).string(), .line = number},
                  "the recording was written by another program, or the disk is damaged");
    }
    // A segment closed before any packet reached it (a stop while FFmpeg
    // was still probing the source) holds nothing.
    std::error_code ec;
    const auto size = fs::file_size(s.path, ec);
    if (ec || size == 0 || !(s.end_s > s.start_s)) continue;
    segments.push_back(std::move(s));
  }
  if (with_unlisted) {
    const fs::path open = PartPath(dir, segments.size());
    if (fs::exists(open) && fs::file_size(open) > 0) {
      RecordedSegment s;
      s.path = open;
      s.start_s = segments.empty() ? 0.0 : segments.back().end_s;
      s.end_s = std::numeric_limits<double>::quiet_NaN();
      segments.push_back(std::move(s));
    }
  }
  return segments;
}

LiveRecorder::LiveRecorder(std::string source, fs::path dir, LiveRecordingOptions options)
    : source_(std::move(source)), dir_(std::move(dir)), options_(options) {
  options_.Check();
  fs::create_directories(dir_);
  const auto args = RecorderArguments(source_, dir_, options_);
  std::vector<char*> argv;
  for (const auto& s : args) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  const std::string log = (dir_ / kLog).string();
  const pid_t parent = getpid();
  // fork/exec rather than posix_spawn: the child must ask to be stopped
  // when divelab dies (prctl), which posix_spawn cannot. Between fork and
  // exec only async-signal-safe calls.
  const pid_t pid = fork();
  if (pid < 0) throw ResourceError("cannot start ffmpeg to record the source (fork failed)");
  if (pid == 0) {
    // Its own process group: a Ctrl-C on the terminal reaches divelab,
    // which stops the recorder after its last look at the segments.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGINT);
    if (getppid() != parent) _exit(127);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    // A full disk or a file-size limit: a write error FFmpeg reports, not a
    // signal that kills it before it closes the segment.
    signal(SIGXFSZ, SIG_IGN);
    const int null_fd = open("/dev/null", O_RDONLY);
    const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (null_fd >= 0) dup2(null_fd, 0);
    if (log_fd >= 0) {
      dup2(log_fd, 1);
      dup2(log_fd, 2);
    }
    execvp(argv[0], argv.data());
    _exit(127);
  }
  pid_ = pid;
  last_progress_ = Clock::now();
}

LiveRecorder::~LiveRecorder() {
  try {
    Stop();
  } catch (...) {
    // A destructor does not throw; the process is gone either way.
  }
}

void LiveRecorder::Reaped(int wait_status) { Ended(wait_status); }

void LiveRecorder::Ended(int wait_status) {
  pid_ = -1;
  if (stopping_) {
    if (end_reason_.empty()) end_reason_ = "stopped";
    return;
  }
  if (WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0) {
    end_reason_ = fmt::format(
        "the source stopped sending (it ended, or sent nothing for {:.0f} s: a camera unplugged, "
        "a stream that stopped)",
        options_.stall_s);
  } else if (WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 127 &&
             ReadRecordedSegments(dir_).empty() && LogTail().empty()) {
    failed_ = true;
    end_reason_ = "ffmpeg could not be started (is it installed? scripts/setup installs it)";
  } else {
    failed_ = true;
    const std::string tail = LogTail();
    end_reason_ = WIFSIGNALED(wait_status)
                      ? fmt::format("ffmpeg was killed by signal {}", WTERMSIG(wait_status))
                      : fmt::format("ffmpeg stopped with exit code {}", WEXITSTATUS(wait_status));
    if (!tail.empty()) end_reason_ += ": " + tail;
  }
}

bool LiveRecorder::Running() {
  if (pid_ < 0) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    Ended(status);
    return false;
  }
  if (r < 0) {  // reaped by someone who did not pass it on
    pid_ = -1;
    if (end_reason_.empty()) end_reason_ = "the recorder ended";
    return false;
  }
  // Progress: the closed segments and the size of the open one.
  const size_t closed = ReadRecordedSegments(dir_).size();
  std::error_code ec;
  const auto open_size = fs::file_size(PartPath(dir_, closed), ec);
  const std::uintmax_t bytes = closed * (std::uintmax_t{1} << 40) + (ec ? 0 : open_size);
  if (bytes != last_bytes_) {
    last_bytes_ = bytes;
    last_progress_ = Clock::now();
  } else if (std::chrono::duration<double>(Clock::now() - last_progress_).count() >
             options_.stall_s + kWatchdogMarginS + (bytes == 0 ? kFirstDataGraceS : 0.0)) {
    end_reason_ = fmt::format(
        "no data from the source for {:.0f} s (a camera unplugged, a stream that stopped)",
        options_.stall_s);
    Stop();
    return false;
  }
  return true;
}

void LiveRecorder::Stop() {
  if (pid_ < 0) return;
  stopping_ = true;
  // SIGINT: FFmpeg closes the open segment and its list, as at a Ctrl-C. One
  // ends its loop at the next packet; a read that waits for a source that
  // sends nothing is interrupted only by a second (FFmpeg counts them).
  int status = 0;
  const auto wait_for = [&](int tenths) {
    for (int i = 0; i < tenths * 2; ++i) {
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_ || r < 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  };
  kill(pid_, SIGINT);
  if (!wait_for(10)) {
    kill(pid_, SIGINT);
    if (!wait_for(40)) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    }
  }
  Ended(status);
}

std::string LiveRecorder::LogTail() const {
  std::ifstream in(dir_ / kLog);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  std::string tail;
  for (size_t i = lines.size() > 3 ? lines.size() - 3 : 0; i < lines.size(); ++i)
    tail += (tail.empty() ? "" : " | ") + lines[i];
  return tail;
}

}  // namespace divelab::capture
