// LoadReportData: an analysis folder -> the one JSON document the page draws
// from (and report_data.json, for a notebook). It only reads; every figure is
// taken from the stage files, never recomputed here.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include <fmt/format.h>

#include "advise/knowledge_base.h"
#include "core/csv.h"
#include "core/data_path.h"
#include "core/error.h"
#include "core/input_file.h"
#include "pipeline/analyze.h"
#include "report/report.h"
#include "report/report_internal.h"

namespace divelab::report {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

constexpr const char* kHint = "re-run `divelab analyze` into this folder";

Json ReadJsonFile(const fs::path& path) {
  return Json::parse(LoadJson(path, "analysis file", kHint).dump());
}

bool HasColumn(const CsvTable& t, const std::string& name) { return t.Column(name).has_value(); }

struct Series {
  std::string label, unit;
  std::vector<double> x;
  std::vector<std::optional<double>> y;
  int scale = 0;  // 0: left axis, 1: right axis
};

Series FromColumns(const CsvTable& t, const std::string& x_col, const std::string& y_col,
                   std::string label, std::string unit, int scale = 0, double x_offset = 0,
                   const std::string& only_phase = "") {
  Series s{std::move(label), std::move(unit), {}, {}, scale};
  const auto xc = t.Column(x_col), yc = t.Column(y_col), pc = t.Column("phase");
  if (!xc || !yc) return s;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    if (!only_phase.empty() && (!pc || t.rows[r][*pc] != only_phase)) continue;
    const auto x = ParseCsvNumber(t, r, *xc);
    if (!x) continue;
    s.x.push_back(*x + x_offset);
    s.y.push_back(ParseCsvNumber(t, r, *yc));
  }
  return s;
}

// One chart: the series on one x axis (the union of their times; a series
// without a sample at a time has null there, which the chart bridges).
Json Chart(const std::string& id, const std::string& title, const std::vector<Series>& series,
           const std::vector<std::string>& axis_labels) {
  std::vector<double> xs;
  for (const auto& s : series) xs.insert(xs.end(), s.x.begin(), s.x.end());
  std::sort(xs.begin(), xs.end());
  // Times within a microsecond are one sample (CSV rounding of one clock).
  std::vector<double> x;
  for (double v : xs)
    if (x.empty() || v - x.back() > 1e-6) x.push_back(v);
  Json j;
  j["id"] = id;
  j["title"] = title;
  j["axes"] = axis_labels;
  for (double& v : x) v = std::stod(fmt::format("{:.9g}", v));
  j["x"] = x;
  Json out = Json::array();
  for (const auto& s : series) {
    if (s.x.empty()) continue;
    Json values = Json::array();
    size_t k = 0;
    for (double t : x) {
      while (k < s.x.size() && s.x[k] < t - 1e-6) ++k;
      // Six significant digits: beyond any measurement's precision, and half
      // the page of the full seventeen.
      if (k < s.x.size() && std::abs(s.x[k] - t) <= 1e-6 && s.y[k])
        values.push_back(std::stod(fmt::format("{:.6g}", *s.y[k])));
      else
        values.push_back(nullptr);
    }
    out.push_back({{"label", s.label}, {"unit", s.unit}, {"scale", s.scale}, {"values", values}});
  }
  j["series"] = out;
  // A chart without one sample (an analysis without those columns) is not drawn.
  bool any = false;
  for (const auto& series : out)
    for (const auto& v : series["values"]) any = any || !v.is_null();
  return any ? j : Json(nullptr);
}

// Runs of one phase name in the kinematics table: the shaded bands.
Json Phases(const CsvTable& k) {
  Json out = Json::array();
  const auto pc = k.Column("phase"), tc = k.Column("time_s");
  if (!pc || !tc) return out;
  std::string current;
  double start = 0, last = 0;
  for (size_t r = 0; r < k.rows.size(); ++r) {
    const auto t = ParseCsvNumber(k, r, *tc);
    if (!t) continue;
    const std::string& name = k.rows[r][*pc];
    if (name != current) {
      if (!current.empty()) out.push_back({{"name", current}, {"start_s", start}, {"end_s", *t}});
      current = name;
      start = *t;
    }
    last = *t;
  }
  if (!current.empty()) out.push_back({{"name", current}, {"start_s", start}, {"end_s", last}});
  return out;
}

