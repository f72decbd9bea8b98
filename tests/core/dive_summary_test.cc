// The dive summary and its catalogue: every key summary.json can hold is
// defined in the catalogue, once, and the struct reads back what it writes.
#include "core/dive_summary.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "core/error.h"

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
  s.events =
      DiveSummary::Events{"events",         {0.4, 12, true}, {0.38, 11, false}, {0.6, 18, true},
                          {0.86, 26, true}, {2.0, 60, true}, {2.4, 72, true},   0.01};
  for (const auto& m : MetricCatalogue()) {
    if (m.number != nullptr) s.*m.number = Measured{1.25, 0.05};
    if (m.flag != nullptr) s.*m.flag = true;
    if (m.text != nullptr) s.*m.text = "fingertip_r";
  }
  s.landmarks = DiveSummary::Landmarks{2, 5, {{"knee_l", 5}}};
  s.optimised_shifts_s = {0.01, -0.02, 0, 0.03};
  s.timing_advice = "Start the hip extension 0.02 s earlier: +1.0 cm of flight height.";
  s.advice =
      DiveSummary::Advice{"concluded",
                          "short",
                          "The dive is short.",
                          {"faults", "short"},
                          {{"short", "The dive is short.", "r1", true, {"entry_distance_m"}}},
                          3,
                          {{"q", "A question?"}},
                          {{"q", "A question?", "", "", "long", "The dive is long.", "yes", 0.3}}};
  s.history = DiveSummary::History{"/store", "duraflex 1 m", 2, 2, 1, 2};
  s.warnings = {"a warning"};
  s.withheld = {{"contact_time_s", 5.0, 0.1, 1.0}};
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
  // A dry-land jump's tables are shorter: no board, no entry.
  for (const auto& [view, at_least] :
       {std::pair{HeadlineMetrics(), 7u}, std::pair{SessionMetrics(), 7u},
        std::pair{TerminalMetrics(), 7u}, std::pair{HeadlineMetrics(true), 5u},
        std::pair{TerminalMetrics(true), 5u}}) {
    EXPECT_GE(view.size(), at_least);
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

// The rise's sd is the take-off velocity's share, v dv / g.
TEST(MetricCatalogue, TheFlightRiseCarriesTheTakeoffVelocitysSd) {
  DiveSummary s;
  s.apex_height_m = Measured{1.5, 0.01};
  s.takeoff_y_m = Measured{1.0, 0.01};
  s.takeoff_vy_m_per_s = Measured{3.13, 0.05};
  EXPECT_NEAR(Metric("flight_rise_m").Of(s)->sd, 3.13 * 0.05 / 9.81, 1e-12);
}

// A scale known to 5 % widens every length by 5 % of it, but not g T^2 / 8,
// which comes from the clock alone; a dry-land jump's tables show it.
TEST(MetricCatalogue, TheScalesSdWidensLengthsButNotTheFlightTimesRise) {
  DiveSummary s;
  s.apex_height_m = Measured{1.5, 0.01};
  s.flight_time_rise_m = Measured{0.5, 0.008};
  s.flight_time_s = Measured{0.64, 0.005};
  WidenForScale(s, 0.05);
  EXPECT_NEAR(s.apex_height_m->sd, std::hypot(0.01, 0.075), 1e-12);
  EXPECT_DOUBLE_EQ(s.flight_time_rise_m->sd, 0.008);
  EXPECT_DOUBLE_EQ(s.flight_time_s->sd, 0.005);
  const auto floor = TerminalMetrics(true);
  EXPECT_NE(std::find(floor.begin(), floor.end(), &MetricOf(&DiveSummary::flight_time_rise_m)),
            floor.end());
  EXPECT_EQ(std::find(floor.begin(), floor.end(), &MetricOf(&DiveSummary::board_depression_m)),
            floor.end());
}

TEST(StageOutcome, NamesReadBack) {
  for (auto o : {StageOutcome::kComputed, StageOutcome::kReused, StageOutcome::kSkipped,
                 StageOutcome::kFailed})
    EXPECT_EQ(ParseStageOutcome(StageOutcomeName(o), "x"), o);
  EXPECT_THROW(ParseStageOutcome("skipped: why", "summary.json"), Error);
}

// Plausibility (issue "Hardening II"): every catalogue number with a range
// is kept just inside each of its bounds and withheld just outside.
TEST(Plausibility, EachRangedNumberIsKeptInsideAndWithheldOutside) {
  int ranged = 0;
  for (const DiverContext diver : {DiverContext{false, 70}, DiverContext{true, 45}}) {
    for (const auto& m : MetricCatalogue()) {
      const PlausibleRange r = m.PlausibleFor(diver);
      if (m.kind != FieldKind::kNumber || (!std::isfinite(r.min) && !std::isfinite(r.max)))
        continue;
      ++ranged;
      SCOPED_TRACE(MetricPath(m));
      const double span = r.max - r.min;
      for (const double bound : {r.min, r.max}) {
        const double inward = bound == r.min ? 1.0 : -1.0;
        for (const double step : {inward * 1e-3 * span, -inward * 1e-3 * span}) {
          DiveSummary s;
          // A derived number is set through what it derives from.
          if (m.section == SummarySection::kDerived) {
            s.takeoff_y_m = Measured{1.0, 0.01};
            s.apex_height_m = Measured{1.0 + bound + step, 0.01};
          } else {
            s.*m.number = Measured{bound + step, 0.01};
          }
          const auto found = ImplausibleNumbers(s, diver);
          const bool outside = step * inward < 0;
          const bool named = std::any_of(found.begin(), found.end(), [&](const WithheldNumber& w) {
            return w.key == MetricPath(m);
          });
          EXPECT_EQ(named, outside) << bound + step;
        }
      }
    }
  }
  EXPECT_GE(ranged, 2 * 16);
}

TEST(Plausibility, TheRangesDependOnTheApproachAndTheMass) {
  const MetricDef& contact = Metric("contact_time_s");
  EXPECT_DOUBLE_EQ(contact.PlausibleFor({.standing = false}).max, 1.0);
  EXPECT_DOUBLE_EQ(contact.PlausibleFor({.standing = true}).max, 2.0);
  const MetricDef& h = Metric("angular_momentum_kg_m2_per_s");
  EXPECT_GT(h.PlausibleFor({.body_mass_kg = 90}).max, h.PlausibleFor({.body_mass_kg = 50}).max);
  // The demo dive's 19 kg m2/s and a reverse 3 1/2's 60 are a diver's.
  EXPECT_TRUE(h.PlausibleFor({.body_mass_kg = 60}).Holds(60));
  EXPECT_FALSE(h.PlausibleFor({.body_mass_kg = 60}).Holds(200));
}

TEST(Plausibility, AWithheldNumberIsNullInTheFileAndNamedWithItsRange) {
  DiveSummary s;
  s.contact_time_s = Measured{4.2, 0.01};
  s.takeoff_vy_m_per_s = Measured{4.8, 0.03};
  const auto found = ImplausibleNumbers(s, {});
  ASSERT_EQ(found.size(), 1u);
  Withhold(s, found);
  Withhold(s, found);  // once per key
  const Json j = s.ToJson();
  EXPECT_TRUE(j["contact_time_s"].is_null());
  EXPECT_DOUBLE_EQ(j["takeoff_vy_m_per_s"].get<double>(), 4.8);
  ASSERT_EQ(j["withheld"].size(), 1u);
  EXPECT_EQ(j["withheld"][0]["key"], "contact_time_s");
  EXPECT_DOUBLE_EQ(j["withheld"][0]["value"].get<double>(), 4.2);
  EXPECT_DOUBLE_EQ(j["withheld"][0]["max"].get<double>(), 1.0);
  const DiveSummary back = DiveSummary::FromJson(j, "test");
  ASSERT_EQ(back.withheld.size(), 1u);
  EXPECT_DOUBLE_EQ(back.withheld[0].min, 0.1);
  const std::string sentence = WithheldSentence(found[0]);
  EXPECT_NE(sentence.find("board contact time (4.200 s)"), std::string::npos) << sentence;
  EXPECT_NE(sentence.find("0.100 to 1.000 s"), std::string::npos) << sentence;
  EXPECT_NE(sentence.find("withheld"), std::string::npos) << sentence;
}

// A summary.json whose `withheld` names no catalogue number (a damaged or
// foreign file) is a named error, not a report that cannot word it.
TEST(Plausibility, AWithheldKeyOutsideTheCatalogueIsAnError) {
  Json j = Json::object();
  j["withheld"] = Json::array({{{"key", "no_such_number"}, {"value", 1.0}}});
  try {
    DiveSummary::FromJson(j, "summary.json");
    ADD_FAILURE() << "an unknown withheld key was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_number"), std::string::npos) << e.what();
    EXPECT_EQ(e.kind(), ErrorKind::kInput) << e.what();
  }
  EXPECT_EQ(WithheldPaths({{"flight_rise_m", 4.0}}),
            (std::vector<std::string>{"flight_rise_m", "apex_height_m"}));
}

TEST(Plausibility, AnImplausibleFlightRiseWithholdsTheApex) {
  DiveSummary s;
  s.takeoff_y_m = Measured{1.1, 0.01};
  s.apex_height_m = Measured{5.0, 0.01};  // a 3.9 m rise; the apex alone is within its range
  const auto found = ImplausibleNumbers(s, {});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].key, "flight_rise_m");
  Withhold(s, found);
  EXPECT_FALSE(std::isfinite(s.apex_height_m->value));
  EXPECT_DOUBLE_EQ(s.takeoff_y_m->value, 1.1);
}

}  // namespace
}  // namespace divelab
