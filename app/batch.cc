#include "app/batch.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "app/cli_support.h"
#include "app/command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/file_lock.h"
#include "core/hash.h"
#include "pipeline/analyze.h"
#include "pipeline/athlete_store.h"
#include "pipeline/batch.h"
#include "pipeline/options.h"
#include "report/session.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;
using pipeline::BatchRecord;
using pipeline::Session;
using pipeline::SessionEntry;

std::atomic<int> g_stop_signal{0};  // the one global: a signal handler can reach nothing else

extern "C" void OnStopSignal(int signal) { g_stop_signal.store(signal); }

// Only one batch writes a folder (or one shard of it) at a time. The shards of
// a cluster job share the folder, each with its own videos and lock.
FileLock LockFolder(const fs::path& dir, const std::string& name = ".batch.lock") {
  return FileLock(dir / name, false, "another batch is writing this folder",
                  "wait for it to finish, or give another --out");
}

std::string Clock_(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  return s >= 3600 ? fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
                   : fmt::format("{}:{:02}", s / 60, s % 60);
}

// One running analysis.
struct Job {
  size_t entry = 0;
  pid_t pid = -1;
  Clock::time_point started;
  std::string video_sha256;
};

class Batch {
 public:
  Batch(const BatchArgs& args, std::string self) : args_(args), self_(std::move(self)) {}

