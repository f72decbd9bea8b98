#include "advise/observations.h"

#include <gtest/gtest.h>

#include <array>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/dive_code.h"
#include "core/dive_summary.h"
#include "kinematics/kinematics.h"
#include "synth/landmark_dive.h"

namespace divelab::advise {
namespace {

// A forward dive pike, head first, opening for the entry 0.6 s after take-off.
synth::LandmarkDiveOptions Pike() {
  synth::LandmarkDiveOptions o;
  o.flight_s = 1.3;
  o.flight_position = synth::FlightPosition::kPike;
  o.position_reached_s = 0.25;
  o.kickout_s = 0.6;
  o.head_first = true;
  o.takeoff_angular_momentum_kg_m2_per_s = 19;
  return o;
}

// Dives of several kinds, from the landmark generator (no rendering): each
// binding is measured on at least one of them.
const std::vector<kinematics::Kinematics>& Dives() {
  static const std::vector<kinematics::Kinematics> dives = [] {
    std::vector<kinematics::Kinematics> out;
    auto add = [&](synth::LandmarkDiveOptions so, const char* code) {
      kinematics::KinematicsOptions ko;
      ko.athlete.body_mass_kg = so.body_mass_kg;
      ko.entry.board_height_above_water_m = 1.0;
      if (code != nullptr) ko.dive = ParseDiveCode(code);
      out.push_back(kinematics::ComputeKinematics(ko, synth::MakeLandmarkDive(so).track));
    };
    synth::LandmarkDiveOptions pike = Pike();
    pike.takeoff_lean_deg = 6;
    add(pike, nullptr);
    synth::LandmarkDiveOptions tuck = pike;
    tuck.flight_position = synth::FlightPosition::kTuck;
    tuck.takeoff_angular_momentum_kg_m2_per_s = 17;
    add(tuck, nullptr);
    synth::LandmarkDiveOptions jump;
    jump.flight_s = 1.3;
    jump.flight_position = synth::FlightPosition::kLayout;
    add(jump, nullptr);
    synth::LandmarkDiveOptions back = pike;
    back.standing = true;
    back.faces_board = true;
    back.contact_x_m = -0.12;
    back.flight_s = 1.0;
    back.takeoff_angular_momentum_kg_m2_per_s = 25;
    add(back, nullptr);
    // Into the pike at once, the arms still on their way up.
    synth::LandmarkDiveOptions early = pike;
    early.position_reached_s = 0.06;
    add(early, nullptr);
    return out;
  }();
  return dives;
}

std::string FactOf(const std::string& key) { return key.substr(0, key.find('.')); }

// Every fact is decided by its thresholds: on some dive, with a threshold
// moved from one side of the measured value to the other (the same as moving
// the value across the threshold), the answer flips. The fact's other thresholds
// are held at either end of their ranges, so that an AND or an OR with them
// cannot mask it.
TEST(VideoObservations, EveryThresholdFlipsItsFactAcrossTheMeasuredValue) {
  const auto& specs = ObservationThresholds();
  std::map<std::string, std::vector<const ThresholdSpec*>> by_fact;
  for (const auto& s : specs) by_fact[FactOf(s.key)].push_back(&s);

  std::vector<std::string> not_flipped, not_moved, never_measured;
  std::set<std::string> measured_facts, flipped_facts;
  for (const auto& spec : specs) {
    const std::string fact = FactOf(spec.key);
    std::vector<const ThresholdSpec*> others;
    for (const auto* o : by_fact[fact])
      if (o->key != spec.key) others.push_back(o);
    // The pike's three forms divide the pikes: measured as none, the nearest
    // is the answer. So a form flips with its threshold once another form's
    // thresholds settle that one.
    static const std::set<std::string> kPikeForms = {"open_pike", "closed_pike",
                                                     "semi_closed_pike"};
    if (kPikeForms.count(fact)) {
      for (const auto& form : kPikeForms)
        if (form != fact)
          for (const auto* o : by_fact[form]) others.push_back(o);
    }
    bool measured = false, flipped = false, moved = false;
    // The others at either end of their ranges, or far beyond (so that
    // their own comparisons are settled one way and this one decides).
    const std::array<double, 4> kBeyond = {-1e9, 0, 1, 1e9};
    size_t combos = 1;
    for (size_t j = 0; j < others.size(); ++j) combos *= kBeyond.size();
    for (const auto& k : Dives()) {
      for (size_t combo = 0; combo < combos && !flipped; ++combo) {
        ObservationOptions o;
        size_t c = combo;
        for (const auto* other : others) {
          const double b = kBeyond[c % kBeyond.size()];
          c /= kBeyond.size();
          o.thresholds[other->key] = b == 0 ? other->min : b == 1 ? other->max : b;
        }
        const auto base = VideoObservations::Measure(o, k).Find(fact);
        if (!base) continue;
        measured = true;
        // Candidates: points across the range, and just either side of every
        // value the evidence shows.
        std::vector<double> candidates;
        for (int i = 0; i <= 8; ++i) candidates.push_back(spec.min + i * (spec.max - spec.min) / 8);
        const double step = 1e-3 * (spec.max - spec.min);
        for (double t : {spec.min, spec.value, spec.max}) {
          o.thresholds[spec.key] = t;
          const auto at = VideoObservations::Measure(o, k).Find(fact);
          if (at && at->evidence.value) {
            candidates.push_back(*at->evidence.value - step);
            candidates.push_back(*at->evidence.value + step);
          }
        }
        std::set<Truth> answers;
        std::set<std::string> evidence;
        for (double t : candidates) {
          o.thresholds[spec.key] = t;
          const auto at = VideoObservations::Measure(o, k).Find(fact);
          if (!at) continue;
          answers.insert(at->value);
          Evidence e = at->evidence;
          e.threshold.reset();
          evidence.insert(e.ToString());
        }
        flipped = answers.size() > 1;
        moved = moved || flipped || evidence.size() > 1;
      }
      if (flipped) break;
    }
    if (!measured) never_measured.push_back(spec.key);
    if (flipped) flipped_facts.insert(fact);
    // A threshold that picks the moment (the start of the pike, say) need not
    // flip the answer alone, but it must move what is measured.
    if (measured && !moved) not_moved.push_back(spec.key);
    if (measured) measured_facts.insert(fact);
  }
  for (const auto& f : measured_facts)
    if (flipped_facts.count(f) == 0) not_flipped.push_back(f);
  std::cout << specs.size() << " thresholds; measured on the generated dives: "
            << specs.size() - never_measured.size() << "\n";
  for (const auto& k : never_measured) std::cout << "  not measured here: " << k << "\n";
  EXPECT_TRUE(not_flipped.empty()) << [&] {
    std::string s;
    for (const auto& k : not_flipped) s += k + " ";
    return "facts whose answer no threshold changes: " + s;
  }();
  EXPECT_TRUE(not_moved.empty()) << [&] {
    std::string s;
    for (const auto& k : not_moved) s += k + " ";
    return "thresholds that change nothing: " + s;
  }();
  std::cout << measured_facts.size() << " facts measured, " << flipped_facts.size()
            << " flipped by their thresholds\n";
  // Most bindings are measurable on a generated dive (the rest need the
  // approach's steps, a feet-first entry or a throw, which these lack).
  EXPECT_GE(specs.size() - never_measured.size(), 0.85 * specs.size());
}

// The defaults are inside their own ranges, and a value outside is a config
// error naming its key.
TEST(ObservationOptions, DefaultsAreInRangeAndOutOfRangeValuesAreRejected) {
  const auto& d = ObservationThresholds();
  for (const auto& s : d) {
    EXPECT_LE(s.min, s.value) << s.key;
    EXPECT_LE(s.value, s.max) << s.key;
    EXPECT_FALSE(s.unit.empty()) << s.key;
    EXPECT_FALSE(s.source.empty()) << s.key;
  }
  const ObservationOptions defaults;
  EXPECT_NO_THROW(defaults.Check());
  const auto& spec = ObservationThresholds().front();
  ObservationOptions bad;
  bad.thresholds[spec.key] = spec.max + (spec.max - spec.min) + 1;
  try {
    bad.Check();
    FAIL() << "no error for " << spec.key;
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(spec.key), std::string::npos) << e.what();
  }
}

// The dive code answers the position questions outright.
TEST(VideoObservations, DiveCodeAnswersThePositionWithFullConfidence) {
  synth::LandmarkDiveOptions so;
  so.flight_s = 1.0;
  so.flight_position = synth::FlightPosition::kPike;
  so.takeoff_angular_momentum_kg_m2_per_s = 19;
  kinematics::KinematicsOptions ko;
  ko.dive = ParseDiveCode("103C");  // a tuck, whatever the track shows
  const auto k = kinematics::ComputeKinematics(ko, synth::MakeLandmarkDive(so).track);
  const auto obs = VideoObservations::Measure(ObservationOptions{}, k);
  ASSERT_TRUE(obs.Find("tuck_position"));
  EXPECT_EQ(obs.Find("tuck_position")->value, Truth::kTrue);
  EXPECT_DOUBLE_EQ(obs.Find("tuck_position")->confidence, 1.0);
  EXPECT_EQ(obs.Find("pike_position")->value, Truth::kFalse);
}

// A pike takes one of its three forms. Measured as none (every form's
// thresholds out of reach), the nearest is the answer, saying so, and the
// dive stays inside the knowledge base; a form that passes on its own is the
// answer as measured.
TEST(VideoObservations, APikeMeasuredAsNoneOfItsFormsIsTheNearestOfThem) {
  kinematics::KinematicsOptions ko;
  ko.dive = ParseDiveCode("101B");
  const auto k = kinematics::ComputeKinematics(ko, synth::MakeLandmarkDive(Pike()).track);
  const std::array<const char*, 3> forms = {"open_pike", "closed_pike", "semi_closed_pike"};
  ObservationOptions none;
  none.thresholds["open_pike.max_arm_length_fraction"] = 0.0;
  none.thresholds["closed_pike.max_wrist_knee_m"] = 0.0;
  none.thresholds["semi_closed_pike.max_fingertip_leg_m"] = 0.0;
  const auto obs = VideoObservations::Measure(none, k);
  int yes = 0;
  for (const char* f : forms) {
    const auto o = obs.Find(f);
    ASSERT_TRUE(o) << f;
    if (o->value != Truth::kTrue) continue;
    ++yes;
    EXPECT_NE(o->where.find("nearest of the pike's three forms"), std::string::npos) << o->where;
  }
  EXPECT_EQ(yes, 1);
  // The closed pike's thresholds within reach: it is the answer, as measured.
  ObservationOptions closed = none;
  closed.thresholds["closed_pike.max_wrist_knee_m"] = 10.0;
  closed.thresholds["closed_pike.max_elbow_deg"] = 360.0;
  const auto c = VideoObservations::Measure(closed, k);
  ASSERT_TRUE(c.Find("closed_pike"));
  EXPECT_EQ(c.Find("closed_pike")->value, Truth::kTrue);
  EXPECT_EQ(c.Find("closed_pike")->where.find("nearest"), std::string::npos);
  for (const char* f : {"open_pike", "semi_closed_pike"})
    EXPECT_EQ(c.Find(f)->value, Truth::kFalse);
}

// Without a dive code the rotation at the entry is judged against the
// nearest that goes in the way the body did: a jump that lands feet first,
// upright, has turned as far as it should (before, every dive without a code
// was taken to go in head first, and an upright jump was half a turn short).
TEST(VideoObservations, AJumpWithoutADiveCodeThatGoesInFeetFirstIsNotShortOfItsRotation) {
  synth::LandmarkDiveOptions so;
  so.flight_position = synth::FlightPosition::kLayout;
  so.flight_s = 1.4;
  kinematics::KinematicsOptions ko;
  ko.entry.board_height_above_water_m = 1.0;
  const auto k = kinematics::ComputeKinematics(ko, synth::MakeLandmarkDive(so).track);
  ASSERT_TRUE(k.entry.valid);
  ASSERT_TRUE(k.entry.point.rfind("toe", 0) == 0 || k.entry.point.rfind("ankle", 0) == 0)
      << k.entry.point;
  const auto obs = VideoObservations::Measure(ObservationOptions{}, k);
  for (const char* f : {"rotations_incomplete", "slow_rotation", "over_rotates"}) {
    ASSERT_TRUE(obs.Find(f)) << f;
    EXPECT_EQ(obs.Find(f)->value, Truth::kFalse) << f << ": " << obs.Find(f)->evidence.ToString();
  }
}

// Confidence falls as the measured value nears the threshold.
TEST(VideoObservations, ConfidenceFallsNearTheThreshold) {
  // One dive is enough here (the generated dives take seconds each under the
  // sanitizers).
  const synth::LandmarkDiveOptions so = Pike();
  kinematics::KinematicsOptions ko;
  ko.entry.board_height_above_water_m = 1.0;
  const auto k = kinematics::ComputeKinematics(ko, synth::MakeLandmarkDive(so).track);
  const auto far = VideoObservations::Measure(ObservationOptions{}, k);
  int checked = 0;
  for (const auto& o : far.all()) {
    if (!o.evidence.value || !o.evidence.threshold) continue;
    const std::string key = [&] {
      for (const auto& s : ObservationThresholds())
        if (FactOf(s.key) == o.fact && s.value == *o.evidence.threshold) return s.key;
      return std::string();
    }();
    if (key.empty()) continue;
    ObservationOptions at;
    // (The tested value need not lie in the key's plausible range.)
    at.thresholds[key] = *o.evidence.value;
    const auto near = VideoObservations::Measure(at, k).Find(o.fact);
    if (!near || !near->evidence.threshold || *near->evidence.threshold != *o.evidence.value)
      continue;
    // A pike measured as none of its forms is the nearest: that answer's
    // confidence is how much nearer it is than the next, not its own margin.
    if (near->where.find("nearest of the pike's three forms") != std::string::npos) continue;
    EXPECT_LE(near->confidence, o.confidence + 1e-12) << o.fact;
    EXPECT_LE(near->confidence, 0.55) << o.fact << " at its threshold";
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

}  // namespace
}  // namespace divelab::advise

namespace divelab::advise {
namespace {

// A number withheld as implausible (issue "Hardening II") takes the video's
// answers that rest on it with it: the entry distance withholds the entry's
// near-or-far facts, which become open questions with the reason, and
// nothing else.
TEST(VideoObservations, AWithheldNumberWithholdsTheAnswersThatRestOnIt) {
  const auto& k = Dives().front();
  VideoObservations obs = VideoObservations::Measure(ObservationOptions{}, k);
  ASSERT_TRUE(obs.Find("entry_far_forward"));
  ASSERT_TRUE(obs.Find("entry_too_close"));
  const size_t before = obs.all().size();
  obs.WithholdResting({"entry_distance_m"});
  EXPECT_FALSE(obs.Find("entry_far_forward"));
  EXPECT_FALSE(obs.Find("entry_too_close"));
  EXPECT_EQ(obs.all().size(), before - 2);
  ASSERT_TRUE(obs.not_measured().count("entry_far_forward"));
  EXPECT_NE(obs.not_measured().at("entry_far_forward").find("entry_distance_m, withheld"),
            std::string::npos);
  // Every number a binding names is one the catalogue holds.
  for (const auto& fact : VideoObservations::BoundFacts())
    for (const auto& m : VideoObservations::MetricsBehind(fact)) EXPECT_NO_THROW(Metric(m)) << m;
}

}  // namespace
}  // namespace divelab::advise
