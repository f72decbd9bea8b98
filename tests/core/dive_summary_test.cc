// The dive summary and its catalogue: every key summary.json can hold is
// defined in the catalogue, once, and the struct reads back what it writes.
#include "core/dive_summary.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace divelab {
namespace {

using Json = nlohmann::ordered_json;

// A summary with every optional part present, as an analysis of a dive
// with a hurdle, a simulation, an optimisation, advice and a history gives.
DiveSummary Full() {
  DiveSummary s;
  s.divelab_version = "test";
  s.video = "/v.mp4";
  s.athlete = "Anna";
  s.date = "2026-12-01";
  s.video_sha256 = std::string(64, 'a');
  s.board_key = "duraflex 1 m";
  s.stages = {{"calibrate", StageOutcome::kComputed, "ok", 0.5},
              {"optimise", StageOutcome::kSkipped, "--no-optimise", 0}};
  s.dive = DiveSummary::Dive{"101B", "forward dive, pike", true, "hurdle", "pike", true};
  s.events = DiveSummary::Events{"events",
                                 {0.4, 12, true},
                                 {0.38, 11, false},
                                 {0.6, 18, true},
                                 {0.86, 26, true},
                                 {2.0, 60, true},
                                 0.01};
  for (const auto& m : MetricCatalogue()) {
    if (m.number != nullptr) s.*m.number = Measured{1.25, 0.05};
    if (m.flag != nullptr) s.*m.flag = true;
    if (m.text != nullptr) s.*m.text = "fingertip_r";
  }
  s.landmarks = DiveSummary::Landmarks{2, 5, {{"knee_l", 5}}};
  s.optimised_shifts_s = {0.01, -0.02, 0, 0.03};
  s.advice = DiveSummary::Advice{"concluded",
                                 "short",
                                 "The dive is short.",
                                 {"faults", "short"},
                                 {{"short", "The dive is short.", "r1", true}},
                                 3,
                                 {{"q", "A question?"}}};
  s.history = DiveSummary::History{"/store", "duraflex 1 m", 2, 2, 1, 2};
  s.warnings = {"a warning"};
  return s;
}

bool Defined(const std::string& path) {
  for (const auto k : SummaryRecordKeys())
    if (k == path) return true;
  for (const auto& m : MetricCatalogue()) {
    if (m.section == SummarySection::kDerived) continue;
    const std::string sec(SectionKey(m.section));
    const std::string prefix = sec.empty() ? "" : sec + ".";
    if (path == prefix + std::string(m.key)) return true;
    if (!m.sd_key.empty() && path == prefix + std::string(m.sd_key)) return true;
  }
  return false;
}

// A path is defined as it is, or with one of its segments a wildcard (the
// stage and event names, the landmark names).
bool DefinedWithWildcards(const std::string& path) {
  if (Defined(path)) return true;
  size_t start = 0;
  while (start <= path.size()) {
    const size_t end = std::min(path.find('.', start), path.size());
    if (Defined(path.substr(0, start) + "*" + path.substr(end))) return true;
    start = end + 1;
  }
  return false;
}

// Every key path of a JSON object ("a.b", "a.list[].c").
void KeyPaths(const Json& j, const std::string& prefix, std::set<std::string>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      const std::string p = prefix.empty() ? k : prefix + "." + k;
      out.insert(p);
      KeyPaths(v, p, out);
    }
  } else if (j.is_array()) {
    for (const auto& v : j) KeyPaths(v, prefix + "[]", out);
  }
}

std::vector<std::string> UndefinedKeys(const Json& j) {
  std::set<std::string> paths;
  KeyPaths(j, "", paths);
  std::vector<std::string> undefined;
  for (const auto& p : paths)
    if (!DefinedWithWildcards(p)) undefined.push_back(p);
  return undefined;
}

TEST(DiveSummary, EveryKeyOfSummaryJsonIsInTheCatalogue) {
  const Json j = Full().ToJson();
  EXPECT_EQ(UndefinedKeys(j), std::vector<std::string>{});
}

TEST(DiveSummary, AKeyOutsideTheCatalogueIsFound) {
  Json j = Full().ToJson();
  j["bogus_height_m"] = 1.0;
  j["simulation"]["bogus_s"] = 2.0;
  EXPECT_EQ(UndefinedKeys(j), (std::vector<std::string>{"bogus_height_m", "simulation.bogus_s"}));
}

TEST(DiveSummary, EveryCatalogueKeyIsWritten) {
  std::set<std::string> paths;
  KeyPaths(Full().ToJson(), "", paths);
  for (const auto& m : MetricCatalogue()) {
    if (m.section == SummarySection::kDerived) continue;
    const std::string sec(SectionKey(m.section));
    const std::string key = (sec.empty() ? "" : sec + ".") + std::string(m.key);
    EXPECT_TRUE(paths.count(key)) << key;
    if (!m.sd_key.empty()) {
      const std::string sd = (sec.empty() ? "" : sec + ".") + std::string(m.sd_key);
      EXPECT_TRUE(paths.count(sd)) << sd;
    }
  }
}

