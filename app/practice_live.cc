// `divelab practice SOURCE --live --out DIR`: a practice from a camera or a
// stream, as it happens. FFmpeg records the source into short segments
// (capture/live_recording.h); each closed segment is scanned as it comes
// (the same scan as a recording's: pipeline/practice.h); a dive is cut and
// analysed as soon as its diver is in the water and its clip's last second
// is recorded, while the recording goes on.
//
// Each run of the recorder is a take (DIR/recording/take-NN) on its own
// clock, placed on the session's by when it started. DIR/live.json keeps
// the takes and the dives found, so that a run stopped (a signal, a crash,
// a full disk) and started again goes on: the earlier take is scanned to
// its end, its dives are cut and those not yet analysed are analysed, then
// a new take records.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include "app/practice_support.h"
#include "capture/calibration.h"
#include "capture/live_recording.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/file_lock.h"
#include "pipeline/options.h"
#include "pipeline/practice.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// One run of the recorder.
struct Take {
  int number = 1;
  double started_unix_s = 0;
  double offset_s = 0;  // its clock's zero on the session's clock
  bool closed = false;
  std::string ended_because;
  fs::path Dir(const fs::path& out) const {
    return out / "recording" / fmt::format("take-{:02}", number);
  }
};

// A dive found: its take and its times on the take's clock.
struct LiveDive {
  std::string id;
  int take = 1;
  pipeline::FoundDive found;
};

struct LiveState {
  std::string source;
  std::vector<Take> takes;
  std::vector<LiveDive> dives;
};

void WriteState(const fs::path& out, const LiveState& s) {
  Json takes = Json::array(), dives = Json::array();
  for (const Take& t : s.takes)
    takes.push_back({{"number", t.number},
                     {"started_unix_s", t.started_unix_s},
                     {"offset_s", t.offset_s},
                     {"closed", t.closed},
                     {"ended_because", t.ended_because}});
  for (const LiveDive& d : s.dives)
    dives.push_back({{"id", d.id}, {"take", d.take}, {"found", pipeline::FoundDiveJson(d.found)}});
  const Json j{{"source", s.source}, {"takes", takes}, {"dives", dives}};
  WriteFileAtomically(out / "live.json", j.dump(2) + "\n");
}

LiveState ReadState(const fs::path& out, const std::string& source) {
  LiveState s;
  s.source = source;
  const fs::path file = out / "live.json";
  if (!fs::exists(file)) return s;
  try {
    std::ifstream in(file);
    const Json j = Json::parse(in);
    s.source = j.at("source").get<std::string>();
    for (const Json& t : j.at("takes"))
      s.takes.push_back({t.at("number").get<int>(), t.at("started_unix_s").get<double>(),
                         t.at("offset_s").get<double>(), t.at("closed").get<bool>(),
                         t.at("ended_because").get<std::string>()});
    for (const Json& d : j.at("dives")) {
      const Json& f = d.at("found");
      s.dives.push_back(
          {d.at("id").get<std::string>(), d.at("take").get<int>(), pipeline::FoundDiveFromJson(f)});
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("the live practice's state is damaged ({})", e.what()),
                {.file = file.string()},
                "give another --out, or delete live.json to start the session afresh (the "
                "recordings under recording/ stay)");
  }
  if (s.source != source)
    throw Error(fmt::format("this session folder records {}, not {}", s.source, source),
                {.file = file.string()}, "give the same source, or another --out");
  return s;
}

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// The scan of one take, segment by segment, its samples kept in the take's
// folder so that a restart does not look again.
class TakeScan {
 public:
  TakeScan(const fs::path& dir, const pipeline::PipelineOptions& options)
      : dir_(dir), options_(options) {
    video_.frame_rate_hz = options.video.frame_rate_hz;
  }

  // Scans the segments closed since the last call (with `to_the_end`, the
  // one left open by a recorder that died too). False until the first
  // segment has calibrated the take.
  bool Update(bool to_the_end) {
    segments_ = clock_.Place(capture::ReadRecordedSegments(dir_, to_the_end));
    if (segments_.empty()) return false;
    if (!scanner_ && !Begin(to_the_end)) return false;
    bool scanned = false;
    for (; scanned_ < segments_.size(); ++scanned_) {
      const auto& s = segments_[scanned_];
      try {
        scanner_->Scan(s.path, video_, s.start_s);
      } catch (const Error& e) {
        // One damaged segment (a crash as it was written) is a gap in the
        // recording, not the end of the practice.
        std::cerr << fmt::format("practice: {} skipped: {}\n", s.path.filename().string(),
                                 e.what());
      }
      scanned = true;
    }
    if (scanned) {
      Json j = scanner_->SamplesJson();
      j["segments_scanned"] = scanned_;
      j["segment_last"] = segments_[scanned_ - 1].path.filename().string();
      WriteFileAtomically(dir_ / "scan.json", j.dump() + "\n");
    }
    return true;
  }