const std::vector<std::pair<std::string, std::string>> kSegments = {
    {"arms", "arms"},
    {"head_and_torso", "head and torso"},
    {"upper_legs", "upper legs"},
    {"lower_legs", "lower legs"},
    {"feet", "feet"}};

const std::vector<std::pair<std::string, std::string>> kPatterns = {
    {"arm_swing", "arm swing"}, {"hip", "hip"}, {"knee", "knee"}, {"ankle", "ankle"}};

Json Charts(const fs::path& dir, const std::optional<CsvTable>& kinematics,
            const DiveSummary& summary, const Json& optimisation) {
  Json charts = Json::array();
  auto add = [&charts](Json chart) {
    if (!chart.is_null()) charts.push_back(std::move(chart));
  };
  if (!kinematics) return charts;
  const CsvTable& k = *kinematics;
  std::optional<CsvTable> sim;
  if (fs::exists(dir / "simulation" / "simulation.csv"))
    sim = ReadCsv(dir / "simulation" / "simulation.csv");
  std::optional<CsvTable> mp;
  if (fs::exists(dir / "kinematics" / "movement_patterns.csv"))
    mp = ReadCsv(dir / "kinematics" / "movement_patterns.csv");

  add(Chart("cg", "Centre of mass: height and vertical velocity",
            {FromColumns(k, "time_s", "cg_y_m", "CG height", "m", 0),
             FromColumns(k, "time_s", "cg_vy_m_per_s", "CG vertical velocity", "m/s", 1)},
            {"height (m)", "velocity (m/s)"}));
  const std::vector<std::tuple<std::string, std::string, std::string, std::string>> kinds = {
      {"_y_m", "segment_displacement", "Segment heights (centres of mass)", "m"},
      {"_vy_m_per_s", "segment_velocity", "Segment vertical velocities", "m/s"},
      {"_ay_m_per_s2", "segment_acceleration", "Segment vertical accelerations", "m/s²"}};
  for (const auto& [suffix, id, title, unit] : kinds) {
    std::vector<Series> s;
    for (const auto& [seg, label] : kSegments)
      s.push_back(FromColumns(k, "time_s", seg + suffix, label, unit));
    add(Chart(id, title, s, {title.substr(8) + " (" + unit + ")"}));
  }
  {
    std::vector<Series> s;
    if (HasColumn(k, "board_tip_y_m"))
      s.push_back(FromColumns(k, "time_s", "board_tip_y_m", "board tip (video)", "m"));
    if (sim) s.push_back(FromColumns(*sim, "time_s", "board_y_m", "board tip (simulated)", "m"));
    if (!s.empty()) add(Chart("board", "Board tip deflection", s, {"deflection (m)"}));
  }
  {
    const std::string side = NearSide(summary);
    std::vector<Series> s;
    for (const char* joint : {"shoulder", "elbow", "hip", "knee", "ankle"})
      s.push_back(FromColumns(k, "time_s", std::string(joint) + "_" + side + "_deg",
                              std::string(joint), "°"));
    s.push_back(FromColumns(k, "time_s", "trunk_lean_deg", "trunk lean", "°"));
    s.push_back(FromColumns(k, "time_s", "head_deg", "head", "°"));
    add(Chart("angles",
              std::string("Joint angles (") + (side == "r" ? "right" : "left") +
                  " side, facing the camera)",
              s, {"angle (°)"}));
  }
  if (mp) {
    std::vector<Series> s;
    for (const auto& [p, label] : kPatterns)
      s.push_back(FromColumns(*mp, "time_s", p + "_m_per_s2", label, "m/s²"));
    add(Chart("patterns", "Movement patterns (relative accelerations)", s,
              {"relative acceleration (m/s²)"}));
  }
  if (sim) {
    Json c = Chart("sim_cg_velocity", "CG vertical velocity: video against simulation",
                   {FromColumns(k, "time_s", "cg_vy_m_per_s", "video", "m/s"),
                    FromColumns(*sim, "time_s", "cg_vy_m_per_s", "simulated", "m/s")},
                   {"velocity (m/s)"});
    if (summary.simulation_check) c["note"] = summary.simulation_check->sentence;
    add(c);
  }
  if (HasColumn(k, "somersault_deg")) {
    add(Chart("somersault", "Somersault angle and rate",
              {FromColumns(k, "time_s", "somersault_deg", "somersault angle", "°", 0),
               FromColumns(k, "time_s", "somersault_rate_deg_per_s", "somersault rate", "°/s", 1)},
              {"angle (°)", "rate (°/s)"}));
  }
  // The executed timing against the best one: each pattern drawn where the
  // optimisation would move it (a negative shift starts it earlier).
  if (mp && !optimisation.is_null() && optimisation.contains("best")) {
    std::vector<Series> s;
    const Json& shifts = optimisation["best"]["shifts_s"];
    for (const auto& [p, label] : kPatterns) {
      // The board contact only: the optimisation moves the actions on the board.
      s.push_back(FromColumns(*mp, "time_s", p + "_m_per_s2", label + " (executed)", "m/s²", 0, 0,
                              "contact"));
      const double shift = shifts.contains(p) ? shifts[p].get<double>() : 0.0;
      s.push_back(FromColumns(*mp, "time_s", p + "_m_per_s2", label + " (optimised)", "m/s²", 0,
                              shift, "contact"));
    }
    add(Chart("timing", "Timing: executed against optimised", s, {"relative acceleration (m/s²)"}));
  }
  return charts;
}

