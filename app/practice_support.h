// What `divelab practice` shares between a recording on disk and a live
// source: its arguments, the clips it cuts and the server it runs beside.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/batch.h"
#include "app/session_server.h"

namespace divelab::app {

struct PracticeArgs {
  BatchArgs batch;
  /// A recording (a file), or with `live` a camera or a stream.
  std::string recording;
  bool live = false;
  bool scan_only = false;
  /// The divers in the order they take turns (--divers "Ann,Ben"): dive k
  /// is the (k mod n)-th's.
  std::string divers;
  /// Serve the session folder while the dives are analysed (--serve).
  bool serve = false;
  SessionServerOptions server;
};

/// --divers "Ann, Ben" as names; an empty name is a ConfigError.
std::vector<std::string> SplitDiverNames(const std::string& list);

/// What a clip is cut from: an FFmpeg input (a file, or "concat:a.ts|b.ts"
/// of segments named relative to `working_dir`) and what identifies its
/// content (a clip cut before from the same identity and window is kept).
struct ClipInput {
  std::string input;
  std::filesystem::path working_dir;
  nlohmann::ordered_json identity;
  /// Seek by decoding from the input's start (segments: no index to seek
  /// by) rather than by the container's index.
  bool decode_to_start = false;
};

/// Cuts [start_s, end_s] of the input (its own clock, from its first frame)
/// into dir/id.mp4, re-encoded so that it starts on the frame asked for (a
/// stream copy could start only at a key frame), nearly losslessly (CRF
/// 12: the analysis must read what the recording shows). Written to a
/// temporary file and renamed; a failure is a ResourceError.
std::filesystem::path CutClip(const ClipInput& from, double start_s, double end_s,
                              const std::filesystem::path& dir, const std::string& id);

/// Serves `dir` while `work` runs, then, unless `work` was stopped by a
/// signal (its result 128 + signal), until SIGINT or SIGTERM.
int ServeWhile(const std::filesystem::path& dir, const SessionServerOptions& options,
               const std::function<int()>& work);

/// `divelab practice SOURCE --live`: records the source and analyses each
/// dive as soon as its diver is in the water.
int RunLivePractice(PracticeArgs& args, const std::string& self);

}  // namespace divelab::app