  int Run() {
    const fs::path out = args_.out;
    session_ = args_.given ? *args_.given : pipeline::ReadSession(args_.session);
    // The config is checked once here, so that a mistake in it is one error,
    // not one failure per video.
    std::unique_ptr<Config> config;
    options_ = pipeline::LoadPipelineOptions(args_.config, Overrides(), &config);
    EnsureDirectory(out);
    const auto [index, count] = pipeline::ParseShard(args_.shard);
    const FileLock lock = LockFolder(
        out, count == 1 ? ".batch.lock" : fmt::format(".batch-shard-{}-of-{}.lock", index, count));
    session_id_ = fs::weakly_canonical(fs::absolute(out)).string();
    try {
      store_ = args_.analysis.athletes.empty() ? pipeline::StoreFolder(options_.history)
                                               : fs::absolute(args_.analysis.athletes);
    } catch (const Error&) {
      // No folder for the store (no HOME): an error only if someone is named.
      const bool named = std::any_of(session_.entries.begin(), session_.entries.end(),
                                     [](const SessionEntry& e) { return !e.athlete.empty(); });
      if (named && UsesHistory()) throw;
    }
    pipeline::WriteSessionJson(out, session_);
    const auto mine = pipeline::ShardEntries(session_.entries.size(), index, count);
    // Each video's config is checked before any runs, like the batch's.
    for (size_t i : mine) {
      const auto& e = session_.entries[i];
      if (e.config.empty()) continue;
      std::unique_ptr<Config> own;
      try {
        pipeline::LoadPipelineOptions(e.config, Overrides(), &own);
      } catch (Error& err) {
        err.WithHint(fmt::format("the config of {} ({})", e.id, e.where));
        throw;
      }
    }

    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    jobs_ = args_.jobs > 0 ? args_.jobs : cores;
    threads_per_job_ = std::max(1, cores / jobs_);

    std::vector<std::pair<size_t, std::string>> to_run;
    for (size_t i : mine) {
      const SessionEntry& e = session_.entries[i];
      const fs::path dir = out / e.id;
      std::string sha;
      try {
        sha = Sha256OfFile(e.video);
      } catch (const Error& err) {
        // A video that cannot be read is that video's failure, not the batch's.
        EnsureDirectory(dir);
        BatchRecord r;
        r.status = "failed";
        r.entry = e.ToJson();
        r.exit_code = ExitCode(err.kind());
        r.error_kind = ErrorKindName(err.kind());
        r.message = err.what();
        r.stage = "input";
        pipeline::WriteBatchRecord(dir, r);
        Report(e, r, false);
        continue;
      }
      const std::string config_sha = pipeline::BatchConfigSha256(ConfigOf(e), Settings());
      config_sha256_by_entry_[i] = config_sha;
      switch (pipeline::PlanEntry(e, dir, sha, config_sha, args_.retry_failed, args_.force)) {
        case pipeline::EntryPlan::kRun:
          to_run.emplace_back(i, sha);
          break;
        case pipeline::EntryPlan::kSkipDone:
          ++skipped_done_;
          break;
        case pipeline::EntryPlan::kSkipFailed:
          ++skipped_failed_;
          ++failed_;
          break;
      }
    }
    total_ = to_run.size();
    std::cerr << fmt::format(
        "batch: {} videos in {}{}; {} to analyse, {} already done, {} failed before{}; {} "
        "job(s) of {} thread(s)\n",
        session_.entries.size(), session_.source.string(),
        count > 1 ? fmt::format(" (shard {}/{}: {} of them)", index, count, mine.size()) : "",
        to_run.size(), skipped_done_, skipped_failed_,
        skipped_failed_ > 0 ? " (--retry-failed runs them again)" : "", jobs_, threads_per_job_);

    InstallStopHandlers();
    started_ = Clock::now();
    size_t next = 0;
    std::map<pid_t, Job> running;
    while ((next < to_run.size() || !running.empty())) {
      while (g_stop_signal.load() == 0 && next < to_run.size() &&
             static_cast<int>(running.size()) < jobs_) {
        Job j;
        j.entry = to_run[next].first;
        j.video_sha256 = to_run[next].second;
        ++next;
        j.pid = Start(session_.entries[j.entry], out / session_.entries[j.entry].id);
        j.started = Clock::now();
        running[j.pid] = j;
      }
      if (running.empty()) break;
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, 0);
      if (pid < 0) {
        if (errno == EINTR) {
          if (g_stop_signal.load() != 0) StopAll(running);
          continue;
        }
        throw InternalError(fmt::format("waitpid: {}", std::strerror(errno)));
      }
      const auto it = running.find(pid);
      if (it == running.end()) {
        if (args_.on_other_child) args_.on_other_child(pid, status);
        continue;
      }
      const Job job = it->second;
      running.erase(it);
      if (g_stop_signal.load() != 0) continue;  // interrupted: not a result
      Finish(job, status, out);
    }
    ClearBar();
    if (const int signal = g_stop_signal.load(); signal != 0) {
      std::cerr << fmt::format(
          "batch: stopped by signal {}; {} finished this run; rerun the same command to go on\n",
          signal, done_ + failed_ - skipped_failed_);
      return 128 + signal;
    }
    if (count == 1) {
      FinishSession(out, session_, store_, UsesHistory() && !store_.empty());
    } else {
      std::cerr << fmt::format(
          "batch: shard {}/{} finished; when every shard has, run `divelab batch --collect {}`\n",
          index, count, out.string());
    }
    std::cerr << fmt::format("batch: {} done, {} failed ({} analysed this run in {})\n",
                             done_ + skipped_done_, failed_, total_, Clock_(Seconds(started_)));
    return failed_ > 0 ? 1 : 0;
  }

  // The session report and the athlete store from the analysis folders (the
  // end of a batch, or --collect after the shards).
  static void FinishSession(const fs::path& out, const Session& session, const fs::path& store,
                            bool use_history) {
    std::vector<pipeline::AthleteDive> dives;
    for (const auto& e : session.entries) {
      const auto r = pipeline::ReadBatchRecord(out / e.id);
      if (!r || r->status != "done" || e.athlete.empty()) continue;
      dives.push_back(pipeline::DiveFromSummary(DiveSummary::Load(out / e.id / "summary.json"),
                                                out / e.id,
                                                fs::weakly_canonical(fs::absolute(out)).string()));
    }
    if (use_history && !dives.empty()) {
      pipeline::AthleteStore(store).Record(dives);
      std::cerr << fmt::format("batch: {} dive(s) recorded in the athlete store {}\n", dives.size(),
                               store.string());
    }
    const auto files = report::WriteSessionReport(out);
    std::cout << "session report in " << fs::absolute(files.html).string() << " and "
              << fs::absolute(files.csv).string() << "\n";
  }

 private:
  const BatchArgs& args_;
  std::string self_;
  Session session_;
  pipeline::PipelineOptions options_;
  std::string session_id_;
  std::map<size_t, std::string> config_sha256_by_entry_;
  fs::path store_;
  int jobs_ = 1, threads_per_job_ = 1;
  size_t total_ = 0, finished_ = 0, done_ = 0, failed_ = 0, skipped_done_ = 0, skipped_failed_ = 0;
  Clock::time_point started_;
  bool bar_shown_ = false;

  bool UsesHistory() const { return options_.history.use && !args_.analysis.no_history; }
  std::string ConfigOf(const SessionEntry& e) const {
    return e.config.empty() ? args_.config : e.config;
  }

  // The batch's own --athletes and --no-history are not config keys of the
  // analyses: it passes the store on itself.
  std::vector<ConfigOverride> Overrides() const { return args_.analysis.SetOverrides(); }

  // What changes the numbers besides the config file: a record made with
  // other settings is not "finished" for this run.
  std::string Settings() const {
    Json s{{"set", args_.analysis.set},
           {"no_optimise", args_.analysis.no_optimise},
           {"no_report", args_.analysis.no_report},
           {"no_overlay", args_.analysis.no_overlay},
           {"history", UsesHistory() ? store_.string() : ""}};
    return s.dump();
  }

  static void StopAll(const std::map<pid_t, Job>& running) {
    for (const auto& [pid, job] : running) ::kill(pid, SIGTERM);
  }

  pid_t Start(const SessionEntry& e, const fs::path& dir) {
    EnsureDirectory(dir);
    // Whatever a killed run left is not taken as finished: the record goes
    // first, and is written again only when this analysis has ended.
    std::error_code ec;
    fs::remove(dir / "batch.json", ec);
    fs::remove(dir / ".status.json", ec);
    std::vector<std::string> argv = {self_, "analyze", e.video.string(), "-o", dir.string()};
    if (const std::string c = ConfigOf(e); !c.empty()) argv.insert(argv.end(), {"-c", c});
    // The cores are shared between the jobs, not each job's threads between all of them.
    const std::string t = std::to_string(threads_per_job_);
    argv.insert(argv.end(),
                {"--set", "optimise.threads=" + t, "--set", "digitize.pose.threads=" + t});
    for (const auto& o : e.Overrides())
      argv.insert(argv.end(), {"--set", o.key + "=" + o.value_yaml});
    for (const auto& s : args_.analysis.set) argv.insert(argv.end(), {"--set", s});
    argv.insert(argv.end(), {"--session", session_id_, "--no-record-history", "--status-file",
                             (dir / ".status.json").string()});
    if (UsesHistory() && !store_.empty()) {
      argv.insert(argv.end(), {"--athletes", store_.string()});
    } else {
      argv.push_back("--no-history");
    }
    for (const auto& a : args_.analysis.OmissionArgs()) argv.push_back(a);
    const fs::path log = dir / "analyze.log";
    std::cout.flush();
    std::cerr.flush();
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) throw ResourceError(fmt::format("fork: {}", std::strerror(errno)), {});
    if (pid == 0) {
      // The child: killed with the batch (SIGKILL included), output to its log.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(137);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      const int null = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
      if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2);
      if (null >= 0) ::dup2(null, 0);
      std::vector<char*> cargv;
      for (auto& a : argv) cargv.push_back(a.data());
      cargv.push_back(nullptr);
      ::execv(self_.c_str(), cargv.data());
      ::_exit(127);
    }
    return pid;
  }

  void Finish(const Job& job, int status, const fs::path& out) {
    const SessionEntry& e = session_.entries[job.entry];
    const fs::path dir = out / e.id;
    BatchRecord r;
    r.entry = e.ToJson();
    r.video_sha256 = job.video_sha256;
    r.config_sha256 = config_sha256_by_entry_[job.entry];
    r.seconds = Seconds(job.started);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::ifstream in(dir / ".status.json");
    nlohmann::json st;
    try {
      if (in) st = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
      st = nullptr;
    }
    if (r.exit_code == 0 && fs::exists(dir / "summary.json")) {
      r.status = "done";
    } else {
      r.status = "failed";
      if (st.is_object()) {
        r.error_kind = st.value("kind", "");
        r.message = st.value("message", "");
        r.stage = st.value("stage", "");
      }
      if (r.message.empty()) {
        r.error_kind = "internal";
        r.message =
            WIFSIGNALED(status)
                ? fmt::format("the analysis was killed by signal {}", WTERMSIG(status))
                : fmt::format("the analysis ended with exit code {} and no message", r.exit_code);
        r.message += "; see " + (dir / "analyze.log").string();
      }
    }
    std::error_code ec;
    fs::remove(dir / ".status.json", ec);
    pipeline::WriteBatchRecord(dir, r);
    Report(e, r, true);
  }

  void Report(const SessionEntry& e, const BatchRecord& r, bool ran) {
    if (ran) ++finished_;
    (r.status == "done" ? done_ : failed_) += 1;
    ClearBar();
    const double elapsed = Seconds(started_);
    const size_t left = total_ - std::min(total_, finished_);
    std::string line = ran ? fmt::format("[{}/{}] {}: {}", finished_, total_, e.id, r.status)
                           : fmt::format("[-] {}: {}", e.id, r.status);
    if (r.status == "failed")
      line += fmt::format(" in {} ({} error, exit {}): {}", r.stage.empty() ? "?" : r.stage,
                          r.error_kind, r.exit_code, r.message);
    else
      line += fmt::format(" ({:.1f} s)", r.seconds);
    line += fmt::format(" | {} done, {} failed, {} left | elapsed {}", done_ + skipped_done_,
                        failed_, left, Clock_(elapsed));
    if (finished_ > 0 && left > 0)
      line += ", about " + Clock_(elapsed / static_cast<double>(finished_) * left) + " left";
    std::cerr << line << "\n";
    if (isatty(fileno(stderr)) != 0 && total_ > 0) {
      const int width = 30;
      const int filled = static_cast<int>(width * finished_ / total_);
      std::cerr << "[" << std::string(filled, '#') << std::string(width - filled, '-') << "] "
                << finished_ << "/" << total_ << std::flush;
      bar_shown_ = true;
    }
  }

  void ClearBar() {
    if (bar_shown_) std::cerr << "\r\033[K" << std::flush;
    bar_shown_ = false;
  }

  static double Seconds(Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
  }
};

}  // namespace

