#include "pipeline/batch.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/dive_code.h"
#include "core/error.h"
#include "core/hash.h"
#include "core/input_file.h"

namespace divelab::pipeline {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
constexpr const char* kRecordFormat = "divelab batch record 1";

const std::set<std::string>& VideoExtensions() {
  static const std::set<std::string> e = {".mp4", ".mov", ".avi", ".mkv", ".m4v", ".mts", ".webm"};
  return e;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// A JSON string is a YAML scalar that keeps its text (a date stays a string,
// "105B" is never a number, a colon is no map).
std::string Quoted(const std::string& text) { return nlohmann::json(text).dump(); }

const std::vector<std::string>& KnownColumns() {
  static const std::vector<std::string> c = {
      "video", "athlete", "dive", "board", "fulcrum", "board_height_m", "date", "notes", "config"};
  return c;
}

// Fills one entry from named cells; `cell` returns "" for an absent column.
template <typename Cell>
SessionEntry MakeEntry(const fs::path& base, const std::string& where, Cell cell) {
  SessionEntry e;
  e.where = where;
  const std::string hint =
      "each entry needs `video` (a path, relative to the manifest's folder); see README, "
      "\"divelab batch\"";
  const std::string video = cell("video");
  if (video.empty()) throw Error("an entry without a video", {.file = where}, hint);
  e.video = fs::path(video).is_absolute() ? fs::path(video) : base / video;
  e.video = e.video.lexically_normal();
  e.athlete = cell("athlete");
  e.dive_code = cell("dive");
  if (!e.dive_code.empty()) e.dive_code = ParseDiveCode(e.dive_code, where + ", dive").code;
  const std::string board = cell("board");
  if (!board.empty()) {
    const std::string ext = Lower(fs::path(board).extension().string());
    if (ext == ".yaml" || ext == ".yml") {
      e.board_file = (fs::path(board).is_absolute() ? fs::path(board) : base / board).string();
    } else if (board.find_first_of("/\\") == std::string::npos) {
      e.board_file = "configs/boards/" + board + ".yaml";
    } else {
      throw Error(fmt::format("board '{}' is neither a board name nor a .yaml file", board),
                  {.file = where}, "give a name from configs/boards/ or a board file");
    }
  }
  e.fulcrum = cell("fulcrum");
  const std::string height = cell("board_height_m");
  if (!height.empty()) {
    char* end = nullptr;
    const double h = std::strtod(height.c_str(), &end);
    if (end == height.c_str() || *end != '\0' || !(h >= 0 && h <= 20)) {
      throw Error(fmt::format("board_height_m '{}' is not a height in metres (0..20)", height),
                  {.file = where}, "1 and 3 are the springboard heights");
    }
    e.board_height_m = h;
  }
  e.date = cell("date");
  if (!e.date.empty()) {
    const bool iso = e.date.size() == 10 && e.date[4] == '-' && e.date[7] == '-' &&
                     std::all_of(e.date.begin(), e.date.end(), [](char c) {
                       return std::isdigit(static_cast<unsigned char>(c)) || c == '-';
                     });
    if (!iso)
      throw Error(fmt::format("date '{}' is not YYYY-MM-DD", e.date), {.file = where},
                  "write dates as 2026-12-16");
  }
  e.notes = cell("notes");
  const std::string config = cell("config");
  if (!config.empty())
    e.config = (fs::path(config).is_absolute() ? fs::path(config) : base / config)
                   .lexically_normal()
                   .string();
  return e;
}

// The analysis folders' names: the stem, made safe and unique.
void AssignIds(std::vector<SessionEntry>& entries) {
  std::map<std::string, int> used;
  for (auto& e : entries) {
    std::string stem;
    for (unsigned char c : e.video.stem().string())
      stem += std::isalnum(c) != 0 || c == '-' || c == '_' || c == '.' ? static_cast<char>(c) : '_';
    if (stem.empty() || stem == "." || stem == "..") stem = "video";
    const int n = ++used[stem];
    e.id = n == 1 ? stem : fmt::format("{}-{}", stem, n);
  }
  // A name taken twice means a "-2" could also clash with a real stem: check.
  std::set<std::string> ids;
  for (const auto& e : entries) {
    if (!ids.insert(e.id).second) {
      throw Error(fmt::format("two videos would share the analysis folder '{}'", e.id),
                  {.file = e.where}, "rename one of the videos");
    }
  }
}

Session ReadFolder(const fs::path& dir) {
  Session s;
  s.source = dir;
  std::vector<fs::path> videos;
  for (const auto& f : fs::directory_iterator(dir)) {
    if (f.is_regular_file() && VideoExtensions().contains(Lower(f.path().extension().string())))
      videos.push_back(f.path());
  }
  std::sort(videos.begin(), videos.end());
  for (const auto& v : videos) {
    s.entries.push_back(MakeEntry(dir, v.string(), [&](const std::string& k) {
      return k == "video" ? fs::absolute(v).string() : std::string();
    }));
  }
  return s;
}

Session ReadCsvManifest(const fs::path& file) {
  const CsvTable t = ReadCsv(file);
  for (const auto& h : t.header) {
    if (std::find(KnownColumns().begin(), KnownColumns().end(), h) == KnownColumns().end()) {
      throw Error(fmt::format("unknown column '{}'", h),
                  {.file = file.string(), .line = t.header_line},
                  fmt::format("the columns are: {}", fmt::join(KnownColumns(), ", ")));
    }
  }
  if (!t.Column("video"))
    throw Error("no `video` column", {.file = file.string(), .line = t.header_line},
                fmt::format("the columns are: {}", fmt::join(KnownColumns(), ", ")));
  Session s;
  s.source = file;
  const fs::path base = fs::absolute(file).parent_path();
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const std::string where = fmt::format("{} line {}", file.string(), t.line_numbers[r]);
    s.entries.push_back(MakeEntry(base, where, [&](const std::string& k) {
      const auto c = t.Column(k);
      return c ? t.rows[r][*c] : std::string();
    }));
  }
  return s;
}

Session ReadYamlManifest(const fs::path& file) {
  const YAML::Node root = LoadYaml(
      file, "session manifest", "give a YAML list of entries with `video:` (README, divelab batch)",
      YamlRules{}, ErrorKind::kInput);
  YAML::Node list = root;
  if (root.IsMap()) {
    for (auto it = root.begin(); it != root.end(); ++it) {
      if (it->first.as<std::string>() != "videos")
        throw Error(fmt::format("unknown key '{}'", it->first.as<std::string>()),
                    {.file = file.string(), .line = it->first.Mark().line + 1},
                    "a manifest is a list of entries, or a map with `videos:`");
    }
    list = root["videos"];
  }
  if (!list.IsSequence())
    throw Error("a manifest is a list of entries", {.file = file.string()},
                "write `- video: dive1.mp4` items (README, divelab batch)");
  Session s;
  s.source = file;
  const fs::path base = fs::absolute(file).parent_path();
  for (const auto& item : list) {
    const std::string where = fmt::format("{} line {}", file.string(), item.Mark().line + 1);
    if (item.IsScalar()) {
      s.entries.push_back(MakeEntry(base, where, [&](const std::string& k) {
        return k == "video" ? item.Scalar() : std::string();
      }));
      continue;
    }
    if (!item.IsMap())
      throw Error("an entry must be a video path or a map", {.file = where},
                  "`- video: dive1.mp4`");
    for (auto it = item.begin(); it != item.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (std::find(KnownColumns().begin(), KnownColumns().end(), k) == KnownColumns().end())
        throw Error(fmt::format("unknown key '{}'", k),
                    {.file = file.string(), .line = it->first.Mark().line + 1},
                    fmt::format("the keys are: {}", fmt::join(KnownColumns(), ", ")));
      if (!it->second.IsScalar())
        throw Error(fmt::format("`{}` must be a single value", k),
                    {.file = file.string(), .line = it->second.Mark().line + 1}, "");
    }
    s.entries.push_back(MakeEntry(base, where, [&](const std::string& k) {
      return item[k] && item[k].IsScalar() ? item[k].Scalar() : std::string();
    }));
  }
  return s;
}

}  // namespace