  size_t scanned() const { return scanned_; }
  pipeline::PracticeScan Result(bool still_recording) const {
    return scanner_->Result(still_recording);
  }

  // What the clip [start_s, end_s] is cut from: the segments it spans.
  ClipInput ClipOf(double start_s, double end_s, double* local_start_s) const {
    ClipInput in;
    in.working_dir = dir_;
    in.decode_to_start = true;
    std::string list;
    Json names = Json::array();
    for (const auto& s : segments_) {
      const bool after = !std::isnan(s.end_s) && s.end_s <= start_s;
      if (after || s.start_s >= end_s) continue;
      if (names.empty()) *local_start_s = start_s - s.start_s;
      const std::string name = s.path.filename().string();
      list += (list.empty() ? "" : "|") + name;
      names.push_back(name);
    }
    if (names.empty())
      throw InternalError(fmt::format("no segment holds {:.2f}..{:.2f} s", start_s, end_s));
    in.input = "concat:" + list;
    in.identity = {{"take", dir_.filename().string()}, {"segments", names}};
    return in;
  }

 private:
  // Calibrates the take from its first segment in which the targets are
  // seen (the camera may have been moved between takes; someone may stand
  // in front of the tags as recording starts): false while none has yet.
  bool Begin(bool to_the_end) {
    std::optional<capture::CalibrationResult> calibration;
    for (; !calibration && calibrating_ < segments_.size(); ++calibrating_) {
      const bool last_try = calibrating_ + 1 >= kCalibrationTries ||
                            (to_the_end && calibrating_ + 1 == segments_.size());
      try {
        calibration =
            capture::CalibrateVideo(segments_[calibrating_].path, video_, options_.calibration);
      } catch (Error& e) {
        if (last_try)
          throw e.WithHint(fmt::format("no calibration from the take's first {} segment(s) ({})",
                                       calibrating_ + 1, dir_.string()));
        std::cerr << fmt::format("practice: {} does not calibrate ({}); trying the next\n",
                                 segments_[calibrating_].path.filename().string(), e.what());
      }
    }
    if (!calibration) return false;
    scanner_ = std::make_unique<pipeline::PracticeScanner>(*calibration, options_.practice);
    return Restore();
  }

  // What a run before looked at, when its samples are for these segments.
  bool Restore() {
    const fs::path saved = dir_ / "scan.json";
    if (!fs::exists(saved)) return true;
    std::ifstream in(saved);
    Json j;
    try {
      j = Json::parse(in);
    } catch (const nlohmann::json::exception&) {
      return true;  // cut short by a crash: look again
    }
    const size_t n = j.value("segments_scanned", size_t{0});
    if (n == 0 || n > segments_.size() ||
        segments_[n - 1].path.filename().string() != j.value("segment_last", std::string{}))
      return true;
    scanner_->RestoreSamples(j);
    scanned_ = n;
    return true;
  }

  fs::path dir_;
  const pipeline::PipelineOptions& options_;
  capture::VideoOptions video_;
  std::vector<capture::RecordedSegment> segments_;
  capture::SegmentClock clock_;
  std::unique_ptr<pipeline::PracticeScanner> scanner_;
  size_t scanned_ = 0;
  size_t calibrating_ = 0;  // the next segment to calibrate from
  // Segments tried for a calibration before the take is given up (about
  // 10 s of a 2 s segment stream).
  static constexpr size_t kCalibrationTries = 5;
};

class LivePractice {
 public:
  LivePractice(PracticeArgs& args, std::string self, pipeline::PipelineOptions options)
      : args_(args),
        self_(std::move(self)),
        options_(std::move(options)),
        out_(fs::absolute(args.batch.out)) {
    if (!args.divers.empty()) divers_ = SplitDiverNames(args.divers);
  }