void WriteAnalysisStatus(const std::string& file, int exit_code, const std::string& kind,
                         const std::string& message, const std::string& stage) {
  const Json j{{"exit_code", exit_code}, {"kind", kind}, {"message", message}, {"stage", stage}};
  WriteFileAtomically(file, j.dump(2) + "\n");
}

void InstallStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a wait returns EINTR and the loop sees the signal
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

int StopSignalReceived() { return g_stop_signal.load(); }

int RunBatch(const BatchArgs& args, const std::string& self) {
  if (!args.collect.empty()) {
    const fs::path out = args.collect;
    const Session session = pipeline::ReadSessionJson(out);
    const FileLock lock = LockFolder(out);
    std::unique_ptr<Config> config;
    const auto options = pipeline::LoadPipelineOptions(args.config, {}, &config);
    const fs::path store = args.analysis.athletes.empty() ? pipeline::StoreFolder(options.history)
                                                          : fs::absolute(args.analysis.athletes);
    size_t done = 0, failed = 0, missing = 0;
    for (const auto& e : session.entries) {
      const auto r = pipeline::ReadBatchRecord(out / e.id);
      if (!r) {
        ++missing;
        std::cerr << fmt::format("collect: {} not analysed (no batch.json in {})\n", e.id,
                                 (out / e.id).string());
      } else {
        (r->status == "done" ? done : failed) += 1;
      }
    }
    Batch::FinishSession(out, session, store, options.history.use && !args.analysis.no_history);
    std::cerr << fmt::format("collect: {} done, {} failed, {} not analysed\n", done, failed,
                             missing);
    return failed + missing > 0 ? 1 : 0;
  }
  if ((args.session.empty() && !args.given) || args.out.empty()) {
    throw ConfigError("batch needs SESSION and --out (or --collect DIR)", {.key = "SESSION"},
                      "divelab batch SESSION --out DIR");
  }
  return Batch(args, self).Run();
}