std::vector<ConfigOverride> SessionEntry::Overrides() const {
  std::vector<ConfigOverride> o;
  auto set = [&](const char* key, const std::string& value) { o.push_back({key, value, where}); };
  if (!athlete.empty()) set("athlete.name", Quoted(athlete));
  if (!dive_code.empty()) set("dive.code", Quoted(dive_code));
  if (!date.empty()) set("dive.date", Quoted(date));
  if (!board_file.empty()) set("board.file", Quoted(board_file));
  if (!fulcrum.empty()) {
    // Metres from the free end, or a named setting of the board file.
    char* end = nullptr;
    std::strtod(fulcrum.c_str(), &end);
    set("board.fulcrum", end != fulcrum.c_str() && *end == '\0' ? fulcrum : Quoted(fulcrum));
  }
  if (board_height_m) set("board.height_above_water_m", fmt::format("{}", *board_height_m));
  return o;
}

Json SessionEntry::ToJson() const {
  Json j{{"video", video.string()},
         {"id", id},
         {"athlete", athlete},
         {"dive", dive_code},
         {"board", board_file},
         {"fulcrum", fulcrum},
         {"board_height_m", board_height_m ? Json(*board_height_m) : Json(nullptr)},
         {"date", date},
         {"notes", notes},
         {"config", config}};
  if (window) {
    j["recording"] = {{"file", window->recording},
                      {"clip_start_s", window->clip_start_s},
                      {"clip_end_s", window->clip_end_s},
                      {"takeoff_s", window->takeoff_s},
                      {"entry_s", window->entry_s}};
  }
  return j;
}

