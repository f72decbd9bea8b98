#include "pipeline/athlete_store.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/file_lock.h"
#include "core/hash.h"
#include "kinematics/flight.h"

namespace divelab::pipeline {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
constexpr const char* kFormat = "divelab athlete store 1";

double NumberOf(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return AthleteDive::kNaN;
  return j[key].get<double>();
}

}  // namespace

void HistoryOptions::Check() const {
  if (min_dives < 1 || min_dives > 100)
    throw ConfigError("must be 1..100", {.key = "history.min_dives"});
  if (!(flight_fraction_of_usual >= 0.5 && flight_fraction_of_usual <= 1.0))
    throw ConfigError("must be 0.5..1", {.key = "history.flight_fraction_of_usual"});
  if (!(hurdle_tolerance_m >= 0 && hurdle_tolerance_m <= 0.3))
    throw ConfigError("must be 0..0.3 m", {.key = "history.hurdle_tolerance_m"});
}

HistoryOptions ReadHistoryOptions(const ConfigSection& root, const fs::path& config_dir) {
  const ConfigSection h = root.Section("history");
  HistoryOptions o;
  o.use = h.GetBool("use", o.use);
  const std::string store = h.GetString("store", "");
  if (!store.empty())
    o.store = fs::path(store).is_absolute() ? fs::path(store) : config_dir / store;
  o.min_dives = h.GetInt("min_dives", o.min_dives);
  o.flight_fraction_of_usual = h.GetDouble("flight_fraction_of_usual", o.flight_fraction_of_usual);
  o.hurdle_tolerance_m = h.GetDouble("hurdle_tolerance_m", o.hurdle_tolerance_m);
  o.Check();
  return o;
}

fs::path StoreFolder(const HistoryOptions& options) {
  if (!options.store.empty()) return options.store;
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg != nullptr && *xdg != '\0')
    return fs::path(xdg) / "divelab" / "athletes";
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0')
    return fs::path(home) / ".local" / "share" / "divelab" / "athletes";
  throw ConfigError("no folder for the athlete store: neither XDG_DATA_HOME nor HOME is set",
                    {.key = "history.store"}, "set history.store or pass --athletes DIR");
}

namespace {

// The store's numbers of a dive: those of summary.json under their catalogue
// keys, and the two worked out from them.
struct StoreNumber {
  double AthleteDive::*field;
  std::string_view key;
};
const std::vector<StoreNumber>& StoreNumbers() {
  static const std::vector<StoreNumber> n = {
      {&AthleteDive::flight_rise_m, Metric("flight_rise_m").key},
      {&AthleteDive::apex_height_m, MetricOf(&DiveSummary::apex_height_m).key},
      {&AthleteDive::takeoff_vy_m_per_s, MetricOf(&DiveSummary::takeoff_vy_m_per_s).key},
      {&AthleteDive::touchdown_vy_m_per_s, MetricOf(&DiveSummary::touchdown_vy_m_per_s).key},
      {&AthleteDive::hurdle_drop_m, "hurdle_drop_m"},
      {&AthleteDive::contact_time_s, MetricOf(&DiveSummary::contact_time_s).key},
      {&AthleteDive::entry_distance_m, MetricOf(&DiveSummary::entry_distance_m).key}};
  return n;
}

double ValueOf(const std::optional<Measured>& m) { return m ? m->value : AthleteDive::kNaN; }

}  // namespace

Json AthleteDive::ToJson() const {
  Json j{{"video_sha256", video_sha256},
         {"video", video},
         {"analysis", analysis},
         {"session", session},
         {"athlete", athlete},
         {"dive_code", dive_code},
         {"board", board},
         {"date", date}};
  for (const auto& n : StoreNumbers()) j[std::string(n.key)] = JsonNumber(this->*n.field);
  return j;
}

AthleteDive AthleteDive::FromJson(const nlohmann::json& j, const std::string& where) {
  try {
    AthleteDive d;
    d.video_sha256 = j.at("video_sha256").get<std::string>();
    d.video = j.at("video").get<std::string>();
    d.analysis = j.at("analysis").get<std::string>();
    d.session = j.at("session").get<std::string>();
    d.athlete = j.at("athlete").get<std::string>();
    d.dive_code = j.at("dive_code").get<std::string>();
    d.board = j.at("board").get<std::string>();
    d.date = j.at("date").get<std::string>();
    for (const auto& n : StoreNumbers()) d.*n.field = NumberOf(j, std::string(n.key).c_str());
    if (d.video_sha256.size() != 64) throw Error("video_sha256 is not a SHA-256", {});
    return d;
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("{}: {}", where, e.what()), {});
  }
}

std::string BoardKey(const std::string& board_file, double height_above_water_m) {
  std::string key = fs::path(board_file).stem().string();
  if (std::isfinite(height_above_water_m) && height_above_water_m > 0)
    key += fmt::format(" {:g} m", height_above_water_m);
  return key;
}

