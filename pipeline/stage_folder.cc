#include "pipeline/stage_folder.h"

#include <fcntl.h>  // AT_FDCWD
#include <fmt/format.h>
#include <signal.h>
#include <stdio.h>  // renameat2
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/hash.h"

namespace divelab::pipeline {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

std::atomic<int> counter{0};

}  // namespace

const char* DivelabVersion() { return "0.2.0"; }

StageWriter::StageWriter(const fs::path& folder, Stage stage) : stage_(stage) {
  if (folder.empty())
    throw ConfigError("the output folder's name is empty", {.key = "--out"},
                      "give --out a folder's name");
  final_ = fs::absolute(folder).lexically_normal();
  if (!final_.has_filename()) final_ = final_.parent_path();  // a trailing '/'
  if (final_ == fs::absolute(fs::current_path()).lexically_normal() || !final_.has_parent_path() ||
      final_ == final_.root_path()) {
    throw ConfigError("the output must be a folder of its own, not the current folder or the root",
                      {.file = folder.string(), .key = "--out"}, "give --out a new folder's name");
  }
  EnsureDirectory(final_.parent_path());
  RemoveAbandonedTemporaries();
  temporary_ = final_.parent_path() / fmt::format(".{}.tmp-{}-{}", final_.filename().string(),
                                                  static_cast<long>(::getpid()), counter++);
  std::error_code ec;
  fs::remove_all(temporary_, ec);
  fs::create_directory(temporary_, ec);
  if (ec) {
    throw ResourceError("cannot create a folder: " + ec.message(), {.file = temporary_.string()},
                        "choose a writable --out folder");
  }
}

void StageWriter::RemoveAbandonedTemporaries() const {
  // A run killed while writing (SIGKILL, power loss) leaves its temporary
  // sibling behind; it is never taken as a result, and the next run into the
  // same folder removes it once its process is gone.
  const std::string prefix = fmt::format(".{}.tmp-", final_.filename().string());
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(final_.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (!name.starts_with(prefix)) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove_all(e.path(), ignored);
    }
  }
}

StageWriter::~StageWriter() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temporary_, ec);
}

void StageWriter::Commit(const std::map<std::string, std::string>& inputs) {
  Json files = Json::object();
  std::vector<fs::path> entries;
  for (const auto& e : fs::recursive_directory_iterator(temporary_)) {
    if (e.is_regular_file()) entries.push_back(e.path());
  }
  std::sort(entries.begin(), entries.end());
  for (const auto& p : entries) {
    files[fs::relative(p, temporary_).generic_string()] = Sha256OfFile(p);
  }
  Json in = Json::object();
  for (const auto& [k, v] : inputs) in[k] = v;
  const Json manifest{{"stage", StageName(stage_)},
                      {"format_version", kManifestFormatVersion},
                      {"divelab_version", DivelabVersion()},
                      {"inputs", in},
                      {"files", files}};
  WriteFileAtomically(temporary_ / "manifest.json", manifest.dump(2) + "\n");
  // One step: a new folder appears whole, or an earlier one is exchanged for
  // it (Linux renameat2 RENAME_EXCHANGE), so a reader never sees a mix.
  std::error_code ec;
  if (fs::exists(final_, ec) && !fs::is_directory(final_, ec)) {
    throw ResourceError("a file is in the way of the output folder", {.file = final_.string()},
                        "remove it or choose another --out");
  }
  if (!fs::exists(final_, ec)) {
    fs::rename(temporary_, final_, ec);
    if (ec) {
      throw ResourceError("cannot move the finished folder into place: " + ec.message(),
                          {.file = final_.string()});
    }
  } else {
    if (::renameat2(AT_FDCWD, temporary_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) != 0) {
      throw ResourceError(std::string("cannot replace the earlier folder: ") + std::strerror(errno),
                          {.file = final_.string()});
    }
    fs::remove_all(temporary_, ec);  // now the earlier run's folder
  }
  committed_ = true;
}

Manifest ReadManifest(const fs::path& folder, Stage stage) {
  const fs::path path = folder / "manifest.json";
  const std::string hint = fmt::format(
      "run the analysis from an earlier stage (--from {}), or "
      "without --from",
      StageName(stage));
  std::ifstream in(path);
  if (!in) {
    throw Error(fmt::format("the {} stage's folder is missing or unfinished (no manifest.json)",
                            StageName(stage)),
                {.file = folder.string()}, hint);
  }
  Json j;
  try {
    j = Json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("manifest.json is not valid JSON: ") + e.what(),
                {.file = path.string()}, hint);
  }
  Manifest m;
  try {
    m.stage = j.at("stage").get<std::string>();
    m.format_version = j.at("format_version").get<int>();
    m.divelab_version = j.at("divelab_version").get<std::string>();
    for (const auto& [k, v] : j.at("inputs").items()) m.inputs[k] = v.get<std::string>();
    for (const auto& [k, v] : j.at("files").items()) m.files[k] = v.get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("manifest.json lacks a field: ") + e.what(), {.file = path.string()},
                hint);
  }
  if (m.stage != StageName(stage)) {
    throw Error(fmt::format("manifest.json is for stage {}, not {}", m.stage, StageName(stage)),
                {.file = path.string()}, hint);
  }
  if (m.format_version != kManifestFormatVersion) {
    throw Error(fmt::format("made by a divelab with format version {}; this one reads {}",
                            m.format_version, kManifestFormatVersion),
                {.file = path.string()}, hint);
  }
  for (const auto& [file, sha] : m.files) {
    const fs::path p = folder / file;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      throw Error(fmt::format("{} is listed in the manifest but missing", file),
                  {.file = folder.string()}, hint);
    }
    if (Sha256OfFile(p) != sha) {
      throw Error(fmt::format("{} was changed after the stage wrote it (its SHA-256 differs from "
                              "the manifest's)",
                              file),
                  {.file = p.string()}, hint);
    }
  }
  return m;
}

}  // namespace divelab::pipeline