SessionEntry SessionEntry::FromJson(const nlohmann::json& e) {
  SessionEntry x;
  x.video = e.at("video").get<std::string>();
  x.id = e.at("id").get<std::string>();
  x.athlete = e.value("athlete", "");
  x.dive_code = e.value("dive", "");
  x.board_file = e.value("board", "");
  x.fulcrum = e.value("fulcrum", "");
  if (e.contains("board_height_m") && !e["board_height_m"].is_null())
    x.board_height_m = e["board_height_m"].get<double>();
  x.date = e.value("date", "");
  x.notes = e.value("notes", "");
  x.config = e.value("config", "");
  if (e.contains("recording") && e["recording"].is_object()) {
    const auto& r = e["recording"];
    x.window = RecordingWindow{r.at("file").get<std::string>(), r.at("clip_start_s").get<double>(),
                               r.at("clip_end_s").get<double>(), r.at("takeoff_s").get<double>(),
                               r.at("entry_s").get<double>()};
  }
  return x;
}

void WriteSessionJson(const fs::path& batch_dir, const Session& session) {
  Json s{{"format", "divelab session 1"},
         {"source", fs::absolute(session.source).lexically_normal().string()},
         {"entries", Json::array()}};
  for (const auto& e : session.entries) s["entries"].push_back(e.ToJson());
  if (!session.practice.is_null()) s["practice"] = session.practice;
  WriteFileAtomically(batch_dir / "session.json", s.dump(2) + "\n");
}

Session ReadSessionJson(const fs::path& batch_dir) {
  const fs::path file = batch_dir / "session.json";
  std::ifstream in(file);
  if (!in)
    throw Error("not a batch folder (no session.json)", {.file = file.string()},
                "give the --out folder of `divelab batch`");
  const std::string rewrite =
      "run `divelab batch` again with the same --out: it rewrites session.json and keeps the "
      "dives already analysed";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("session.json is damaged ({})", e.what()), {.file = file.string()},
                rewrite);
  }
  try {
    Session s;
    s.source = j.value("source", "");
    if (!j.contains("entries") || !j["entries"].is_array())
      throw Error("session.json has no list of entries", {.file = file.string()}, rewrite);
    for (const auto& e : j["entries"]) s.entries.push_back(SessionEntry::FromJson(e));
    if (j.contains("practice")) s.practice = Json::parse(j["practice"].dump());
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("session.json: {}", e.what()), {.file = file.string()}, rewrite);
  }
}

Session ReadSession(const fs::path& session) {
  std::error_code ec;
  if (fs::is_directory(session, ec)) {
    Session s = ReadFolder(session);
    if (s.entries.empty())
      throw Error("no videos in the folder", {.file = session.string()},
                  "give a folder of .mp4/.mov/.avi/.mkv files or a manifest (YAML or CSV)");
    AssignIds(s.entries);
    return s;
  }
  RequireInputFile(session, "session manifest", "give a folder of videos or a manifest");
  const std::string ext = Lower(session.extension().string());
  Session s;
  if (ext == ".csv") {
    s = ReadCsvManifest(session);
  } else if (ext == ".yaml" || ext == ".yml") {
    s = ReadYamlManifest(session);
  } else {
    throw Error("a session is a folder of videos or a manifest ending in .yaml, .yml or .csv",
                {.file = session.string()}, "see README, \"divelab batch\"");
  }
  if (s.entries.empty())
    throw Error("the manifest lists no videos", {.file = session.string()}, "add entries");
  AssignIds(s.entries);
  return s;
}