AthleteDive DiveFromSummary(const DiveSummary& s, const fs::path& analysis_dir,
                            const std::string& session) {
  AthleteDive d;
  d.video_sha256 = s.video_sha256;
  d.video = s.video;
  d.analysis = fs::absolute(analysis_dir).lexically_normal().string();
  d.session = session;
  d.athlete = s.athlete.value_or("");
  d.date = s.date.value_or("");
  if (s.dive && s.dive->code) d.dive_code = *s.dive->code;
  d.board = s.board_key;
  d.apex_height_m = ValueOf(s.apex_height_m);
  d.flight_rise_m = ValueOf(Metric("flight_rise_m").Of(s));
  d.takeoff_vy_m_per_s = ValueOf(s.takeoff_vy_m_per_s);
  d.touchdown_vy_m_per_s = ValueOf(s.touchdown_vy_m_per_s);
  d.hurdle_drop_m =
      d.touchdown_vy_m_per_s * d.touchdown_vy_m_per_s / (2 * kinematics::kGravity_m_per_s2);
  d.contact_time_s = ValueOf(s.contact_time_s);
  d.entry_distance_m = ValueOf(s.entry_distance_m);
  return d;
}

fs::path AthleteStore::FileOf(const std::string& athlete) const {
  // A readable name and a hash of the exact one: "Anna B." and "anna b" are two
  // athletes, and any name is a safe file name.
  std::string slug;
  for (unsigned char c : athlete) {
    if (std::isalnum(c) != 0) {
      slug += static_cast<char>(std::tolower(c));
    } else if (!slug.empty() && slug.back() != '-') {
      slug += '-';
    }
    if (slug.size() >= 40) break;
  }
  while (!slug.empty() && slug.back() == '-') slug.pop_back();
  if (slug.empty()) slug = "athlete";
  return folder_ / (slug + "-" + Sha256OfText(athlete).substr(0, 10) + ".json");
}

std::vector<AthleteDive> AthleteStore::Dives(const std::string& athlete) const {
  const fs::path file = FileOf(athlete);
  std::error_code ec;
  if (!fs::exists(file, ec)) return {};
  const std::string hint =
      "mend or move the file away (divelab never resets a store file: it holds the athlete's "
      "history); each entry is one analysed dive";
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof())
    throw Error("cannot read the athlete store file", {.file = file.string()}, hint);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(
        fmt::format("the athlete store file is not valid JSON (byte {}): {}", e.byte, e.what()),
        {.file = file.string()}, hint);
  }
  if (!j.is_object() || j.value("format", "") != kFormat || !j.contains("dives") ||
      !j["dives"].is_array() || j.value("athlete", "") != athlete) {
    throw Error(fmt::format("not an athlete store file of {} (expected format \"{}\", the "
                            "athlete's name and a list of dives)",
                            athlete, kFormat),
                {.file = file.string()}, hint);
  }
  std::vector<AthleteDive> dives;
  for (size_t i = 0; i < j["dives"].size(); ++i) {
    try {
      dives.push_back(AthleteDive::FromJson(j["dives"][i], fmt::format("dives[{}]", i)));
    } catch (const Error& e) {
      throw Error(e.what(), {.file = file.string()}, hint);
    }
  }
  return dives;
}

void AthleteStore::Record(const std::vector<AthleteDive>& dives) const {
  std::map<std::string, std::vector<const AthleteDive*>> by_athlete;
  for (const auto& d : dives) {
    if (!d.athlete.empty() && d.video_sha256.size() == 64) by_athlete[d.athlete].push_back(&d);
  }
  if (by_athlete.empty()) return;
  EnsureDirectory(folder_);
  // One read-modify-write at a time.
  const FileLock lock(folder_ / ".lock", true);
  for (const auto& [athlete, added] : by_athlete) {
    std::vector<AthleteDive> all = Dives(athlete);
    for (const AthleteDive* d : added) {
      std::erase_if(all, [&](const AthleteDive& e) { return e.video_sha256 == d->video_sha256; });
      all.push_back(*d);
    }
    // A fixed order (the day, then the video) makes the file the same
    // whatever order the dives were analysed in.
    std::sort(all.begin(), all.end(), [](const AthleteDive& a, const AthleteDive& b) {
      return std::tie(a.date, a.video_sha256) < std::tie(b.date, b.video_sha256);
    });
    Json j{{"format", kFormat}, {"athlete", athlete}, {"dives", Json::array()}};
    for (const auto& d : all) j["dives"].push_back(d.ToJson());
    WriteFileAtomically(FileOf(athlete), j.dump(2) + "\n");
  }
}

advise::DiverHistory AthleteStore::HistoryFor(const AthleteDive& dive,
                                              const HistoryOptions& options) const {
  advise::DiverHistory h;
  h.athlete = dive.athlete;
  h.dive_code = dive.dive_code;
  h.board = dive.board;
  h.min_dives = options.min_dives;
  h.flight_fraction_of_usual = options.flight_fraction_of_usual;
  h.hurdle_tolerance_m = options.hurdle_tolerance_m;
  for (const auto& d : Dives(dive.athlete)) {
    if (d.video_sha256 == dive.video_sha256) continue;
    if (!dive.session.empty() && d.session == dive.session) continue;
    if (d.dive_code != dive.dive_code || d.board != dive.board) continue;
    if (!dive.date.empty() && !d.date.empty() && d.date > dive.date) continue;
    h.flight_rise_m.push_back(d.flight_rise_m);
    h.hurdle_drop_m.push_back(d.hurdle_drop_m);
  }
  return h;
}

}  // namespace divelab::pipeline