TEST(DiveSummary, EachKeyIsDefinedOnce) {
  std::set<std::string> seen;
  for (const auto& m : MetricCatalogue()) {
    const std::string sec(SectionKey(m.section));
    EXPECT_TRUE(seen.insert(sec + "." + std::string(m.key)).second) << m.key;
    if (!m.sd_key.empty()) {
      EXPECT_TRUE(seen.insert(sec + "." + std::string(m.sd_key)).second);
    }
  }
  for (const auto k : SummaryRecordKeys()) EXPECT_TRUE(seen.insert(std::string(k)).second) << k;
}

TEST(DiveSummary, ReadsBackWhatItWrites) {
  const Json j = Full().ToJson();
  EXPECT_EQ(DiveSummary::FromJson(j, "summary.json").ToJson().dump(), j.dump());
  const Json empty = DiveSummary{}.ToJson();
  EXPECT_EQ(DiveSummary::FromJson(empty, "summary.json").ToJson().dump(), empty.dump());
}

TEST(DiveSummary, AbsentNumbersAreNotWrittenAndNaNIsNull) {
  DiveSummary s;
  s.apex_height_m = Measured{2.5};  // no sd
  const Json j = s.ToJson();
  EXPECT_FALSE(j.contains("takeoff_vy_m_per_s"));
  EXPECT_FALSE(j.contains("simulation"));
  EXPECT_DOUBLE_EQ(j["apex_height_m"].get<double>(), 2.5);
  EXPECT_TRUE(j["apex_height_m_sd"].is_null());
  const auto back = DiveSummary::FromJson(j, "summary.json");
  ASSERT_TRUE(back.apex_height_m.has_value());
  EXPECT_TRUE(std::isnan(back.apex_height_m->sd));
}

TEST(DiveSummary, AWrongTypeIsAnErrorNamingTheFile) {
  Json j = Full().ToJson();
  j["entry_point"] = 3;
  try {
    DiveSummary::FromJson(j, "/a/summary.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, "/a/summary.json");
  }
}

TEST(MetricCatalogue, TheTablesShowLabelledNumbersWithUnits) {
  for (const auto view : {HeadlineMetrics(), SessionMetrics(), TerminalMetrics()}) {
    EXPECT_GE(view.size(), 7u);
    for (const MetricDef* m : view) {
      EXPECT_FALSE(m->label.empty()) << m->key;
      EXPECT_FALSE(m->unit.empty()) << m->key;
      EXPECT_TRUE(m->kind == FieldKind::kNumber) << m->key;
    }
  }
  // The session's charts are of numbers that trend.
  int trends = 0;
  for (const MetricDef* m : SessionMetrics()) trends += m->trends ? 1 : 0;
  EXPECT_GE(trends, 3);
}

TEST(MetricCatalogue, FormatsWithTheSdOneDigitFiner) {
  DiveSummary s;
  s.apex_height_m = Measured{2.30629, 0.0123};
  s.angular_momentum_kg_m2_per_s = Measured{19.56, 0.14};
  EXPECT_EQ(MetricOf(&DiveSummary::apex_height_m).Format(s), "2.31 ± 0.012 m");
  EXPECT_EQ(MetricOf(&DiveSummary::angular_momentum_kg_m2_per_s).Format(s, true),
            "19.6 +- 0.14 kg m^2/s");
  EXPECT_EQ(MetricOf(&DiveSummary::contact_time_s).Format(s, true), "-");
  // A hostile input's number in a few characters, not 300 digits.
  s.apex_height_m = Measured{1e300, 2e299};
  EXPECT_EQ(MetricOf(&DiveSummary::apex_height_m).Format(s, true), "1e+300 +- 2e+299 m");
}

TEST(MetricCatalogue, TheFlightRiseIsTheApexAboveTheTakeoff) {
  DiveSummary s;
  const MetricDef& rise = Metric("flight_rise_m");
  EXPECT_FALSE(rise.Of(s).has_value());
  s.apex_height_m = Measured{2.31, 0.01};
  s.takeoff_y_m = Measured{1.11, 0.01};
  ASSERT_TRUE(rise.Of(s).has_value());
  EXPECT_NEAR(rise.Of(s)->value, 1.20, 1e-12);
  EXPECT_EQ(&Metric("optimisation.height_gain_m"), &MetricOf(&DiveSummary::height_gain_m));
}

TEST(StageOutcome, NamesReadBack) {
  for (auto o : {StageOutcome::kComputed, StageOutcome::kReused, StageOutcome::kSkipped,
                 StageOutcome::kFailed})
    EXPECT_EQ(ParseStageOutcome(StageOutcomeName(o), "x"), o);
  EXPECT_THROW(ParseStageOutcome("skipped: why", "summary.json"), Error);
}

}  // namespace
}  // namespace divelab
