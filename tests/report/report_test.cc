// The report's page on hand-made analysis folders: escaping of every text
// that comes from a file, a config or a user; the timing table; the stick
// figures; clear errors for folders that are not analyses.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "advise/knowledge_base.h"
#include "core/data_path.h"
#include "core/error.h"
#include "report/report.h"
#include "report/session.h"
#include "tests/e2e/cli_support.h"
#include "tests/support/chromium.h"

namespace divelab::testing_support {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// Markup and script a hostile or careless user could put in any text field.
const std::string kHostile =
    "<script>document.title='PWNED'</script><img src=x onerror=\"document.title='PWNED'\">"
    "<b>bold</b>\"'&";

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// An analysis folder whose every text field carries kHostile.
fs::path HostileAnalysis(const fs::path& dir) {
  fs::remove_all(dir);
  Json s;
  s["divelab_version"] = "0.2.0";
  s["video"] = "/videos/" + kHostile + ".mp4";
  s["athlete"] = kHostile;
  s["date"] = "2026-12-16";
  s["video_sha256"] = kHostile;
  s["stages"] = {{"calibrate", {{"status", "computed"}, {"detail", kHostile}, {"seconds", 1.0}}}};
  s["dive"] = {{"code", "101B"},
               {"name", kHostile},
               {"approach", kHostile},
               {"aerial_position", kHostile},
               {"aerial_position_matches_code", false}};
  s["events"] = {{"takeoff", {{"time_s", 0.85}, {"frame", 85}, {"observed", true}}}};
  s["apex_height_m"] = 2.3062935;
  s["apex_height_m_sd"] = 0.003;
  s["takeoff_vy_m_per_s"] = 4.8457993;
  s["entry_predicted"] = true;
  s["entry_distance_m"] = 0.38;
  s["landmarks"] = {{"lost_frames", 12}, {"substituted_by_landmark", {{"knee_l", 204}}}};
  s["warnings"] = {kHostile};
  s["advice"] = {{"open_questions", {{{"id", kHostile}, {"text", kHostile}}}},
                 {"deciding_questions",
                  {{{"id", kHostile},
                    {"text", kHostile},
                    {"if_yes", kHostile},
                    {"if_yes_text", kHostile},
                    {"if_no", nullptr},
                    {"if_no_text", nullptr},
                    {"video_leans", "yes"},
                    {"video_confidence", 0.3}}}}};
  Write(dir / "summary.json", s.dump(1));
  Write(dir / "run.yaml", "athlete:\n  name: \"" + std::string("<script>x</script>") +
                              "\"\nboard:\n  file: \"<b>board</b>.yaml\"\n  contact_m: 0.2\n");
  Json advice;
  advice["conclusions"] = {{{"id", "short.backward_lean"},
                            {"text", kHostile},
                            {"rule", kHostile},
                            {"module", "short"},
                            {"final", true},
                            {"advice", {{{"id", "a"}, {"text", kHostile}}}},
                            {"definitions",
                             {{{"id", "take_off"},
                               {"term", kHostile},
                               {"text", kHostile},
                               {"illustration", "ideal_reach"}}}}}};
  advice["facts"] = {{{"id", "takeoff_lean_back"}, {"text", kHostile}, {"value", kHostile}}};
  Write(dir / "advice" / "advice.json", advice.dump(1));
  Json obs;
  obs["observations"] = {{{"fact", "takeoff_lean_back"},
                          {"value", kHostile},
                          {"confidence", 0.8},
                          {"evidence",
                           {{"metric", kHostile},
                            {"value", 24.6},
                            {"threshold", 0.0},
                            {"time_s", 0.857},
                            {"frame", 85}}}}};
  obs["not_measured"] = {{"press_leg_extends", kHostile}};
  Write(dir / "advice" / "observations.json", obs.dump(1));
  Json manifest = {
      {"stage", "advice"}, {"inputs", {{kHostile, kHostile}}}, {"files", {{"advice.json", "00"}}}};
  Write(dir / "advice" / "manifest.json", manifest.dump(1));
  // An optimisation in the shape `divelab optimise` writes.
  auto row = [](const std::string& name, double arm, double h) {
    return Json{
        {"name", name},
        {"shifts_s", {{"arm_swing", arm}, {"hip", 0.0}, {"knee", 0.0}, {"ankle", 0.0}}},
        {"takeoff", {{"takeoff_cg_y_m", 1.10}, {"takeoff_cg_vy_m_per_s", 4.87}, {"height_m", h}}},
        {"y_ratio", 1.0},
        {"vy_ratio", 1.0},
        {"height_ratio", h / 2.30}};
  };
  Json o;
  o["mode"] = "contact";
  o["step_s"] = 0.01;
  o["steps_each_way"] = 10;
  o["executed"] = row("as executed", 0, 2.30);
  o["jacobi"] = {row("arm_swing", -0.03, 2.32), row("hip", 0, 2.31), row("knee", 0, 2.30),
                 row("ankle", 0, 2.30), row("whole sequence", -0.07, 2.29)};
  o["gauss_seidel"] = row(kHostile, -0.05, 2.33);
  o["refined"] = row("refined (sub-frame)", -0.048, 2.335);
  Write(dir / "optimisation" / "optimisation.json", o.dump(1));
  // A few columns of the kinematics: the charts with no column here are left out.
  std::string k = "frame,time_s,phase,cg_y_m,cg_vy_m_per_s\n";
  std::string mp =
      "frame,time_s,phase,arm_swing_m_per_s2,hip_m_per_s2,knee_m_per_s2,ankle_m_per_s2\n";
  for (int f = 0; f < 40; ++f) {
    const double t = 0.4 + 0.01 * f;
    const char* phase = f < 20 ? "contact" : "flight";
    k += fmt::format("{},{},{},{},{}\n", f, t, phase, 1.0 + 0.1 * std::sin(t), std::cos(t));
    mp += fmt::format("{},{},{},{},{},{},{}\n", f, t, phase, 10 * std::sin(8 * t),
                      5 * std::cos(8 * t), f, -f);
  }
  Write(dir / "kinematics" / "kinematics.csv", k);
  Write(dir / "kinematics" / "movement_patterns.csv", mp);
  return dir;
}

TEST(ReportEscaping, EveryMarkupCharacterIsEscaped) {
  EXPECT_EQ(report::EscapeHtml("<a href=\"x\">'&'</a>"),
            "&lt;a href=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/a&gt;");
  const Json j = {{"text", "</script><!-- & -->"}};
  const std::string s = report::JsonForScript(j);
  EXPECT_EQ(s.find('<'), std::string::npos);
  EXPECT_EQ(s.find('>'), std::string::npos);
  EXPECT_EQ(Json::parse(s), j);  // still the same JSON
}

TEST(ReportEscaping, HostileTextInEveryFieldNeitherRendersNorRuns) {
  const fs::path dir = HostileAnalysis(fs::temp_directory_path() / "divelab_report_hostile");
  report::ReportOptions options;
  options.key_frames = options.overlay_video = false;
  const auto files = report::WriteReport(dir, options);
  const std::string html = Slurp(files.html);
  // Not one raw copy of the markup: each field comes out as text.
  EXPECT_EQ(html.find("<script>document.title"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_EQ(html.find("<b>bold</b>"), std::string::npos);
  EXPECT_EQ(html.find("<b>board</b>"), std::string::npos);
  EXPECT_EQ(html.find("<script>x</script>"), std::string::npos);
  // The page's own three scripts (data, uPlot, the report's) and no other.
  EXPECT_EQ(CountOccurrences(html, "<script"), 3u);
  EXPECT_GE(CountOccurrences(html, "&lt;script&gt;document.title"), 10u);
  // The timing table in the thesis's form: the executed row, each pattern
  // alone, the whole sequence, the joint searches.
  EXPECT_EQ(CountOccurrences(html, "shifted alone"), 4u);
  EXPECT_NE(html.find(">2.335<"), std::string::npos);  // the refined height
  // The question that would decide the advice, with where each answer leads.
  EXPECT_NE(html.find("What would decide the advice"), std::string::npos);
  EXPECT_NE(html.find("; no: no conclusion</li>"), std::string::npos);
  EXPECT_NE(html.find("the video leans yes, confidence 0.30"), std::string::npos);
  EXPECT_NE(html.find("-0.048"), std::string::npos);  // the refined arm-swing shift
  const auto dom = RenderedDom(files.html);
  if (!dom) GTEST_SKIP() << "Chromium is not installed (scripts/setup installs Debian's chromium)";
  EXPECT_EQ(SelfCheckAttribute(*dom, "data-status"), "pass")
      << SelfCheckAttribute(*dom, "data-result");
  EXPECT_EQ(dom->find("<title>PWNED"), std::string::npos);
  EXPECT_NE(dom->find("&lt;b&gt;bold&lt;/b&gt;"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ReportData, AFolderThatIsNotAnAnalysisIsANamedError) {
  const fs::path dir = fs::temp_directory_path() / "divelab_report_not_analysis";
  fs::remove_all(dir);
  try {
    report::LoadReportData(dir);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  fs::create_directories(dir);
  try {
    report::LoadReportData(dir);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
  Write(dir / "summary.json", "{\"apex_height_m\": 2,}");
  EXPECT_THROW(report::LoadReportData(dir), Error);
  const auto r = RunDivelab("report " + dir.string());
  EXPECT_EQ(r.exit_code, kExitInput) << r.output;
  EXPECT_NE(r.output.find("summary.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  // A value of the wrong type (a hand-edited summary) is an input error too.
  Write(dir / "summary.json", "{\"landmarks\": {\"lost_frames\": \"many\"}}");
  const auto wrong = RunDivelab("report " + dir.string());
  EXPECT_EQ(wrong.exit_code, kExitInput) << wrong.output;
  EXPECT_EQ(wrong.output.find("internal"), std::string::npos) << wrong.output;
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  fs::remove_all(dir);
}

// A simulation that does not leave the board as the video's flight does is
// named in the box the coach reads first; one that does is not.
TEST(ReportData, ASimulationThatMissesTheTakeoffIsFlagged) {
  const fs::path dir =
      fs::temp_directory_path() / ("divelab_sim_flag_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto report = [&](bool reproduces) {
    Json summary = Json::object();
    summary["takeoff_vy_m_per_s"] = 4.91;
    summary["simulation"]["takeoff_vy_m_per_s"] = reproduces ? 4.87 : -3.69;
    summary["simulation"]["check"] = {
        {"reproduces", reproduces},
        {"sentence", reproduces ? "The simulation reproduces the take-off velocity to 1 %."
                                : "The simulation does not reproduce the dive: it leaves the "
                                  "board going down (-3.69 m/s)."}};
    Write(dir / "summary.json", summary.dump());
    return report::LoadReportData(dir);
  };
  auto flagged = [](const Json& data) {
    for (const auto& w : data["warnings_plain"])
      if (w.get<std::string>().find("does not reproduce") != std::string::npos) return true;
    return false;
  };
  const Json missed = report(false);  // named: a temporary's member would dangle
  EXPECT_TRUE(flagged(missed));
  const Json reproduced = report(true);
  EXPECT_FALSE(flagged(reproduced));
  fs::remove_all(dir);
}

TEST(ReportData, APositionInTheAirThatIsNotTheDivesIsFlagged) {
  const fs::path dir =
      fs::temp_directory_path() / ("divelab_position_flag_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto flagged = [&](const std::string& measured, bool matches) {
    Json summary = Json::object();
    summary["dive"] = {{"code", "101B"},
                       {"name", "forward dive, pike"},
                       {"approach", "hurdle"},
                       {"aerial_position", measured},
                       {"aerial_position_matches_code", matches}};
    Write(dir / "summary.json", summary.dump());
    const Json data = report::LoadReportData(dir);  // named: a temporary's member would dangle
    for (const auto& w : data["warnings_plain"])
      if (w.get<std::string>().find("may be misread") != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(flagged("tuck", false));  // the demo dive with BlazePose
  EXPECT_FALSE(flagged("pike", true));
  fs::remove_all(dir);
}

// A number withheld as no diver's leads the plain-words box, with its
// value and range; the page shows it as unknown.
TEST(ReportData, AWithheldNumberLeadsTheWarningsAndIsNotShown) {
  const fs::path dir =
      fs::temp_directory_path() / ("divelab_withheld_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Json summary = Json::object();
  summary["contact_time_s"] = nullptr;
  summary["takeoff_vy_m_per_s"] = 4.8;
  summary["withheld"] =
      Json::array({{{"key", "contact_time_s"}, {"value", 4.2}, {"min", 0.1}, {"max", 1.0}}});
  Write(dir / "summary.json", summary.dump());
  const Json data = report::LoadReportData(dir);  // named: a temporary's member would dangle
  ASSERT_FALSE(data["warnings_plain"].empty());
  const std::string first = data["warnings_plain"][0].get<std::string>();
  EXPECT_EQ(first.rfind("The board contact time (4.200 s) is outside", 0), 0u) << first;
  EXPECT_NE(first.find("withheld"), std::string::npos) << first;
  for (const auto& row : data["headline"])
    if (row.value("key", "") == "contact_time_s") {
      EXPECT_TRUE(row["value"].is_null()) << row;
    }
  fs::remove_all(dir);
}

TEST(ReportData, TheTimingRowsAndTheGainComeFromTheOptimisation) {
  const fs::path dir = HostileAnalysis(fs::temp_directory_path() / "divelab_report_timing");
  const Json d = report::LoadReportData(dir);
  const Json& o = d["optimisation"];
  ASSERT_EQ(o["rows"].size(), 8u);  // executed, 5 Jacobi rows, Gauss-Seidel, refined
  EXPECT_EQ(o["rows"][0]["kind"], "executed");
  EXPECT_EQ(o["best"]["name"], "refined (sub-frame)");
  EXPECT_NEAR(o["height_gain_m"].get<double>(), 2.335 - 2.30, 1e-12);
  // The plain-words warnings a coach reads first.
  const std::string w = d["warnings_plain"].dump();
  EXPECT_NE(w.find("left leg"), std::string::npos) << w;
  EXPECT_NE(w.find("not found in 12 frames"), std::string::npos) << w;
  EXPECT_NE(w.find("extrapolated"), std::string::npos) << w;
  fs::remove_all(dir);
}

// An entry predicted long after the last pose has a time and no distance:
// the coach is told the time is extrapolated, not where the body went in.
TEST(ReportData, AnEntryWithoutADistanceIsNotSaidToHaveOne) {
  const fs::path dir = HostileAnalysis(fs::temp_directory_path() / "divelab_report_no_entry_x");
  std::ifstream in(dir / "summary.json");
  Json s = Json::parse(in);
  in.close();
  s.erase("entry_distance_m");
  Write(dir / "summary.json", s.dump(1));
  const std::string w = report::LoadReportData(dir)["warnings_plain"].dump();
  EXPECT_EQ(w.find("time and distance are extrapolated"), std::string::npos) << w;
  EXPECT_NE(w.find("where and at what angle the body went in is not known"), std::string::npos)
      << w;
  fs::remove_all(dir);
}

// The viewBox of an illustration: x, y, width, height.
std::array<double, 4> ViewBox(const std::string& svg) {
  std::smatch m;
  const std::regex re("viewBox=\"([-0-9.]+) ([-0-9.]+) ([-0-9.]+) ([-0-9.]+)\"");
  EXPECT_TRUE(std::regex_search(svg, m, re)) << svg;
  return {std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])};
}

TEST(Illustrations, EveryIdOfTheKnowledgeBaseHasAStickFigure) {
  const auto kb = advise::KnowledgeBase::Load(DataPath("advise/kb"));
  int drawn = 0;
  for (const auto& g : kb.glossary()) {
    if (g.illustration.empty()) continue;
    const auto svg = report::IllustrationSvg(g.illustration);
    ASSERT_TRUE(svg) << g.illustration << " has no drawing in report/data/illustrations.yaml";
    EXPECT_NE(svg->find("<polyline"), std::string::npos);
    ++drawn;
  }
  EXPECT_GE(drawn, 10);
  EXPECT_FALSE(report::IllustrationSvg("no_such_pose"));
}

TEST(Illustrations, TheFigureFollowsTheJointAngles) {
  // The stretch: straight body, arms overhead, toes pointed (ankle 150°: the
  // foot 30° off the shank's line). From the hip (0) the fingertips reach
  // trunk + upper arm + forearm + hand = 0.30 + 0.186 + 0.146 + 0.108 = 0.74
  // of standing height up, the toes thigh + shank + 0.13 cos 30° = 0.604
  // down; the drawing adds 0.08 below and 0.115 above.
  const auto stretch = ViewBox(*report::IllustrationSvg("ideal_stretch"));
  EXPECT_NEAR(stretch[3], 0.74 + 0.604 + 0.195, 0.002);
  // The tuck folds the same segments: well under two thirds of that.
  const auto tuck = ViewBox(*report::IllustrationSvg("ideal_tuck"));
  EXPECT_LT(tuck[3], 0.66 * stretch[3]);
  // The hurdle's lifted thigh is level: the figure is wider than the stretch.
  const auto hurdle = ViewBox(*report::IllustrationSvg("ideal_hurdle"));
  EXPECT_GT(hurdle[2], stretch[2] + 0.15);
}

// ---- the session report -------------------------------------------------------

// A batch folder by hand: three dives of two athletes (one failed), every text
// field hostile. The page escapes them, charts the trends per athlete and dive,
// counts the faults, and its self-check passes; session.csv quotes them.
// A damaged record (a disk that filled up, a hand edit) fails that dive's
// row, saying which file and what to do; the other dives are still reported.
// A damaged session.json is an error naming it.
TEST(SessionReport, ADamagedRecordFailsItsDiveOnly) {
  const fs::path dir =
      fs::temp_directory_path() / ("divelab_session_damaged_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  Json session{{"format", "divelab session 1"}, {"source", "/videos"}, {"entries", Json::array()}};
  for (const std::string id : {"good", "cut", "nosummary"}) {
    session["entries"].push_back({{"video", "/videos/" + id + ".mp4"},
                                  {"id", id},
                                  {"athlete", "Ann"},
                                  {"dive", "101B"},
                                  {"board", ""},
                                  {"fulcrum", ""},
                                  {"board_height_m", nullptr},
                                  {"date", ""},
                                  {"notes", ""},
                                  {"config", ""}});
    const std::string record = Json{
        {"format", "divelab batch record 1"},
        {"status", "done"},
        {"stage", ""},
        {"error_kind", ""},
        {"message", ""}}.dump();
    // "cut": the record stops half-way
    Write(dir / id / "batch.json", id == "cut" ? record.substr(0, record.size() / 2) : record);
    const std::string summary =
        Json{{"takeoff_y_m", 1.1}, {"apex_height_m", 2.0}, {"takeoff_vy_m_per_s", 4.2}}.dump();
    Write(dir / id / "summary.json", id == "nosummary" ? "{\"takeoff_y_m\": 1." : summary);
  }
  Write(dir / "session.json", session.dump());
  const Json data = report::LoadSessionData(dir);
  EXPECT_EQ(data["counts"]["done"], 1);
  EXPECT_EQ(data["counts"]["failed"], 2);
  ASSERT_EQ(data["rows"].size(), 3u);
  EXPECT_EQ(data["rows"][0]["status"], "done");
  for (int k : {1, 2}) {
    const Json& row = data["rows"][k];
    EXPECT_EQ(row["status"], "failed");
    const std::string message = row["message"];
    EXPECT_NE(message.find(k == 1 ? "batch.json is damaged" : "summary.json is damaged"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("delete " + row["id"].get<std::string>() + "/batch.json"),
              std::string::npos)
        << message;
  }
  Write(dir / "session.json", session.dump().substr(0, 40));
  try {
    report::LoadSessionData(dir);
    ADD_FAILURE() << "a damaged session.json was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("session.json is damaged"), std::string::npos) << e.what();
    EXPECT_NE(e.hint().find("divelab batch"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(SessionReport, TrendsFaultsAndFailuresOfASessionWithHostileText) {
  const fs::path dir = fs::temp_directory_path() / "divelab_session_report";
  fs::remove_all(dir);
  Json session{{"format", "divelab session 1"},
               {"source", "/videos/" + kHostile},
               {"entries", Json::array()}};
  const std::vector<std::pair<std::string, double>> dives = {{"a", 4.6}, {"b", 0}, {"c", 4.9}};
  for (const auto& [id, vy] : dives) {
    session["entries"].push_back({{"video", "/videos/" + id + ".mp4"},
                                  {"id", id},
                                  {"athlete", id == "c" ? "Ben" : kHostile},
                                  {"dive", "101B"},
                                  {"board", ""},
                                  {"fulcrum", ""},
                                  {"board_height_m", nullptr},
                                  {"date", "2026-12-16"},
                                  {"notes", kHostile},
                                  {"config", ""}});
    const bool failed = vy == 0;
    Write(dir / id / "batch.json", Json{{"format", "divelab batch record 1"},
                                        {"status", failed ? "failed" : "done"},
                                        {"stage", failed ? "digitize" : ""},
                                        {"error_kind", failed ? "input" : ""},
                                        {"message", failed ? kHostile : ""}}
                                       .dump());
    if (failed) continue;
    const double g = 9.81;
    Write(dir / id / "summary.json",
          Json{{"takeoff_y_m", 1.1},
               {"apex_height_m", 1.1 + vy * vy / (2 * g)},
               {"takeoff_vy_m_per_s", vy},
               {"touchdown_vy_m_per_s", -3.6},
               {"contact_time_s", 0.45},
               {"entry_distance_m", 0.9},
               {"advice",
                {{"final_conclusion_text", kHostile},
                 {"conclusions", Json::array({{{"id", "short"}, {"text", kHostile}}})}}}}
              .dump());
  }
  Write(dir / "session.json", session.dump());
  const auto files = report::WriteSessionReport(dir);
  const std::string html = Slurp(files.html);
  EXPECT_EQ(html.find("<script>document.title"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_EQ(CountOccurrences(html, "<script"), 3u);
  const Json data = report::LoadSessionData(dir);
  EXPECT_EQ(data["counts"]["done"], 2);
  EXPECT_EQ(data["counts"]["failed"], 1);
  ASSERT_EQ(data["faults"].size(), 1u);
  EXPECT_EQ(data["faults"][0]["count"], 2);
  // Two athletes, one dive: two series; the flight rise is v^2/2g.
  const auto& rise = data["charts"][0];
  EXPECT_EQ(rise["id"], "flight_rise_m");
  ASSERT_EQ(rise["series"].size(), 2u);
  EXPECT_NEAR(rise["series"][0]["values"][0].get<double>(), 4.6 * 4.6 / (2 * 9.81), 1e-9);
  EXPECT_TRUE(rise["series"][0]["values"][1].is_null());
  EXPECT_NEAR(rise["series"][1]["values"][2].get<double>(), 4.9 * 4.9 / (2 * 9.81), 1e-9);
  const std::string csv = Slurp(files.csv);
  EXPECT_EQ(CountOccurrences(csv, "\n"), 4u) << csv;
  EXPECT_NE(csv.find(",failed,digitize,input,"), std::string::npos) << csv;
  const auto dom = RenderedDom(files.html);
  if (!dom) GTEST_SKIP() << "Chromium is not installed (scripts/setup installs Debian's chromium)";
  EXPECT_EQ(SelfCheckAttribute(*dom, "data-status"), "pass")
      << SelfCheckAttribute(*dom, "data-result");
  const Json r = Json::parse(SelfCheckAttribute(*dom, "data-result"));
  EXPECT_EQ(r["charts"], 4);
  EXPECT_EQ(dom->find("<title>PWNED"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace divelab::testing_support