  int Run() {
    EnsureDirectory(out_);
    const FileLock lock(out_ / ".live.lock", false,
                        "another live practice records into this folder",
                        "stop it first, or give another --out");
    state_ = ReadState(out_, args_.recording);
    InstallStopHandlers();
    Take take;
    take.number = static_cast<int>(state_.takes.size()) + 1;
    take.started_unix_s = UnixNow();
    take.offset_s = state_.takes.empty()
                        ? 0.0
                        : take.started_unix_s - state_.takes.front().started_unix_s +
                              state_.takes.front().offset_s;
    const fs::path dir = take.Dir(out_);
    // A take number is reused only when its take recorded nothing.
    fs::remove_all(dir);
    capture::LiveRecorder recorder(args_.recording, dir, options_.practice.live);
    recorder_ = &recorder;
    state_.takes.push_back(take);
    WriteState(out_, state_);
    std::cerr << fmt::format("practice: recording {} into {} (take {})\n", args_.recording,
                             dir.string(), take.number);
    // What an earlier run left, while this one records: its take scanned
    // to its end, its dives cut and analysed.
    for (Take& t : state_.takes) {
      if (t.closed || t.number == take.number) continue;
      if (t.ended_because.empty()) t.ended_because = "the run recording it stopped";
      try {
        TakeScan earlier(t.Dir(out_), options_);
        if (earlier.Update(true)) Register(t, earlier, earlier.Result(false));
      } catch (const Error& e) {
        // A take that cannot be scanned (its tags never seen) would stop
        // every run after: it is left out, and says why.
        if (e.kind() == ErrorKind::kResource) throw;  // the disk: not the take's fault
        std::cerr << fmt::format("practice: take {} is left out: {}\n", t.number, e.what());
        t.ended_because += fmt::format("; left out: {}", e.what());
      }
      t.closed = true;
      WriteState(out_, state_);
    }
    WriteOutputs();
    if (Analyse() >= 128) return Stopped();

    TakeScan scan(dir, options_);
    bool got_video = false;
    size_t written = 0;
    while (StopSignalReceived() == 0) {
      const bool running = recorder.Running();
      if (scan.Update(!running)) {
        if (!got_video) {
          got_video = true;
          std::cerr << "practice: the source is recording; dives are analysed as they end\n";
        }
        if (Register(state_.takes.back(), scan, scan.Result(running))) {
          WriteState(out_, state_);
          WriteOutputs();
          written = scan.scanned();
          if (Analyse() >= 128) break;
        } else if (scan.scanned() != written) {
          WriteOutputs();  // what was rejected so far, the take's length
          written = scan.scanned();
        }
      }
      if (!running) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));  // a signal ends it early
    }
    recorder.Stop();
    recorder_ = nullptr;
    if (!got_video && capture::ReadRecordedSegments(dir, true).empty()) {
      state_.takes.pop_back();
      WriteState(out_, state_);
      fs::remove_all(dir);
      if (StopSignalReceived() != 0) return Stopped();
      throw ResourceError(
          fmt::format("no video came from {}: {}", args_.recording, recorder.end_reason()),
          {.file = args_.recording},
          "check the address (and that the camera or the stream is on), then run "
          "again");
    }
    Take& mine = state_.takes.back();
    if (StopSignalReceived() != 0) {
      mine.ended_because = "stopped by a signal";
      WriteState(out_, state_);
      return Stopped();
    }
    mine.closed = true;
    mine.ended_because = recorder.end_reason();
    WriteState(out_, state_);
    WriteOutputs();
    const int rc = Analyse();
    if (rc >= 128) return Stopped();
    if (recorder.failed())
      throw ResourceError(
          fmt::format("the recording stopped: {}", recorder.end_reason()), {.file = dir.string()},
          "what was recorded before is kept and its dives are analysed; free disk space (a "
          "full disk or a file-size limit shows as \"File too large\" or \"No space left\") "
          "and run the same command again to go on");
    std::cerr << fmt::format(
        "practice: {} at {:.1f} s of take {}; {} dive(s) in the session. Run the same command "
        "again to go on recording.\n",
        mine.ended_because, Scanned(mine), mine.number, state_.dives.size());
    return rc;
  }

 private:
  int Stopped() const {
    std::cerr << "practice: stopped by a signal; what was recorded is kept. Run the same command "
                 "again to go on: the dives not yet analysed are analysed first.\n";
    return 128 + StopSignalReceived();
  }

  double Scanned(const Take& t) const {
    const auto it = results_.find(t.number);
    return it == results_.end() ? 0.0 : it->second.duration_s;
  }

  // Adds the scan's dives not known yet, each cut into its clip. True when
  // any was added.
  bool Register(const Take& take, const TakeScan& scan, pipeline::PracticeScan result) {
    bool added = false;
    for (const auto& d : result.dives) {
      const bool known =
          std::any_of(state_.dives.begin(), state_.dives.end(), [&](const LiveDive& k) {
            return k.take == take.number && std::abs(k.found.takeoff_s - d.takeoff_s) < 0.5;
          });
      if (known) continue;
      LiveDive dive{fmt::format("dive-{:02}", state_.dives.size() + 1), take.number, d};
      double local_start = 0;
      const ClipInput in = scan.ClipOf(d.clip_start_s, d.clip_end_s, &local_start);
      CutClip(in, local_start, local_start + d.clip_end_s - d.clip_start_s, out_ / "clips",
              dive.id);
      std::cerr << fmt::format("practice: {} (take {}): take-off {:.2f} s, {} {:.2f} s\n", dive.id,
                               take.number, take.offset_s + d.takeoff_s,
                               d.dry_land ? "landing" : "entry", take.offset_s + d.entry_s);
      state_.dives.push_back(dive);
      added = true;
    }
    results_[take.number] = std::move(result);
    return added;
  }

  const Take& TakeOf(int number) const {
    for (const Take& t : state_.takes)
      if (t.number == number) return t;
    throw InternalError(fmt::format("no take {}", number));
  }

  pipeline::Session SessionNow() const {
    // The scan on the session's clock, every take in it.
    pipeline::PracticeScan all;
    Json takes = Json::array();
    for (const Take& t : state_.takes) {
      const auto it = results_.find(t.number);
      double duration = 0;
      if (it != results_.end()) {
        duration = it->second.duration_s;
        all.frames_looked_at += it->second.frames_looked_at;
        for (auto r : it->second.rejected) {
          r.start_s += t.offset_s;
          r.end_s += t.offset_s;
          all.rejected.push_back(r);
        }
      }
      all.duration_s = std::max(all.duration_s, t.offset_s + duration);
      takes.push_back({{"take", t.number},
                       {"folder", fs::relative(t.Dir(out_), out_).string()},
                       {"offset_s", t.offset_s},
                       {"duration_s", duration},
                       {"ended_because", t.closed ? t.ended_because : "still recording"}});
    }
    pipeline::Session session;
    session.source = args_.recording;
    for (size_t k = 0; k < state_.dives.size(); ++k) {
      const LiveDive& d = state_.dives[k];
      const Take& t = TakeOf(d.take);
      pipeline::FoundDive f = d.found;
      for (double* x : {&f.on_board_s, &f.takeoff_s, &f.entry_s, &f.clip_start_s, &f.clip_end_s})
        *x += t.offset_s;
      all.dives.push_back(f);
      pipeline::SessionEntry e;
      e.id = d.id;
      e.video = out_ / "clips" / (d.id + ".mp4");
      e.where = fmt::format("take {} at {:.2f} s", d.take, d.found.takeoff_s);
      e.window = pipeline::SessionEntry::RecordingWindow{t.Dir(out_).string(), f.clip_start_s,
                                                         f.clip_end_s, f.takeoff_s, f.entry_s};
      if (!divers_.empty()) e.athlete = divers_[k % divers_.size()];
      session.entries.push_back(std::move(e));
    }
    std::sort(all.rejected.begin(), all.rejected.end(),
              [](const auto& a, const auto& b) { return a.start_s < b.start_s; });
    session.practice = pipeline::PracticeScanJson(all);
    session.practice["live"] = {{"source", args_.recording}, {"takes", takes}};
    return session;
  }

  void WriteOutputs() const {
    const pipeline::Session session = SessionNow();
    WriteFileAtomically(out_ / "practice.json", session.practice.dump(2) + "\n");
    pipeline::WriteSessionJson(out_, session);
  }

  // The batch over every dive found (those analysed before are skipped).
  int Analyse() {
    if (args_.scan_only || state_.dives.empty() || analysed_ == state_.dives.size()) return 0;
    BatchArgs batch = args_.batch;
    // Live, a dive or two wait at a time: each gets the cores its share
    // (batch gives a job cores / jobs threads).
    if (batch.jobs == 0) {
      const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      batch.jobs = std::clamp(static_cast<int>(state_.dives.size() - analysed_), 1, cores);
    }
    batch.given = SessionNow();
    batch.on_other_child = [this](pid_t pid, int status) {
      if (recorder_ != nullptr && pid == recorder_->pid()) recorder_->Reaped(status);
    };
    const int rc = RunBatch(batch, self_);
    if (rc < 128) analysed_ = state_.dives.size();
    worst_ = std::max(worst_, rc);
    return rc >= 128 ? rc : worst_;
  }

  PracticeArgs& args_;
  std::string self_;
  pipeline::PipelineOptions options_;
  fs::path out_;
  std::vector<std::string> divers_;
  LiveState state_;
  std::map<int, pipeline::PracticeScan> results_;
  capture::LiveRecorder* recorder_ = nullptr;
  size_t analysed_ = 0;
  int worst_ = 0;
};

}  // namespace

int RunLivePractice(PracticeArgs& args, const std::string& self) {
  std::unique_ptr<Config> config;
  auto options =
      pipeline::LoadPipelineOptions(args.batch.config, args.batch.analysis.Overrides(), &config);
  options.practice.CheckBoardHeight();
  // A full disk or a file-size limit must be a write error with a message,
  // here and in every process started from here (an ignored signal stays
  // ignored across exec), not a signal that kills without one.
  signal(SIGXFSZ, SIG_IGN);
  LivePractice live(args, self, std::move(options));
  if (!args.serve) return live.Run();
  EnsureDirectory(fs::absolute(args.batch.out));
  return ServeWhile(fs::absolute(args.batch.out), args.server, [&] { return live.Run(); });
}

}  // namespace divelab::app