Command RegisterBatch(CLI::App& app, const CommandContext& context) {
  auto args = std::make_shared<BatchArgs>();
  auto* bat = app.add_subcommand(
      "batch",
      "analyse a practice session: a folder of videos or a manifest (YAML/CSV), in parallel, "
      "resumable; writes session.html and session.csv");
  bat->add_option("SESSION", args->session, "a folder of videos, or a manifest (.yaml/.csv)");
  AddOutFolder(bat, args->out, "the batch folder: one analysis folder per video");
  bat->add_option("-c,--config", args->config,
                  "YAML config for every video (keys: configs/default.yaml)");
  bat->add_option("-j,--jobs", args->jobs, "videos analysed at once (default: the cores)")
      ->check(CLI::Range(1, 256));
  bat->add_flag("--retry-failed", args->retry_failed,
                "analyse the videos that failed before again");
  bat->add_flag("--force", args->force, "analyse every video again");
  bat->add_option("--shard", args->shard,
                  "I/N: only the I-th of N shards (0-based; default from SLURM_ARRAY_TASK_ID and "
                  "SLURM_ARRAY_TASK_COUNT)");
  bat->add_option("--collect", args->collect,
                  "DIR: build the session report and the athlete store from the shards' folder");
  args->analysis.Register(bat);
  const std::string self = context.self;
  return {bat, [args, self] { return RunBatch(*args, self); }};
}

}  // namespace divelab::app