Json OptimisationTable(const fs::path& dir) {
  const fs::path path = dir / "optimisation" / "optimisation.json";
  if (!fs::exists(path)) return nullptr;
  const Json o = ReadJsonFile(path);
  auto row = [](const Json& r, const std::string& kind) {
    Json out;
    out["name"] = r.value("name", "");
    out["kind"] = kind;
    out["shifts_s"] = r.value("shifts_s", Json::object());
    const Json& t = r.contains("takeoff") ? r["takeoff"] : Json::object();
    out["takeoff_y_m"] = t.value("takeoff_cg_y_m", Json(nullptr));
    out["takeoff_vy_m_per_s"] = t.value("takeoff_cg_vy_m_per_s", Json(nullptr));
    out["height_m"] = t.value("height_m", Json(nullptr));
    out["y_ratio"] = r.value("y_ratio", Json(nullptr));
    out["vy_ratio"] = r.value("vy_ratio", Json(nullptr));
    out["height_ratio"] = r.value("height_ratio", Json(nullptr));
    return out;
  };
  Json rows = Json::array();
  if (o.contains("executed")) rows.push_back(row(o["executed"], "executed"));
  if (o.contains("jacobi"))
    for (const auto& r : o["jacobi"]) rows.push_back(row(r, "alone"));
  for (const auto& [key, kind] :
       std::vector<std::pair<std::string, std::string>>{{"jacobi_combined", "joint"},
                                                        {"gauss_seidel", "joint"},
                                                        {"grid", "joint"},
                                                        {"refined", "joint"}})
    if (o.contains(key) && o[key].is_object()) rows.push_back(row(o[key], kind));
  Json out;
  out["step_s"] = o.value("step_s", Json(nullptr));
  out["steps_each_way"] = o.value("steps_each_way", Json(nullptr));
  out["mode"] = o.value("mode", Json(nullptr));
  out["simulations"] = o.value("simulations", Json(nullptr));
  out["rows"] = rows;
  // The best row of the joint searches (the refined optimum when there).
  const Json* best = nullptr;
  for (const auto& r : rows)
    if (r["kind"] == "joint" && r["height_m"].is_number() &&
        (!best || r["height_m"].get<double>() > (*best)["height_m"].get<double>()))
      best = &r;
  if (best) {
    out["best"] = *best;
    if (!rows.empty() && rows[0]["height_m"].is_number())
      out["height_gain_m"] = (*best)["height_m"].get<double>() - rows[0]["height_m"].get<double>();
  }
  return out;
}