std::vector<size_t> ShardEntries(size_t entries, int index, int count) {
  std::vector<size_t> out;
  for (size_t i = 0; i < entries; ++i)
    if (static_cast<int>(i % static_cast<size_t>(count)) == index) out.push_back(i);
  return out;
}

std::pair<int, int> ParseShard(const std::string& text) {
  auto number = [](const std::string& s, const std::string& what) {
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || v < 0 || v > 1000000)
      throw ConfigError(fmt::format("{} '{}' is not a whole number", what, s), {.key = "--shard"},
                        "give --shard I/N with 0 <= I < N");
    return static_cast<int>(v);
  };
  int index = 0, count = 1;
  if (!text.empty()) {
    const auto slash = text.find('/');
    if (slash == std::string::npos)
      throw ConfigError(fmt::format("'{}' is not I/N", text), {.key = "--shard"},
                        "give --shard I/N with 0 <= I < N, e.g. 0/4");
    index = number(text.substr(0, slash), "the shard");
    count = number(text.substr(slash + 1), "the shard count");
  } else if (const char* id = std::getenv("SLURM_ARRAY_TASK_ID")) {
    const char* n = std::getenv("SLURM_ARRAY_TASK_COUNT");
    const char* min = std::getenv("SLURM_ARRAY_TASK_MIN");
    if (n == nullptr)
      throw ConfigError("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not",
                        {.key = "--shard"}, "give --shard I/N");
    index = number(id, "SLURM_ARRAY_TASK_ID") -
            (min != nullptr ? number(min, "SLURM_ARRAY_TASK_MIN") : 0);
    count = number(n, "SLURM_ARRAY_TASK_COUNT");
  }
  if (count < 1 || index < 0 || index >= count)
    throw ConfigError(fmt::format("shard {} of {} does not exist", index, count),
                      {.key = "--shard"}, "shards are numbered 0 .. N-1");
  return {index, count};
}

Json BatchRecord::ToJson() const {
  return Json{{"format", kRecordFormat},
              {"status", status},
              {"entry", entry},
              {"video_sha256", video_sha256},
              {"config_sha256", config_sha256},
              {"exit_code", exit_code},
              {"error_kind", error_kind},
              {"message", message},
              {"stage", stage},
              {"seconds", seconds}};
}

std::optional<BatchRecord> ReadBatchRecord(const fs::path& analysis_dir) {
  const fs::path file = analysis_dir / "batch.json";
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.value("format", "") != kRecordFormat) return std::nullopt;
    BatchRecord r;
    r.status = j.at("status").get<std::string>();
    r.entry = j.at("entry");
    r.video_sha256 = j.at("video_sha256").get<std::string>();
    r.config_sha256 = j.at("config_sha256").get<std::string>();
    r.exit_code = j.at("exit_code").get<int>();
    r.error_kind = j.at("error_kind").get<std::string>();
    r.message = j.at("message").get<std::string>();
    r.stage = j.at("stage").get<std::string>();
    r.seconds = j.at("seconds").get<double>();
    return r;
  } catch (const nlohmann::json::exception&) {
    // Not a record this version wrote whole: the video is analysed again.
    return std::nullopt;
  }
}

void WriteBatchRecord(const fs::path& analysis_dir, const BatchRecord& record) {
  WriteFileAtomically(analysis_dir / "batch.json", record.ToJson().dump(2) + "\n");
}

EntryPlan PlanEntry(const SessionEntry& entry, const fs::path& analysis_dir,
                    const std::string& video_sha256, const std::string& config_sha256,
                    bool retry_failed, bool force) {
  if (force) return EntryPlan::kRun;
  const auto r = ReadBatchRecord(analysis_dir);
  // Compared as plain JSON: key order is not part of the entry.
  if (!r || nlohmann::json(r->entry) != nlohmann::json(entry.ToJson()) ||
      r->video_sha256 != video_sha256 || r->config_sha256 != config_sha256)
    return EntryPlan::kRun;
  if (r->status == "done")
    return fs::exists(analysis_dir / "summary.json") ? EntryPlan::kSkipDone : EntryPlan::kRun;
  return retry_failed ? EntryPlan::kRun : EntryPlan::kSkipFailed;
}

std::string BatchConfigSha256(const fs::path& config_file, const std::string& settings) {
  std::string text = "settings: " + settings + "\n";
  if (!config_file.empty())
    text += ReadInputFile(config_file, "config file", "give an existing YAML file with --config");
  return Sha256OfText(text);
}

}  // namespace divelab::pipeline