// Plain-words warnings for the summary; the stages' own warnings follow in full.
Json PlainWarnings(const DiveSummary& s) {
  Json out = Json::array();
  // A number no diver makes comes first: the rest of the page does not show it.
  for (const auto& w : s.withheld) {
    std::string sentence = WithheldSentence(w);
    sentence[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(sentence[0])));
    out.push_back(sentence + ".");
  }
  if (s.landmarks) {
    std::map<std::string, long> limbs;  // arm / leg -> most frames of one landmark
    for (const auto& [name, n] : s.landmarks->substituted_by_landmark) {
      const bool leg = name.rfind("knee", 0) == 0 || name.rfind("ankle", 0) == 0 ||
                       name.rfind("toe", 0) == 0 || name.rfind("hip", 0) == 0;
      const std::string side = name.substr(name.size() - 1) == "l" ? "left" : "right";
      long& m = limbs[side + (leg ? " leg" : " arm")];
      m = std::max(m, n);
    }
    for (const auto& [limb, n] : limbs)
      out.push_back("The " + limb + " (far from the camera) was hidden in up to " +
                    std::to_string(n) +
                    " frames; its positions there are the near-side limb's, so numbers that "
                    "depend on both sides are less certain.");
    if (s.landmarks->lost_frames > 0)
      out.push_back("The diver was not found in " + std::to_string(s.landmarks->lost_frames) +
                    " frames; the flight was fitted from the frames where the pose is known.");
  }
  if (s.entry_predicted.value_or(false))
    out.push_back(s.entry_distance_m
                      ? "The entry is not in the recording: its time and distance are "
                        "extrapolated from the flight parabola."
                      : "The entry is not in the recording and the body was last seen long "
                        "before it: its time is extrapolated from the flight parabola, but "
                        "where and at what angle the body went in is not known.");
  if (s.flight_frames_used && s.flight_frames &&
      s.flight_frames_used->value < s.flight_frames->value)
    out.push_back("The flight fit used " + FormatNumber(s.flight_frames_used->value) + " of " +
                  FormatNumber(s.flight_frames->value) +
                  " flight frames (the others had no confident pose or were outliers).");
  if (const auto& g = s.fitted_gravity_m_per_s2;
      g && std::isfinite(g->value) && std::abs(g->value - 9.81) > 0.5)
    out.push_back("The flight falls as if gravity were " +
                  FormatNumber(std::round(g->value * 100) / 100) +
                  " m/s²: check the calibration's scale (tag sizes) before trusting heights.");
  if (s.dive && s.dive->code && s.dive->aerial_position_matches_code == false)
    out.push_back("The video shows a " + s.dive->aerial_position + " in the air where " +
                  *s.dive->code + " is " + s.dive->name.value_or("another position") +
                  ": the landmarks in the flight may be misread, so check the position, the "
                  "entry and the advice drawn from them against the video.");
  if (s.simulation_check && !s.simulation_check->reproduces)
    out.push_back(s.simulation_check->sentence);
  for (const auto& st : s.stages)
    if (st.outcome == StageOutcome::kFailed)
      out.push_back("The " + st.stage + " stage failed: " + st.detail);
  return out;
}

Json Headlines(const DiveSummary& s) {
  Json out = Json::array();
  for (const MetricDef* m : HeadlineMetrics(s.OnFloor())) {
    Json j = {{"key", std::string(m->key)},
              {"label", std::string(m->label)},
              {"unit", std::string(m->unit)},
              {"digits", m->digits}};
    const auto v = m->Of(s);
    j["value"] = v ? JsonNumber(v->value) : Json(nullptr);
    j["sd"] = v && !m->sd_key.empty() ? JsonNumber(v->sd) : Json(nullptr);
    if (m->number == &DiveSummary::entry_distance_m && s.entry_predicted.value_or(false))
      j["note"] = "extrapolated";
    out.push_back(j);
  }
  return out;
}

Json KeyEvents(const DiveSummary& s, const std::optional<CsvTable>& kinematics) {
  Json out = Json::array();
  if (!s.events && !s.apex_time_s) return out;
  const DiveSummary::Events none;
  const DiveSummary::Events& ev = s.events ? *s.events : none;
  const std::vector<std::tuple<std::string, std::string, const SummaryEvent*>> names = {
      {"touchdown", "Touchdown", &ev.touchdown},
      {"max_depression", "Maximum depression", &ev.max_depression},
      {"takeoff", "Take-off", &ev.takeoff},
      {"apex", "Apex", nullptr},
      {"entry", "Entry", &ev.entry}};
  for (const auto& [id, label, event] : names) {
    Json e;
    if (event == nullptr) {
      if (!s.apex_time_s || !std::isfinite(s.apex_time_s->value)) continue;
      const double t = s.apex_time_s->value;
      long frame = -1;
      // The apex frame: the kinematics row nearest the fitted apex time.
      if (kinematics) {
        const CsvTable& k = *kinematics;
        const auto tc = k.Column("time_s"), fc = k.Column("frame");
        double best = 1e300;
        for (size_t r = 0; tc && fc && r < k.rows.size(); ++r) {
          const auto rt = ParseCsvNumber(k, r, *tc);
          const auto rf = ParseCsvNumber(k, r, *fc);
          if (rt && rf && std::abs(*rt - t) < best) {
            best = std::abs(*rt - t);
            frame = static_cast<long>(*rf);
          }
        }
      }
      e = {{"time_s", t}, {"frame", frame}, {"observed", true}};
    } else {
      if (!s.events || event->frame < 0 || !std::isfinite(event->time_s)) continue;
      // The order summary.json's event has once read back (its keys sorted).
      e = {{"frame", event->frame}, {"observed", event->observed}, {"time_s", event->time_s}};
    }
    e["id"] = id;
    e["label"] = label;
    out.push_back(e);
  }
  return out;
}

// The texts of the questions the video answered, from the knowledge base the
// analysis used (advise.knowledge_base in run.yaml, else the shipped one).
Json QuestionTexts(const Json& observations, const YAML::Node& run) {
  Json out = Json::object();
  if (!observations.is_object() || !observations.contains("observations")) return out;
  fs::path kb_dir = DataPath("advise/kb");
  const YAML::Node kb_key = run["advise"] ? run["advise"]["knowledge_base"] : YAML::Node();
  if (kb_key && kb_key.IsScalar() && !kb_key.as<std::string>().empty())
    kb_dir = kb_key.as<std::string>();
  if (!fs::exists(kb_dir / "kb.yaml")) return out;
  const auto kb = advise::KnowledgeBase::Load(kb_dir);
  for (const auto& o : observations["observations"]) {
    const std::string fact = o.value("fact", "");
    const std::string text = kb.FactText(fact);
    if (!text.empty()) out[fact] = text;
  }
  return out;
}

Json BoardInfo(const YAML::Node& run) {
  Json out = Json::object();
  const YAML::Node b = run["board"];
  if (!b || !b.IsMap()) return out;
  for (const char* key : {"file", "model", "fulcrum", "contact_m", "height_above_water_m"})
    if (b[key] && b[key].IsScalar()) {
      const std::string text = b[key].as<std::string>();
      // Numbers as a person writes them (0.2, not 0.20000000000000001).
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      out[key] = !text.empty() && end && *end == '\0' ? FormatNumber(v) : text;
    }
  return out;
}

Json RunInfo(const fs::path& dir, const DiveSummary& summary, const Json& summary_json,
             const std::string& run_yaml) {
  Json run;
  run["divelab_version"] = summary.divelab_version;
  run["video"] = summary.video;
  run["video_sha256"] = summary.video_sha256;
  run["config_yaml"] = run_yaml;
  Json inputs = Json::array();
  for (const char* stage :
       {"calibration", "landmarks", "kinematics", "simulation", "optimisation", "advice"}) {
    const fs::path m = dir / stage / "manifest.json";
    if (!fs::exists(m)) continue;
    const Json j = ReadJsonFile(m);
    Json entry = {{"stage", stage},
                  {"inputs", j.value("inputs", Json::object())},
                  {"files", j.value("files", Json::object())}};
    inputs.push_back(entry);
  }
  run["stages"] = inputs;
  run["stage_status"] = summary_json.value("stages", Json::object());
  return run;
}

Json Glossary(const Json& advice) {
  // The glossary entries the advice refers to, once each, in order of use.
  Json out = Json::array();
  std::set<std::string> seen;
  if (!advice.is_object() || !advice.contains("conclusions")) return out;
  for (const auto& c : advice["conclusions"])
    for (const auto& d : c.value("definitions", Json::array())) {
      const std::string id = d.value("id", "");
      if (id.empty() || !seen.insert(id).second) continue;
      Json e = d;
      const std::string ill = d.value("illustration", "");
      e["illustration_svg"] = ill.empty() ? Json(nullptr) : Json(IllustrationSvg(ill).value_or(""));
      out.push_back(e);
    }
  return out;
}

}  // namespace

std::string NearSide(const DiveSummary& summary) {
  long left = 0, right = 0;
  if (summary.landmarks) {
    for (const auto& [name, n] : summary.landmarks->substituted_by_landmark) {
      if (name.size() > 2 && name.substr(name.size() - 2) == "_l") left += n;
      if (name.size() > 2 && name.substr(name.size() - 2) == "_r") right += n;
    }
  }
  return right > left ? "l" : "r";
}

Json LoadReportData(const fs::path& dir) {
  const fs::path summary_path = dir / "summary.json";
  if (!fs::is_directory(dir))
    throw Error("the analysis folder " + dir.string() + " does not exist or is not a folder", {},
                "give the --out folder of `divelab analyze`");
  if (!fs::exists(summary_path))
    throw Error(dir.string() + " is not an analysis folder: summary.json is missing",
                {.file = summary_path.string()},
                "give the --out folder of `divelab analyze` (run it first)");
  Json data;
  data["format_version"] = 1;
  const Json summary = ReadJsonFile(summary_path);
  if (!summary.is_object())
    throw Error("summary.json is not a JSON object", {.file = summary_path.string()}, kHint);
  data["summary"] = summary;
  const DiveSummary typed = DiveSummary::FromJson(summary, summary_path.string());
  const fs::path run_path = dir / "run.yaml";
  const std::string run_yaml =
      fs::exists(run_path) ? ReadInputFile(run_path, "run.yaml", kHint) : std::string();
  YAML::Node run;
  try {
    run = YAML::Load(run_yaml);
  } catch (const YAML::Exception& e) {
    throw Error("run.yaml is not YAML: " + std::string(e.what()), {.file = run_path.string()},
                kHint);
  }
  // kinematics.csv feeds the phases, the apex frame and most charts: read once.
  std::optional<CsvTable> kinematics;
  if (fs::exists(dir / "kinematics" / "kinematics.csv"))
    kinematics = ReadCsv(dir / "kinematics" / "kinematics.csv");
  data["headline"] = Headlines(typed);
  data["warnings_plain"] = PlainWarnings(typed);
  data["warnings"] = summary.value("warnings", Json::array());
  data["board"] = BoardInfo(run);
  data["phases"] = kinematics ? Phases(*kinematics) : Json::array();
  data["events"] = KeyEvents(typed, kinematics);
  data["optimisation"] = OptimisationTable(dir);
  if (!typed.timing_advice.empty() && data["optimisation"].contains("height_gain_m"))
    data["optimisation"]["advice"] = typed.timing_advice;
  data["charts"] = Charts(dir, kinematics, typed, data["optimisation"]);
  const fs::path advice_path = dir / "advice" / "advice.json";
  data["advice"] = fs::exists(advice_path) ? ReadJsonFile(advice_path) : Json(nullptr);
  const fs::path obs_path = dir / "advice" / "observations.json";
  data["observations"] = fs::exists(obs_path) ? ReadJsonFile(obs_path) : Json(nullptr);
  data["question_texts"] = QuestionTexts(data["observations"], run);
  data["glossary"] = Glossary(data["advice"]);
  data["run"] = RunInfo(dir, typed, summary, run_yaml);
  return data;
}

}  // namespace divelab::report
